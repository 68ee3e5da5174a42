#pragma once
// Task-locked activity over the last W seconds of an fMRI run (or over the whole run so far),
// updated one volume at a time.
//
// The temporal side comes from the task design (TaskDesign): for the periodic block shortcut,
// CCA uses the paper's basis x(t) = [sin wt, sin 2wt, cos wt, cos 2wt], w = 2 pi / period;
// for any other design (events files) it uses the HRF-convolved responses of the contrast's
// conditions (and their temporal derivatives when asked), at most four columns.
// CCA (default): per voxel, the five in-plane filtered time series y against that basis,
// mean and linear drift removed inside the window, Friman's restricted CCA (RestrictedCca).
// The map is signed: +rho where the voxel's canonical signal (a non-negative sum of low-pass
// filters of the data) rises with the contrast's expected response, -rho where it falls.
// GLM: the raw voxel against every condition's response (and derivatives), constant and
// drift, the t statistic of the contrast corrected for the noise's autocorrelation
// (NoiseAutocorrelation: pooled over a sample of the brain, to lag 32, the fit's bias removed).
// Updates are incremental (SlidingWindowMoments): O(voxels) per volume. Voxels outside the
// brain mask (from the first volume) or with no variance are 0 with p = 1.
// Time t of a volume: its acquisition time in seconds on the run's clock (index * TR).
//
// Exact where it can be shown, a bound elsewhere (MapRequest::exactFrom): the live display
// shows a voxel only where |rho| reaches its threshold, and rho (restricted or not) is at
// most a bound that costs no eigen-solve (CcaBound.h). Voxels whose bound is below
// exactFrom are left at 0 (p = 1); the others are solved exactly, the voxels of a block
// together in SIMD lanes (CcaBlockSolver.h). On a 40-volume window of noise about 0.5% of
// the brain voxels reach a bound of 0.9.
//
// Whole run (ActivitySettings::wholeRun): the window grows from the first volume and no volume
// leaves, so only the running sums are kept (not the volumes): a 600-volume whole-brain run
// costs the sums, not 1.3 GB of volumes. There is then no time course and no reference
// recomputation; a sliding window at least as long as the run gives the same map.

#include "RigidTransform.h"
#include "RestrictedCca.h"
#include "NoiseAutocorrelation.h"
#include "OffTaskNull.h"
#include "SlidingWindowMoments.h"
#include "TaskDesign.h"
#include "Volume.h"

#include <array>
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

/// The default sliding window, s: 40 volumes at a TR of 2 s, where the default show
/// threshold (rho 0.9) was calibrated.
inline constexpr double DefaultWindowS = 80.0;

struct ActivitySettings
{
  ActivityMethod method = ActivityMethod::Cca;
  double trS = 2.0;
  double windowS = DefaultWindowS;
  bool wholeRun = false;            // the window is the whole run so far (windowS unused)
  TaskDesign design;                // default: BlockParadigm's (equal blocks, task first)
  std::vector<double> contrast;     // weights per condition of the design; empty: all +1
  bool temporalDerivatives = false; // also each condition's d/dt response (non-periodic designs)
  /// How the p-values account for the noise's autocorrelation: from its estimate to lag 32
  /// and the exact least-squares variances under it (NoiseAutocorrelation; the default, and
  /// always for non-periodic designs), or, for periodic designs, from the same statistic at
  /// off-task frequencies (OffTaskNull). Measured against the AR(1) correction this
  /// replaced (Testing/Benchmarks/calibration, quick form): the off-task null was closer on
  /// the real resting runs but much worse on simulated red noise (AR(2): CCA 3.0x nominal
  /// against 1.5x; 1/f: 3.4x against 0.47x), whose power falls across the task band.
  enum class NoiseModel
  {
    Autocorrelation,
    OffTaskNull
  } noiseModel = NoiseModel::Autocorrelation;
  /// Nuisance regressors partialled out of both sides of the statistic besides the window's
  /// linear drift (SlidingWindowMoments): each volume's 6 realignment parameters (AddVolume's
  /// `motion`), and with motionDerivatives also their change since the previous volume. The
  /// residue of head motion that correction leaves (interpolation, spin history) follows
  /// them. They cost degrees of freedom: their rank for white noise, more when they are as slow as
  /// the noise (NoiseAutocorrelation::ResidualTrace).
  bool motionRegressors = false;
  bool motionDerivatives = false;
  /// Slow drift beyond the linear: powers (t / 100 s)^2 .. ^d of the run's time as nuisance,
  /// d = DriftDegree(): AFNI's rule 1 + floor(span / 150 s) for a sliding window (so the 80 s
  /// live window keeps its linear drift alone: a quadratic over 80 s would take a share of a
  /// 40 s task period), and 3 for the whole run, whose length is not known in advance (a 5 min
  /// run's degree by the same rule; a shorter run pays 2 degrees of freedom too many).
  bool polynomialDrift = false;
  bool spatialFilters = true; // CCA: the five filters; false: the voxel alone
  bool restricted = true;     // CCA: non-negative spatial weights
  int refreshEvery = 256;     // rebuild the running sums from the window every N updates
  double maskFraction = 0.15; // brain mask: first volume above this x its 98th percentile
};

