#pragma once
// The effective sample size of a periodic design's p-values, calibrated on the data itself.
//
// The AR(1) correction extrapolates the noise's power at the task frequencies from its lag-1
// autocorrelation, which slow components (drift left after the linear fit, motion residue)
// dominate; measured on null data it is anti-conservative on real resting runs and, under
// head motion, far too conservative (Testing/Benchmarks/calibration). Here the same
// statistic is computed against a basis at off-task frequencies, 1.5 and 2.5 times the
// task's (sin and cos of each: between the fundamental and its harmonic, and above it; no
// task signal there), over an even sample of the brain, and Neff is the value at which the
// median of those null p-values is 1/2. The median is robust to the few active voxels in the
// sample. It assumes the noise spectrum is smooth across the task band.
// Incremental like the map: running sums over the sample (SlidingWindowMoments).

#include "SlidingWindowMoments.h"

#include <cstddef>
#include <vector>

namespace neuroglow
{

class OffTaskNull
{
public:
  static constexpr int Basis = 4;
  static constexpr std::size_t MinimumSample = 50; // fewer sampled voxels: no calibration

  /// `signals` per voxel (5 filters or the voxel alone), `periodS` of the task; `cca` false:
  /// the GLM's t (one regressor at a time).
  OffTaskNull(std::size_t sampleVoxels, int signals, double periodS, bool cca, bool restricted);

  /// The off-task basis at t (s).
  Eigen::VectorXd Regressors(double tSeconds) const;
  /// Where signal a of sampled voxel v goes in a signal vector (SignalSize() floats).
  std::size_t SignalIndex(std::size_t v, int a) const { return this->Moments.SignalIndex(v, a); }
  std::size_t SignalSize() const { return this->Moments.SignalSize(); }
  SlidingWindowMoments& Sums() { return this->Moments; }

  /// Neff at which the sample's median null p-value is 1/2 (between 4 and 10 N); 0 when the
  /// sample is too small or has no variance.
  double EffectiveSamples() const;

private:
  SlidingWindowMoments Moments;
  double PeriodS;
  bool Cca, Restricted;
};

} // namespace neuroglow
