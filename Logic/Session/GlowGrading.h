#pragma once
// Which voxels of a map the glow shows, and how brightly: one rule for the live view
// (SessionPipeline), the session report and the DICOM export, so that what a clinician files
// is what the operator saw. Task activation only (positive values) whose p passes FDR q over
// the brain (Benjamini-Hochberg, FdrThreshold), or an uncorrected p, or the raw statistic
// (rho, or t); graded from GlowFloor at the smallest statistic shown to 1 at rho 1 or three
// times that t.

#include "SessionPipeline.h"
#include "Volume.h"

#include <string>
#include <vector>

namespace neuroglow
{

/// Which voxels of a map pass its threshold, and by what rule.
struct PassingVoxels
{
  std::vector<char> passes;   // per voxel of the map's grid
  long count = 0;             // voxels passing
  double pThreshold = 0.0;    // p at or below which a voxel passes (FDR, P; 0: none passed)
  double statisticFrom = 0.0; // the smallest statistic shown (the glow's dim end)
  std::string rule;           // e.g. "FDR q 0.05 (p <= 1.6e-06)"
};

/// The session's rule (ChooseGlowThreshold's kinds) on `value` (signed rho or t) and `pvalue`
/// within `mask` (the brain the FDR is taken over; one entry per voxel).
PassingVoxels FindPassingVoxels(const Volume& value, const Volume& pvalue, const std::vector<char>& mask,
  const GlowThreshold& threshold, ActivityMethod method);

/// The map as the session's glow shows it: GlowFloor at the smallest passing statistic to 1 at
/// the scale's top (rho 1, or three times that t), 0 where nothing passes.
Volume GradedGlow(const Volume& value, const PassingVoxels& passing, ActivityMethod method);

/// The statistic where it passes, 0 elsewhere (the slice mosaic's input).
Volume PassingStatistic(const Volume& value, const PassingVoxels& passing);

} // namespace neuroglow