/// The polynomial degree of the drift in `settings`' window (1: linear only).
int DriftDegree(const ActivitySettings& settings);

struct ActivityMap
{
  Volume value;    // signed rho (CCA) or corrected t (GLM)
  Volume pvalue;   // two-sided, 1 outside the mask
  int samples = 0; // volumes in the window
  /// Bartlett's N for the CCA's test, after the noise's autocorrelation and the nuisance
  /// (NoiseAutocorrelation; white noise: samples - nuisanceRank); for the GLM the same for
  /// its contrast (reported only).
  double effectiveSamples = 0.0;
  double noiseAr1 = 0.0;          // the noise's estimated lag-1 autocorrelation (bias-corrected)
  double tScale = 1.0;            // GLM: the least-squares t times this is the t under the noise
  double tDof = 0.0;              // GLM: its degrees of freedom (Satterthwaite)
  bool offTaskCalibrated = false; // effectiveSamples from the off-task null (else NoiseAutocorrelation)
  int nuisanceRank = 0;           // independent nuisance regressors in the window (taken off the degrees of freedom)
  /// CCA: the map is exact where |value| can reach this (MapRequest::exactFrom). Voxels
  /// whose upper bound on rho is below it were not computed exactly: they cannot reach
  /// exactFrom, and hold value 0 and p = 1.
  double exactFrom = 0.0;
  /// Brain voxels left at 0 that way (with exactFrom = +infinity, also those without a
  /// bound: linearly dependent filters at the slice edge).
  long boundedVoxels = 0;
};

/// What a map is for: where it must be exact, and whether p-values are needed.
struct MapRequest
{
  /// Without p-values the p-value map is left at 1 (the tail probabilities cost about a
  /// microsecond per voxel).
  bool pvalues = true;
  /// The exact restricted CCA is needed only where |value| can reach this (the live
  /// display's threshold); 0: exact everywhere (exports); +infinity: bounds only (no voxel
  /// solved). CCA with spatial filters only: the GLM and the voxel alone are closed-form
  /// and always exact.
  double exactFrom = 0.0;
  /// CCA: also exact wherever p can be at most this (a voxel whose bound on rho gives a p
  /// above it even with the most lenient degrees of freedom, one filter, cannot). 1: off.
  /// exactFrom and this together: exact where either can be reached.
  double exactBelowP = 1.0;
};

/// A volume's realignment parameters: translations (mm), then rotations (radians).
using RealignmentParameters = std::array<double, 6>;
inline RealignmentParameters RealignmentOf(const RigidParameters& r)
{
  return { r.translationMm[0], r.translationMm[1], r.translationMm[2], r.rotationRad[0], r.rotationRad[1],
    r.rotationRad[2] };
}

class SlidingWindowActivity
{
public:
  SlidingWindowActivity(const Geometry& grid, const ActivitySettings& settings);
  ~SlidingWindowActivity();
  SlidingWindowActivity(const SlidingWindowActivity&) = delete;
  SlidingWindowActivity& operator=(const SlidingWindowActivity&) = delete;

  /// Adds the volume acquired at time t (s); the oldest leaves once the window is full.
  /// `motion`: its realignment parameters, for the motion nuisance regressors (unused
  /// without them). Throws InputError when the volume is not on the grid.
  /// (The constructor throws InputError for a design the method cannot take: CCA with more
  /// than four temporal columns, a contrast that does not fit the design.)
  void AddVolume(const Volume& volume, double t, const RealignmentParameters& motion = {});

  /// True once the window holds enough volumes for the method (p + q + 2, plus the nuisance).
  bool Ready() const;
  int Samples() const { return static_cast<int>(this->Window.size()); }
  int WindowVolumes() const { return this->Capacity; }
  const std::vector<unsigned char>& Mask() const { return this->BrainMask; }
  /// Voxel (i, j, k) through the window, oldest first: acquisition times (s) and values
  /// (empty for a whole-run window, which keeps no volumes).
  std::vector<std::pair<double, float>> TimeCourse(int i, int j, int k) const;

