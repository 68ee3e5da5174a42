#include "MotionCorrector.h"

#include "InputError.h"
#include "MotionMeasures.h"
#include "RegistrationViews.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace neuroglow
{
namespace
{
constexpr std::size_t MetricHistory = 20; // volumes in the running median of the metric
constexpr std::size_t MetricHistoryMin = 3;
constexpr double MinimumSamples = 4000.0;

double MaskedMean(const Volume& v, const BrainMask& mask)
{
  double sum = 0.0;
  const auto& x = v.Data();
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (mask.inside[i])
    {
      sum += x[i];
    }
  }
  return mask.count > 0 ? sum / static_cast<double>(mask.count) : 0.0;
}

double Median(std::vector<double> v)
{
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
} // namespace

MotionMethod ParseMotionMethod(const std::string& name)
{
  if (name == "fast")
  {
    return MotionMethod::Sampled;
  }
  if (name == "itk")
  {
    return MotionMethod::Itk;
  }
  throw InputError("motion correction method '" + name + "': expected fast or itk");
}

std::string MotionFlagNames(unsigned flags)
{
  if (flags == MotionOk)
  {
    return "ok";
  }
  const std::pair<unsigned, const char*> names[] = { { MotionNotRegistered, "not-registered" },
    { MotionLargeDisplacement, "large-displacement" }, { MotionMetricJump, "metric-jump" },
    { MotionNotConverged, "not-converged" }, { MotionRegistrationFailed, "registration-failed" } };
  std::string out;
  for (const auto& [bit, name] : names)
  {
    if (flags & bit)
    {
      out += (out.empty() ? "" : "+") + std::string(name);
    }
  }
  return out;
}

MotionCorrector::MotionCorrector(const Volume& reference, const MotionCorrectionSettings& settings)
  : Reference(reference)
  , Settings(settings)
  , ReferenceMask(AutomaticBrainMask(reference))
{
  if (settings.levels < 1 || settings.levels > 4 || settings.iterations < 1 || settings.points < 64 ||
    !(settings.smoothingVoxels >= 0.0 && settings.smoothingVoxels <= 4.0) ||
    !(settings.samplingFraction > 0.0 && settings.samplingFraction <= 1.0) ||
    !(settings.minStepMm > 0.0 && settings.maxStepMm >= settings.minStepMm))
  {
    throw InputError("motion correction: levels must be 1-4, iterations >= 1, points >= 64, smoothing 0-4 voxels, "
                     "sampling in (0, 1], "
                     "0 < min step <= max step");
  }
  this->ReferenceMean = MaskedMean(reference, this->ReferenceMask);
  const auto& d = reference.GetGeometry().dims;
  this->CentreMm =
    reference.GetGeometry().IndexToWorld(Eigen::Vector3d(0.5 * (d[0] - 1), 0.5 * (d[1] - 1), 0.5 * (d[2] - 1)));
  // The RMS distance of the masked voxels from the centre: how far a rotation of one
  // radian moves the tissue the metric sees, which scales rotation steps against mm.
  double sum = 0.0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        if (this->ReferenceMask.inside[reference.Offset(i, j, k)])
        {
          sum += (reference.GetGeometry().IndexToWorld(Eigen::Vector3d(i, j, k)) - this->CentreMm).squaredNorm();
        }
      }
    }
  }
  this->LeverArmMm = std::max(5.0, std::sqrt(sum / static_cast<double>(this->ReferenceMask.count)));
  if (settings.method == MotionMethod::Sampled)
  {
    SampledRegistrationSettings s;
    s.levels = settings.levels;
    s.points = settings.points;
    s.iterations = settings.iterations;
    s.minStepMm = settings.minStepMm;
    s.radiusMm = this->LeverArmMm;
    s.correlation = settings.correlation;
    s.smoothingVoxels = settings.smoothingVoxels;
    this->Sampled =
      std::make_shared<const SampledRigidRegistration>(reference, this->ReferenceMask.inside, this->CentreMm, s);
  }
}

std::vector<std::size_t> MotionCorrector::PointCounts() const
{
  std::vector<std::size_t> counts;
  for (int l = 0; this->Sampled && l < this->Sampled->LevelCount(); ++l)
  {
    counts.push_back(this->Sampled->PointCount(l));
  }
  return counts;
}

// Scanner drift changes the global signal level over a run; mean squares would trade that
// against position (a bias of a few tenths of a mm at 1%/min). The gain matches the
// volume's mean inside the reference mask to the reference's.
double MotionCorrector::Gain(const Volume& volume) const
{
  const double mean = MaskedMean(volume, this->ReferenceMask);
  return mean > 0.0 ? this->ReferenceMean / mean : 1.0;
}

