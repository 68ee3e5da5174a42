#pragma once
// Real-time motion correction: each volume of a run registered rigidly to a reference
// volume (mean squares or correlation, a 2-level pyramid, the reference's automatic brain
// mask, warm start from the previous volume's estimate). Each volume's global gain is
// levelled to the reference's first. Every estimate carries quality flags, so a volume the
// registration could not be trusted on is reported rather than shown as good data.
//
// Two methods, the same results within the accuracy target:
// - Sampled (the default): Gauss-Newton on a fixed set of points chosen once from the
//   reference's mask, the reference's pyramid and gradients computed once per run
//   (SampledRigidRegistration): a volume costs the same on any grid but for building the
//   moving volume's coarse level.
// - Itk: ITK v4's versor rigid registration, regular-step gradient descent on a random 10%
//   of the mask (at least 4000 points), both pyramids rebuilt per volume: the slow,
//   obviously-correct reference the tests and the benchmark compare the sampled method with.

#include "BrainMask.h"
#include "RigidTransform.h"
#include "SampledRigidRegistration.h"
#include "Volume.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace neuroglow
{

enum class MotionMethod
{
  Sampled, // own Gauss-Newton on fixed sample points (SampledRigidRegistration)
  Itk      // ITK v4 regular-step gradient descent (the reference)
};

/// "fast" (Sampled) or "itk"; InputError otherwise.
MotionMethod ParseMotionMethod(const std::string& name);

struct MotionCorrectionSettings
{
  MotionMethod method = MotionMethod::Sampled;
  int levels = 2;                // pyramid levels: shrink 2^(levels-1) .. 1
  int iterations = 25;           // optimizer iterations per level, at most
  int points = 6000;             // Sampled: points per level, fixed for the run (>= 64)
  double smoothingVoxels = 0.7;  // Sampled: Gaussian sigma on both volumes at the finest level
  double samplingFraction = 0.1; // Itk: of the mask's voxels (< 1: random, seeded; 4000 at least)
  bool correlation = false;      // normalised correlation instead of mean squares
  double maxStepMm = 1.0;        // Itk: first optimizer step
  double minStepMm = 0.003;      // converged below this step
  double fdThresholdMm = 0.9;    // flag a volume whose FD exceeds this (mm)
  double metricJumpFactor = 3.0; // flag a final metric this many times the recent median
};

/// Quality flags of one estimate (bits).
enum MotionFlag : unsigned
{
  MotionOk = 0,
  MotionNotRegistered = 1u << 0,      // NaN/infinite voxels or a flat volume: estimate carried over
  MotionLargeDisplacement = 1u << 1,  // FD above the threshold
  MotionMetricJump = 1u << 2,         // final metric far above the run's recent ones
  MotionNotConverged = 1u << 3,       // the finest level ran out of iterations
  MotionRegistrationFailed = 1u << 4, // refused (e.g. too little overlap): carried over
};

/// "ok" or the flags' names joined by '+', e.g. "large-displacement+metric-jump".
std::string MotionFlagNames(unsigned flags);

struct MotionEstimate
{
  Eigen::Matrix4d motion = Eigen::Matrix4d::Identity(); // reference world -> this volume's world
  RigidParameters parameters; // of `motion`, about the reference grid's centre (FSL .par order)
  double fdMm = 0.0;          // Power's FD from the previous volume's estimate
  double metric = 0.0;        // final metric value (lower is better)
  int iterations = 0;
  double ms = 0.0; // wall time of this volume's registration
  unsigned flags = MotionOk;
  std::string note; // why it was flagged, one line; empty when ok
};

class MotionCorrector
{
public:
  /// Throws InputError when the reference is not registrable or has too little signal.
  MotionCorrector(const Volume& reference, const MotionCorrectionSettings& settings = {});

  /// Registers the next volume of the run. Throws InputError when it is not on the
  /// reference's grid (a dimension change mid-run); such a volume gets no estimate.
  const MotionEstimate& Correct(const Volume& volume);

  const std::vector<MotionEstimate>& Estimates() const { return this->Done; }
  const BrainMask& Mask() const { return this->ReferenceMask; }
  /// Rotation centre of the parameters and of the RMS measure: the reference grid's centre.
  const Eigen::Vector3d& Centre() const { return this->CentreMm; }
  /// The sampled method's points per pyramid level (coarsest first); empty for Itk.
  std::vector<std::size_t> PointCounts() const;

private:
  void RegisterWithItk(const Volume& volume, MotionEstimate& e) const;
  void RegisterSampled(const Volume& volume, MotionEstimate& e) const;
  double Gain(const Volume& volume) const;
  void FlagQuality(MotionEstimate& e, bool isReference);

  Volume Reference;
  MotionCorrectionSettings Settings;
  BrainMask ReferenceMask;
  Eigen::Vector3d CentreMm;
  double LeverArmMm = 50.0;                                // RMS distance of the mask from the centre
  double ReferenceMean = 0.0;                              // mean inside the mask, for levelling each volume's gain
  std::shared_ptr<const SampledRigidRegistration> Sampled; // null for Itk; immutable
  Eigen::Matrix4d WarmStart = Eigen::Matrix4d::Identity();
  std::vector<double> RecentMetrics; // of unflagged volumes, newest last
  std::vector<MotionEstimate> Done;
};

} // namespace neuroglow
