#pragma once
// The neurofeedback value of each volume, as the subject is shown it: computed the moment the
// motion-corrected volume exists (it needs no map for percent signal change), one value per
// acquisition, never skipped:
//  - PercentSignalChange: 100 (ROI mean - baseline) / baseline, the baseline the mean over the
//    most recent rest block (the current one while it lasts), or over the run's first
//    `baselineFirstS` seconds. Rest is where no positive-weight condition runs and the expected
//    response has fallen below 0.1 of a sustained event's (about 8 s after a block ends), so
//    the baseline holds no BOLD tail;
//  - MapMean: the ROI's mean of the newest sliding-window map (rho or t), flagged when that map
//    is older than the volume;
//  - Difference: target minus reference, each as percent signal change (removes global
//    fluctuations both regions share).
// Then smoothing (exponential, or a random-walk Kalman filter) and clamping to a range.
// A volume with FD above the limit, or flagged as a spike, is not used: its value is the
// previous one, flagged, and it is left out of the baseline. A volume that never arrived gets
// a message too (Missing), the value held and flagged, so the stimulus program sees every
// acquisition index once.

#include "RegionOfInterest.h"
#include "TaskDesign.h"

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

enum class FeedbackKind
{
  PercentSignalChange,
  MapMean,
  Difference
};

enum class FeedbackSmoothing
{
  None,
  Exponential, // value = a x + (1 - a) value, a = `smoothingParameter` in (0, 1]
  Kalman       // random walk: process / measurement variance = `smoothingParameter` > 0
};

struct FeedbackSettings
{
  FeedbackKind kind = FeedbackKind::PercentSignalChange;
  FeedbackSmoothing smoothing = FeedbackSmoothing::None;
  double smoothingParameter = 0.5;
  double clampLow = -std::numeric_limits<double>::infinity(); // the value's unit (% or rho/t)
  double clampHigh = std::numeric_limits<double>::infinity();
  double fdLimitMm = 0.9;      // volumes moved more are held and flagged; 0: no limit
  double baselineFirstS = 0.0; // 0: the most recent rest block; else the run's first seconds
};

/// One volume as the feedback sees it: its voxels after motion correction (fMRI grid, the
/// grid the regions index) and what the session knows of it.
struct FeedbackInput
{
  long index = 0;            // acquisition index
  double acquisitionS = 0.0; // s on the run's clock
  const float* voxels = nullptr;
  double fdMm = 0.0;
  bool spike = false;
  const Volume* map = nullptr; // the newest map (MapMean), or nullptr before the first
  long mapIndex = -1;          // the newest volume that map includes
};

struct FeedbackValue
{
  long index = 0;
  double acquisitionS = 0.0;
  double value = 0.0;  // what the subject is shown
  double raw = 0.0;    // before smoothing and clamping (NaN when held)
  double target = 0.0; // the target ROI's mean signal (MapMean: map mean)
  double reference = std::numeric_limits<double>::quiet_NaN();
  double arrivalS = std::numeric_limits<double>::quiet_NaN(); // when the volume arrived and the value
  double sentS = std::numeric_limits<double>::quiet_NaN();    // went out (s, session clock; LiveFeedback)
  std::vector<std::string> flags;                             // "censored", "spike", "missing", "unusable", "clamped",
                                                              // "baseline_pending", "map_pending", "map_late"
};

class FeedbackSignal
{
public:
  /// Throws InputError for an empty target, a Difference without reference, or settings out
  /// of range (naming the setting).
  FeedbackSignal(FeedbackSettings settings, TaskDesign design, std::vector<double> contrastWeights,
    RegionOfInterest target, std::optional<RegionOfInterest> reference = std::nullopt);

  /// The value of an arrived volume.
  FeedbackValue Next(const FeedbackInput& volume);
  /// The value of a volume that never arrived, or could not be used: the previous value,
  /// flagged `why` ("missing", "unusable").
  FeedbackValue Missing(long index, double acquisitionS, const std::string& why = "missing");

  /// The region whose mean drives the value from the next rest block on (a dynamic ROI,
  /// re-chosen by the newest map; with a first-seconds baseline it is never replaced, as
  /// that baseline was taken over the first region's voxels).
  void SetNextTarget(RegionOfInterest target);
  const RegionOfInterest& Target() const { return this->TargetRegion; }

  /// Whether t (s) counts as rest for the baseline (see the header).
  bool IsRest(double acquisitionS) const;

private:
  struct Block
  {
    double target = 0.0, reference = 0.0;
    long count = 0;
  };
  double Baseline(bool target) const;
  /// Adds a usable volume's region means to the baseline block it belongs to, if any.
  void TakeIntoBaseline(double acquisitionS, double target, double reference);
  /// The value before smoothing, or nullopt (with the flag saying why) when it cannot be had.
  std::optional<double> Raw(
    const FeedbackInput& volume, double target, double reference, std::vector<std::string>& flags) const;
  double Smooth(double raw);
  FeedbackValue Held(long index, double acquisitionS, std::vector<std::string> flags) const;

  FeedbackSettings Settings;
  TaskDesign Design;
  std::vector<double> Weights;
  RegionOfInterest TargetRegion;
  std::optional<RegionOfInterest> PendingTarget;
  std::optional<RegionOfInterest> ReferenceRegion;
  Block Current, LastComplete; // rest blocks: the one running (if any) and the last ended
  bool InRest = false;
  double Last = 0.0;           // the last value shown
  std::optional<double> State; // smoother state
  double KalmanVariance = 1.0;
};

/// The mean of `voxels` over a region.
double RegionMean(const RegionOfInterest& region, const float* voxels);

} // namespace neuroglow