void MotionCorrector::RegisterWithItk(const Volume& volume, MotionEstimate& e) const
{
  itkbridge::RegistrationRequest r;
  r.metric = this->Settings.correlation ? itkbridge::MetricKind::Correlation : itkbridge::MetricKind::MeanSquares;
  r.levels.clear();
  for (int l = this->Settings.levels - 1; l >= 0; --l)
  {
    r.levels.push_back({ 1 << l, l > 0 ? 1.0 : 0.0, this->Settings.iterations });
  }
  // Random sampling needs enough points to be stable on a small field of view.
  r.samplingFraction = std::min(
    1.0, std::max(this->Settings.samplingFraction, MinimumSamples / static_cast<double>(this->ReferenceMask.count)));
  r.radiusMm = this->LeverArmMm;
  r.randomSeed = static_cast<unsigned>(this->Done.size() + 1);
  r.maxStepMm = this->Settings.maxStepMm;
  r.minStepMm = this->Settings.minStepMm;
  r.centre = { this->CentreMm.x(), this->CentreMm.y(), this->CentreMm.z() };
  r.initial = ToAffine(this->WarmStart);
  Volume levelled = volume;
  const auto gain = static_cast<float>(this->Gain(volume));
  for (float& x : levelled.Data())
  {
    x *= gain;
  }
  const itkbridge::RegistrationResult result =
    itkbridge::Register(ViewOf(this->Reference), this->ReferenceMask.inside, ViewOf(levelled), r);
  e.motion = ToMatrix(result.transform);
  e.metric = this->Settings.correlation ? 1.0 + result.metric : result.metric;
  e.iterations = result.iterations;
  if (!result.converged)
  {
    e.flags |= MotionNotConverged;
    e.note = "did not converge in " + std::to_string(this->Settings.iterations) + " iterations";
  }
}

void MotionCorrector::RegisterSampled(const Volume& volume, MotionEstimate& e) const
{
  const SampledRegistrationResult result = this->Sampled->Register(volume, this->Gain(volume), this->WarmStart);
  e.motion = result.motion;
  e.metric = result.metric;
  e.iterations = result.iterations;
  if (!result.converged)
  {
    e.flags |= MotionNotConverged;
    e.note = "did not converge in " + std::to_string(this->Settings.iterations) + " iterations";
  }
}

const MotionEstimate& MotionCorrector::Correct(const Volume& volume)
{
  if (!volume.GetGeometry().SameGrid(this->Reference.GetGeometry()))
  {
    const auto& a = volume.GetGeometry().dims;
    const auto& b = this->Reference.GetGeometry().dims;
    std::ostringstream why;
    why << "volume " << this->Done.size() << " is " << a[0] << "x" << a[1] << "x" << a[2]
        << " (or placed differently); the reference is " << b[0] << "x" << b[1] << "x" << b[2] << ": not registered";
    throw InputError(why.str());
  }
  const auto start = std::chrono::steady_clock::now();
  MotionEstimate e;
  e.motion = this->WarmStart;

  std::string why;
  const bool isReference = volume.Data() == this->Reference.Data();
  if (isReference)
  {
    e.motion = Eigen::Matrix4d::Identity(); // the reference itself (or a bit-identical copy)
  }
  else if (!IsRegistrable(volume, &why))
  {
    e.flags |= MotionNotRegistered;
    e.note = "not registered: " + why + "; previous estimate carried over";
  }
  else
  {
    try
    {
      if (this->Sampled)
      {
        this->RegisterSampled(volume, e);
      }
      else
      {
        this->RegisterWithItk(volume, e);
      }
    }
    catch (const std::runtime_error& failure)
    {
      e.motion = this->WarmStart;
      e.flags |= MotionRegistrationFailed;
      e.note = std::string("registration failed (") + failure.what() + "); previous estimate carried over";
    }
  }
  this->FlagQuality(e, isReference);
  e.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  this->Done.push_back(e);
  return this->Done.back();
}

// FD and metric-jump flags, and the warm start and metric history of what registered.
void MotionCorrector::FlagQuality(MotionEstimate& e, bool isReference)
{
  e.parameters = ParametersFromMatrix(e.motion, this->CentreMm);
  if (!this->Done.empty())
  {
    e.fdMm = FramewiseDisplacement(this->Done.back().parameters, e.parameters);
  }
  if (e.fdMm > this->Settings.fdThresholdMm)
  {
    e.flags |= MotionLargeDisplacement;
    std::ostringstream note;
    note.precision(3);
    note << (e.note.empty() ? "" : "; ") << "FD " << e.fdMm << " mm above " << this->Settings.fdThresholdMm << " mm";
    e.note += note.str();
  }
  const bool registered = !(e.flags & (MotionNotRegistered | MotionRegistrationFailed));
  if (registered && !isReference && this->RecentMetrics.size() >= MetricHistoryMin)
  {
    const double median = Median(this->RecentMetrics);
    if (e.metric > this->Settings.metricJumpFactor * median)
    {
      e.flags |= MotionMetricJump;
      std::ostringstream note;
      note.precision(3);
      note << (e.note.empty() ? "" : "; ") << "metric " << e.metric << " is " << e.metric / median
           << "x the recent median";
      e.note += note.str();
    }
  }
  if (registered && !isReference)
  {
    // Warm start from any registered estimate (a real jump must be followed); the median
    // of the recent metrics is robust to the odd flagged one among them.
    this->WarmStart = e.motion;
    this->RecentMetrics.push_back(e.metric);
    if (this->RecentMetrics.size() > MetricHistory)
    {
      this->RecentMetrics.erase(this->RecentMetrics.begin());
    }
  }
}

} // namespace neuroglow
