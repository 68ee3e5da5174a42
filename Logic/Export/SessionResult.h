#pragma once
// A finished session's result as its folder holds it (SessionExports.h): the whole-run map and
// its p-values on the fMRI grid, the co-registration, the options it ran with (the T1, the
// method, the threshold) and the T1 itself; and that map thresholded as the session's glow
// threshold says (SessionOptions: FDR q by default).

#include "SessionOptions.h"
#include "Volume.h"

#include <Eigen/Core>

#include <string>

namespace neuroglow
{

struct SessionResult
{
  SessionOptions options; // session_command.json
  std::string t1Path;     // the T1 read (the options', or the one given instead)
  Volume t1;
  Volume activity, pvalue; // activity_whole_run.nii.gz, pvalue_whole_run.nii.gz (fMRI grid)
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity(); // fmri_to_t1.txt: fMRI world -> T1 world
  Volume brainMask; // brain_mask.nii.gz when the session showed the brain alone (T1 grid), else empty

  /// The T1 as the session's 3D view showed it: the brain alone when it had a brain mask.
  Volume T1AsShown() const;
};

/// Reads the session folder; `t1` instead of the recorded T1 path when not empty (a folder
/// moved to another machine). Throws InputError naming the missing or unreadable part.
SessionResult ReadSessionResult(const std::string& folder, const std::string& t1 = "");

/// The whole-run map where it passes the session's threshold, on the fMRI grid.
struct ThresholdedMap
{
  Volume statistic; // the statistic (rho or t) where it passes, 0 elsewhere
  Volume glowLevel; // GlowFloor..1 where it passes (as SessionPipeline grades the live map), 0 elsewhere
  std::string rule; // e.g. "FDR q 0.05 (p <= 0.0012)"
  long voxels = 0;
};

/// Task activation only (positive values), as the live glow: FDR (Benjamini-Hochberg over the
/// brain at q, FdrThreshold) or an uncorrected p, both among the voxels with p < 1 (the
/// session's brain mask; outside it the map holds p = 1), or the statistic itself.
ThresholdedMap ThresholdResult(const SessionResult& result);

/// "CCA" or "GLM", and the statistic's name ("rho", "t").
std::string MethodLabel(const SessionResult& result);
std::string StatisticLabel(const SessionResult& result);

} // namespace neuroglow