  /// The map from the running sums (the fast path), exact where the request needs it. CCA:
  /// per voxel a cheap upper bound on rho (CcaBound.h) first; the restricted (or plain)
  /// CCA is solved only where that bound reaches request.exactFrom, or where there is no
  /// bound (linearly dependent filters). Not thread-safe against AddVolume.
  ActivityMap Compute(const MapRequest& request) const;
  /// Exact everywhere (exports, the CLI): Compute({ pvalues, 0.0 }).
  ActivityMap Compute(bool pvalues = true) const { return this->Compute(MapRequest{ pvalues, 0.0 }); }
  /// The same map recomputed directly from the window's volumes: the slow reference.
  /// Throws std::logic_error for a whole-run window (no volumes kept).
  ActivityMap ComputeReference() const;

private:
  struct Sample
  {
    double t;
    Volume volume;
    Eigen::VectorXd z;              // regressors at t
    std::vector<float> noiseSample; // the volume at NoiseVoxels
    Eigen::VectorXd nullZ;          // the off-task basis at t (when calibrating)
  };

  Geometry Grid;
  ActivitySettings Settings;
  int Capacity;
  int P, Q;
  int K = 0;                   // nuisance regressors, after the Q in every sample's z
  int MotionColumns = 0;       // the first of them: realignment (0, 6 or 12), then drift powers
  int Temporal;                // CCA: temporal columns (z's first ones, <= 4); GLM: Q
  std::vector<double> Weights; // the contrast over the design's conditions
  Eigen::VectorXd GlmContrast; // GLM: the contrast over z (0 on derivatives)
  std::deque<Sample> Window;
  std::vector<unsigned char> BrainMask;
  std::vector<std::size_t> MaskVoxels;     // grid offsets of the brain voxels, in grid order
  std::vector<std::size_t> NoiseVoxels;    // an even sample of them, for the noise's autocorrelation
  std::vector<std::size_t> NoiseMaskIndex; // their indices into MaskVoxels
  std::unique_ptr<OffTaskNull> Null;       // the off-task calibration over NoiseVoxels (periodic designs)
  std::vector<float> NullIn, NullOut;
  std::vector<unsigned char> Inside; // per brain voxel: off the slice edge
  // Signals are stored as differences to those of the first volume, formed in double: the
  // covariances do not change, and float rounding stays far below the noise (exactly
  // coinciding filters at the slice edge must stay exactly singular). Both in the moments'
  // signal layout, over MaskVoxels.
  std::vector<double> ReferenceSignals;
  std::unique_ptr<SlidingWindowMoments> Moments; // over MaskVoxels, from the first volume
  int UpdatesSinceRefresh = 0;
  std::vector<float> SignalsIn, SignalsOut; // reused by AddVolume: no allocation per volume

  void StartMask(const Volume& first);
  Eigen::VectorXd Regressors(double t) const;
  /// z at t with the nuisance of `motion` after the Q regressors.
  Eigen::VectorXd RegressorsWithNuisance(double t, const RealignmentParameters& motion);
  RealignmentParameters PreviousMotion{}; // for the derivatives (0 before the first volume)
  /// The p filtered values of brain voxel c (MaskVoxels[c]) in `v`.
  void Filter(const Volume& v, std::size_t c, double out[5]) const;
  /// The sampled voxels' signals out of a whole signal vector, in the null's layout.
  void GatherNull(const std::vector<float>& y, std::vector<float>& out) const;
  /// Filtered minus ReferenceSignals, into y (resized to the moments' signal layout).
  void Signals(const Volume& v, std::vector<float>& y) const;
  /// The window's columns: [1, t - t_first, nuisance] and the Q task regressors.
  struct WindowDesign
  {
    Eigen::MatrixXd nuisance, task;
  };
  WindowDesign DesignInWindow() const;
  /// The noise's autocorrelation from the residuals at NoiseVoxels (pooled).
  NoiseAutocorrelation EstimateNoise(const WindowDesign& design) const;
  /// effectiveSamples (CCA), tScale and tDof (GLM) of the map under that noise.
  void CorrectForNoise(const WindowDesign& design, const NoiseAutocorrelation& noise, ActivityMap& map) const;
  /// Zeros with p = 1, and the noise's correction once the window is Ready().
  /// `pvalues`: the map needs them (the off-task calibration, some ms, runs only then).
  ActivityMap StartMap(bool pvalues) const;
  struct CcaBlockTask
  {
    const MapRequest& request;
    SlidingWindowMoments::Detrend detrend;
    double whitening[4][4]; // Cxx^-1/2 of the columns in use, 0 elsewhere
    int temporalColumns;    // in use: the CCA's q (degrees of freedom)
    ActivityMap& map;
  };
  void ComputeCca(const MapRequest& request, ActivityMap& map) const;
  /// One block of voxels; returns how many were left at 0 by the bound.
  long ComputeCcaBlock(const CcaBlockTask& task, std::size_t block) const;
  /// Brain voxel c's signed rho (and p) into the map; cyz: its block's covariances.
  void Store(const CcaBlockTask& task, const CcaSolution& s, const double* cyz, std::size_t c) const;
  void ComputeGlm(bool pvalues, ActivityMap& map) const;
};

} // namespace neuroglow
