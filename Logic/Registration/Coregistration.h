#pragma once
// Co-registration of an fMRI volume to the subject's T1 by Mattes mutual information
// (ITK v4, rigid by default or affine, a 3-level pyramid, regular-step gradient descent).
// The EPI is ITK's fixed image (its ~100x fewer voxels are the ones sampled, inside its
// automatic brain mask) and the T1 the moving one, first smoothed and resampled to
// `t1WorkingMm`: the EPI's 3-4 mm voxels cannot use finer detail, and the pyramid over the
// full 1 mm T1 would cost more than the registration itself.

#include "Volume.h"

#include <Eigen/Core>

#include <functional>
#include <string>

namespace neuroglow
{

enum class CoregistrationStart
{
  Header,      // the two files' world coordinates as they are (scanner frame): no change
  Geometry,    // translate the EPI grid's centre onto the T1 grid's centre
  CentreOfMass // translate the EPI's (masked) centre of mass onto the T1's
};

struct CoregistrationSettings
{
  bool affine = false;
  int levels = 3;                 // shrink 4, 2, 1 (for 3)
  int iterations = 100;           // per level, at most
  double samplingFraction = 0.25; // of the EPI mask's voxels, random (seeded)
  int histogramBins = 32;
  double t1WorkingMm = 2.0; // T1 resampled to this isotropic spacing first
  double maxStepMm = 2.0;
  double minStepMm = 0.01;
  CoregistrationStart start = CoregistrationStart::Header;
  unsigned seed = 1;
};

struct CoregistrationResult
{
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity(); // fMRI world -> T1 world (RAS mm)
  double metric = 0.0;                                    // final Mattes MI value (negative; lower is better)
  int iterations = 0;
  bool converged = false;
  std::string stopReason;
  double ms = 0.0; // wall time including the T1's resampling
};

/// `progress` gets a fraction 0..1 as the pyramid levels and iterations go by.
/// Throws InputError on unusable inputs (non-finite voxels, no signal, no overlap).
CoregistrationResult Coregister(const Volume& epi, const Volume& t1, const CoregistrationSettings& settings = {},
  const std::function<void(double)>& progress = {});

/// Parses "header", "geometry" or "moments"; InputError otherwise.
CoregistrationStart ParseCoregistrationStart(const std::string& name);

} // namespace neuroglow
