#include "FeedbackSignal.h"

#include "InputError.h"

#include <algorithm>
#include <cmath>

namespace neuroglow
{
namespace
{
// Rest begins once the expected response of the contrast has decayed below this fraction of
// a sustained event's (the HRF's undershoot and tail, about 8 s after a block).
constexpr double RestResponseFraction = 0.1;
} // namespace

double RegionMean(const RegionOfInterest& region, const float* voxels)
{
  double sum = 0.0;
  for (const std::size_t v : region.voxels)
  {
    sum += voxels[v];
  }
  return region.voxels.empty() ? 0.0 : sum / static_cast<double>(region.voxels.size());
}

FeedbackSignal::FeedbackSignal(FeedbackSettings settings, TaskDesign design, std::vector<double> contrastWeights,
  RegionOfInterest target, std::optional<RegionOfInterest> reference)
  : Settings(settings)
  , Design(std::move(design))
  , TargetRegion(std::move(target))
  , ReferenceRegion(std::move(reference))
{
  this->Weights = this->Design.Weights(contrastWeights);
  if (this->TargetRegion.voxels.empty())
  {
    throw InputError("feedback: the target region " + this->TargetRegion.name + " has no voxel");
  }
  if (this->Settings.kind == FeedbackKind::Difference &&
    (!this->ReferenceRegion || this->ReferenceRegion->voxels.empty()))
  {
    throw InputError("feedback: --feedback-kind difference needs a second --roi (the reference region)");
  }
  const double p = this->Settings.smoothingParameter;
  if (this->Settings.smoothing == FeedbackSmoothing::Exponential && !(p > 0.0 && p <= 1.0))
  {
    throw InputError("feedback: the exponential smoothing factor must be in (0, 1]");
  }
  if (this->Settings.smoothing == FeedbackSmoothing::Kalman && !(p > 0.0 && std::isfinite(p)))
  {
    throw InputError("feedback: the Kalman variance ratio must be positive");
  }
  if (!(this->Settings.clampLow < this->Settings.clampHigh))
  {
    throw InputError("feedback: the clamp range must have its low end below its high end");
  }
  if (!(this->Settings.fdLimitMm >= 0.0) || !(this->Settings.baselineFirstS >= 0.0))
  {
    throw InputError("feedback: the FD limit and the baseline window must not be negative");
  }
}

void FeedbackSignal::SetNextTarget(RegionOfInterest target)
{
  if (!target.voxels.empty())
  {
    this->PendingTarget = std::move(target);
  }
}

bool FeedbackSignal::IsRest(double t) const
{
  return !this->Design.IsTask(this->Weights, t) &&
    std::abs(this->Design.ContrastResponse(this->Weights, t)) < RestResponseFraction;
}

double FeedbackSignal::Baseline(bool target) const
{
  const bool firstSeconds = this->Settings.baselineFirstS > 0.0;
  const Block& b = firstSeconds || (this->InRest && this->Current.count > 0) ? this->Current : this->LastComplete;
  if (b.count == 0)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return (target ? b.target : b.reference) / static_cast<double>(b.count);
}

double FeedbackSignal::Smooth(double raw)
{
  if (this->Settings.smoothing == FeedbackSmoothing::None || !this->State)
  {
    this->State = raw;
    this->KalmanVariance = 1.0;
    return raw;
  }
  if (this->Settings.smoothing == FeedbackSmoothing::Exponential)
  {
    *this->State += this->Settings.smoothingParameter * (raw - *this->State);
    return *this->State;
  }
  // Random walk x_t = x_{t-1} + w, observed y = x + v; var(v) = 1, var(w) = the ratio.
  const double predicted = this->KalmanVariance + this->Settings.smoothingParameter;
  const double gain = predicted / (predicted + 1.0);
  *this->State += gain * (raw - *this->State);
  this->KalmanVariance = (1.0 - gain) * predicted;
  return *this->State;
}

FeedbackValue FeedbackSignal::Held(long index, double acquisitionS, std::vector<std::string> flags) const
{
  FeedbackValue v;
  v.index = index;
  v.acquisitionS = acquisitionS;
  v.value = this->Last;
  v.raw = std::numeric_limits<double>::quiet_NaN();
  v.flags = std::move(flags);
  return v;
}

FeedbackValue FeedbackSignal::Missing(long index, double acquisitionS, const std::string& why)
{
  return this->Held(index, acquisitionS, { why });
}

void FeedbackSignal::TakeIntoBaseline(double acquisitionS, double target, double reference)
{
  // A rest volume is a member of its own block's baseline.
  const bool firstSeconds = this->Settings.baselineFirstS > 0.0;
  const bool rest = firstSeconds ? acquisitionS < this->Settings.baselineFirstS : this->IsRest(acquisitionS);
  if (rest)
  {
    if (!this->InRest && !firstSeconds)
    {
      this->Current = Block{};
    }
    this->Current.target += target;
    this->Current.reference += std::isfinite(reference) ? reference : 0.0;
    ++this->Current.count;
  }
  else if (this->InRest && !firstSeconds)
  {
    this->LastComplete = this->Current;
  }
  this->InRest = rest;
}

std::optional<double> FeedbackSignal::Raw(
  const FeedbackInput& volume, double target, double reference, std::vector<std::string>& flags) const
{
  if (this->Settings.kind == FeedbackKind::MapMean)
  {
    if (!volume.map)
    {
      flags.emplace_back("map_pending");
      return std::nullopt;
    }
    if (volume.mapIndex < volume.index)
    {
      flags.emplace_back("map_late");
    }
    return RegionMean(this->TargetRegion, volume.map->Data().data());
  }
  const double b = this->Baseline(true);
  if (!(std::isfinite(b) && b != 0.0))
  {
    flags.emplace_back("baseline_pending");
    return std::nullopt;
  }
  double raw = 100.0 * (target - b) / b;
  if (this->Settings.kind == FeedbackKind::Difference)
  {
    const double r = this->Baseline(false);
    raw -= r != 0.0 ? 100.0 * (reference - r) / r : 0.0;
  }
  return raw;
}

FeedbackValue FeedbackSignal::Next(const FeedbackInput& volume)
{
  std::vector<std::string> flags;
  if (this->Settings.fdLimitMm > 0.0 && volume.fdMm > this->Settings.fdLimitMm)
  {
    flags.emplace_back("censored");
  }
  if (volume.spike)
  {
    flags.emplace_back("spike");
  }
  // A new target takes over with the first usable volume of a rest block, which starts a new
  // baseline: a value and its baseline always average the same voxels.
  if (this->PendingTarget && flags.empty() && !this->InRest && this->Settings.baselineFirstS == 0.0 &&
    this->IsRest(volume.acquisitionS))
  {
    this->TargetRegion = std::move(*this->PendingTarget);
    this->PendingTarget.reset();
  }
  const double target = RegionMean(this->TargetRegion, volume.voxels);
  const double reference = this->ReferenceRegion ? RegionMean(*this->ReferenceRegion, volume.voxels)
                                                 : std::numeric_limits<double>::quiet_NaN();
  std::optional<double> raw;
  if (flags.empty())
  {
    this->TakeIntoBaseline(volume.acquisitionS, target, reference);
    raw = this->Raw(volume, target, reference, flags);
  }
  if (!raw)
  {
    FeedbackValue held = this->Held(volume.index, volume.acquisitionS, std::move(flags));
    held.target = target;
    held.reference = reference;
    return held;
  }
  FeedbackValue v;
  v.index = volume.index;
  v.acquisitionS = volume.acquisitionS;
  v.raw = *raw;
  v.target = target;
  v.reference = reference;
  double shown = this->Smooth(*raw);
  if (shown < this->Settings.clampLow || shown > this->Settings.clampHigh)
  {
    shown = std::clamp(shown, this->Settings.clampLow, this->Settings.clampHigh);
    flags.emplace_back("clamped");
  }
  v.value = shown;
  v.flags = std::move(flags);
  this->Last = shown;
  return v;
}

} // namespace neuroglow
