#pragma once
// What a session leaves for conventional routines (FSL, SPM, AFNI, BIDS tools), written into
// the session folder at its end:
//   activity_whole_run.nii.gz,      the session's result: the map over every processed volume
//   pvalue_whole_run.nii.gz         (signed rho or t) and its p-values, fMRI grid
//   activity.nii.gz, pvalue.nii.gz  the live view's last sliding window, the same way
//   maps.json                       which map is which (the main one, statistic, volumes)
//   motion.tsv, motion.par, fd.tsv  per processed volume (docs/conventions.md, FSL order)
//   volumes.tsv                     acquisition index, time, FD, flags of each processed volume
//   events.tsv                      the task design's events, BIDS style (onset, duration, trial_type)
//   fmri_to_t1.txt                  the co-registration, fMRI world -> T1 world
//   brain_mask.nii.gz               the brain shown (brain extraction on): 1 inside, T1 grid (uint8)
//   t1_to_template.txt              its registration, T1 world -> Colin27 template world (MNI, mm),
//                                   as fmri_to_t1.txt: the atlas labels' way from the T1
//   qa.tsv, qa.json, tsnr.nii.gz    the run's quality per volume (FD, DVARS, global signal,
//                                   spikes, censoring) and in summary; tSNR on the fMRI grid
// The recording (recording/) and timings.jsonl are written while the session runs.

#include "SessionPipeline.h"

#include <string>
#include <utility>
#include <vector>

namespace neuroglow
{

/// Returns the names written; a part that cannot be written is reported in `problems`.
std::vector<std::string> WriteSessionExports(const std::string& folder, const SessionPipeline& pipeline,
  const std::vector<std::pair<long, MotionEstimate>>& motion, const TaskDesign& design, double runSeconds,
  std::vector<std::string>& problems);

} // namespace neuroglow
