#pragma once
// Task-locked activity over the last W seconds of an fMRI run, updated one volume at a time.
//
// CCA (default): per voxel, the five in-plane filtered time series y against the temporal
// basis x(t) = [sin wt, sin 2wt, cos wt, cos 2wt], w = 2 pi / period, mean and linear drift
// removed inside the window, Friman's restricted CCA (RestrictedCca). The map is signed:
// +rho where the voxel's canonical signal (a non-negative sum of low-pass filters of the
// data) rises with the expected task response (paradigm convolved with the canonical HRF),
// -rho where it rises in the rest blocks. GLM: the raw voxel against the expected response
// with constant and drift, t statistic corrected for AR(1) noise.
// Updates are incremental (SlidingWindowMoments): O(voxels) per volume. Voxels outside the
// brain mask (from the first volume) or with no variance are 0 with p = 1.
// Time t of a volume: its acquisition time in seconds from the run start (index * TR).

#include "Paradigm.h"
#include "SlidingWindowMoments.h"
#include "Volume.h"

#include <deque>
#include <memory>
#include <utility>
#include <vector>

namespace neuroglow
{

enum class ActivityMethod
{
  Cca,
  Glm
};

struct ActivitySettings
{
  ActivityMethod method = ActivityMethod::Cca;
  double trS = 2.0;
  double windowS = 80.0;
  BlockParadigm paradigm;        // period 40 s, task first
  bool spatialFilters = true;    // CCA: the five filters; false: the voxel alone
  bool restricted = true;        // CCA: non-negative spatial weights
  int refreshEvery = 256;        // rebuild the running sums from the window every N updates
  double maskFraction = 0.15;    // brain mask: first volume above this x its 98th percentile
};

struct ActivityMap
{
  Volume value;                  // signed rho (CCA) or corrected t (GLM)
  Volume pvalue;                 // two-sided, 1 outside the mask
  int samples = 0;               // volumes in the window
  double effectiveSamples = 0.0; // after the AR(1) correction
  double noiseAr1 = 0.0;         // estimated AR(1) coefficient of the noise
};

class SlidingWindowActivity
{
public:
  SlidingWindowActivity(const Geometry& grid, const ActivitySettings& settings);
  ~SlidingWindowActivity();
  SlidingWindowActivity(const SlidingWindowActivity&) = delete;
  SlidingWindowActivity& operator=(const SlidingWindowActivity&) = delete;

  /// Adds the volume acquired at time t (s); the oldest leaves once the window is full.
  /// Throws InputError when the volume is not on the grid.
  void AddVolume(const Volume& volume, double t);

  /// True once the window holds enough volumes for the method (p + q + 2).
  bool Ready() const;
  int Samples() const { return static_cast<int>(this->Window.size()); }
  int WindowVolumes() const { return this->Capacity; }
  const std::vector<unsigned char>& Mask() const { return this->BrainMask; }
  /// Voxel (i, j, k) through the window, oldest first: acquisition times (s) and values.
  std::vector<std::pair<double, float>> TimeCourse(int i, int j, int k) const;

  /// The map from the running sums (the fast path). Without `pvalues` the p-value map is
  /// left at 1 (the tail probabilities cost about a microsecond per voxel).
  ActivityMap Compute(bool pvalues = true) const;
  /// The same map recomputed directly from the window's volumes: the slow reference.
  ActivityMap ComputeReference() const;

private:
  struct Sample
  {
    double t;
    Volume volume;
    Eigen::VectorXd z; // regressors at t
  };

  Geometry Grid;
  ActivitySettings Settings;
  int Capacity;
  int P, Q;
  std::deque<Sample> Window;
  std::vector<unsigned char> BrainMask;
  // Signals are stored as differences to those of the first volume, formed in double: the
  // covariances do not change, and float rounding stays far below the noise (exactly
  // coinciding filters at the slice edge must stay exactly singular).
  std::vector<double> ReferenceSignals;
  std::unique_ptr<SlidingWindowMoments> Moments;
  int UpdatesSinceRefresh = 0;

  Eigen::VectorXd Regressors(double t) const;
  std::vector<double> FilteredSignals(const Volume& v) const;
  std::vector<float> Signals(const Volume& v) const; // filtered minus ReferenceSignals
  double EstimateNoiseAr1() const;
  /// Zeros with p = 1, and the noise AR(1) and Neff once the window is Ready().
  ActivityMap StartMap() const;
};

} // namespace neuroglow
