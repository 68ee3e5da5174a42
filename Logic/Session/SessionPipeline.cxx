#include "SessionPipeline.h"

#include "AnatomyReader.h"
#include "GlowGrading.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "Significance.h"
#include "TransformVolume.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace neuroglow
{
namespace
{
double MsSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}
const std::vector<MotionEstimate> NoMotion;
const Eigen::Vector3d NoCentre = Eigen::Vector3d::Zero();
} // namespace

GlowThreshold ChooseGlowThreshold(double showAbove, double pBelow, double fdrQ)
{
  if (showAbove > 0.0 || (!(pBelow > 0.0) && !(fdrQ > 0.0)))
  {
    return { ThresholdKind::Statistic, std::max(0.0, showAbove) };
  }
  return pBelow > 0.0 ? GlowThreshold{ ThresholdKind::P, pBelow } : GlowThreshold{ ThresholdKind::Fdr, fdrQ };
}

double RunTrS(double firstVolumeTrS, const SessionSettings& settings)
{
  return firstVolumeTrS > 0.0 ? firstVolumeTrS
                              : (settings.activity.trS > 0.0 ? settings.activity.trS : settings.defaultTrS);
}

SessionPipeline::SessionPipeline(const SessionSettings& settings)
  : Settings(settings)
  , Anatomy(std::make_shared<const Volume>(ReadAnatomy(settings.t1Path)))
  , QualityOfRun(settings.motion.fdThresholdMm)
{
  this->Display.t1 = this->Anatomy;
}

const T1ForDisplay& SessionPipeline::PrepareDisplay(const Progress& progress)
{
  auto report = [&](double fraction) {
    if (progress)
    {
      progress("brain extraction", fraction);
    }
  };
  if (this->Settings.brain == BrainChoice::Auto)
  {
    report(0.0);
  }
  this->Display = ChooseT1ForDisplay(this->Anatomy, this->Settings.brain, this->Settings.brainTemplate, report);
  if (this->Settings.brain == BrainChoice::Auto)
  {
    report(1.0);
  }
  return this->Display;
}

void SessionPipeline::Prepare(const AcquiredVolume& first, const Progress& progress, long runStartIndex)
{
  auto report = [&](const std::string& step, double fraction) {
    if (progress)
    {
      progress(step, fraction);
    }
  };
  this->Grid = first.volume.GetGeometry();
  this->FirstIndex = runStartIndex >= 0 ? std::min(runStartIndex, first.index) : first.index;
  this->Settings.activity.trS = RunTrS(first.trSeconds, this->Settings);
  report("co-registration", 0.0);
  this->Coregistered = Coregister(
    first.volume, *this->Anatomy, this->Settings.coregistration, [&](double f) { report("co-registration", f); });
  report("co-registration", 1.0);
  this->Corrector = std::make_unique<MotionCorrector>(first.volume, this->Settings.motion);
  this->Window = std::make_unique<SlidingWindowActivity>(this->Grid, this->Settings.activity);
  ActivitySettings wholeRun = this->Settings.activity;
  wholeRun.wholeRun = true;
  this->WholeRun = std::make_unique<SlidingWindowActivity>(this->Grid, wholeRun);
}

MapRequest SessionPipeline::LiveRequest(bool windowFull) const
{
  // The live map is exact where it can be shown: a voxel whose bound on rho gives a p (or
  // a rho) that cannot pass is not solved and holds 0, p = 1 (ActivityMap::exactFrom).
  // Benjamini-Hochberg's threshold is never above q, and such voxels, above it, cannot
  // change it. The exports ask for the exact map everywhere (Map()).
  const GlowThreshold& threshold = this->Settings.glowThreshold;
  MapRequest request;
  request.pvalues = threshold.kind != ThresholdKind::Statistic;
  request.exactFrom = std::numeric_limits<double>::infinity();
  if (!windowFull)
  {
    request.pvalues = false; // bounds only: nothing is shown yet
  }
  else if (threshold.kind == ThresholdKind::Statistic)
  {
    request.exactFrom = this->StatisticThreshold();
  }
  else
  {
    request.exactBelowP = threshold.value;
  }
  return request;
}

VolumeProcessing SessionPipeline::Process(
  const AcquiredVolume& volume, bool computeMap, const CorrectedVolume& corrected)
{
  if (!this->Prepared())
  {
    throw std::logic_error("SessionPipeline::Process before Prepare");
  }
  VolumeProcessing p;
  p.index = volume.index;
  p.acquisitionS = this->AcquisitionS(volume.index);
  auto start = std::chrono::steady_clock::now();
  try
  {
    p.motion = this->Corrector->Correct(volume.volume);
    p.motionMs = MsSince(start);
    start = std::chrono::steady_clock::now();
    const Volume realigned = Realign(volume.volume, p.motion.motion);
    p.quality = this->QualityOfRun.Add(volume.index, p.acquisitionS, realigned, p.motion.fdMm);
    p.realignMs = MsSince(start);
    start = std::chrono::steady_clock::now();
    p.censored = this->Settings.censorHighMotion && p.quality.highMotion;
    if (!p.censored)
    {
      const RealignmentParameters motion = RealignmentOf(p.motion.parameters);
      this->Window->AddVolume(realigned, p.acquisitionS, motion);
      this->WholeRun->AddVolume(realigned, p.acquisitionS, motion);
    }
    p.windowMs = MsSince(start);
    p.processed = true;
    if (corrected)
    {
      corrected(p, realigned);
    }
  }
  catch (const InputError& e)
  {
    p.problem = e.what();
    return p;
  }
  if (computeMap && this->Window->Ready())
  {
    start = std::chrono::steady_clock::now();
    // Nothing glows before the window is full. With fewer volumes a noise voxel's rho is
    // larger (at 10-20 volumes most of the brain passes 0.9); a threshold raised to the same
    // null tail probability for the volumes in the window (Bartlett, restricted CCA) was
    // measured on a simulated motor run with 1.5 mm motion: before the window filled it showed
    // mostly false positives (at 18 volumes 104 wrong voxels and no right one, at 27, 521 and
    // 22) while with it full 91 right and 218 wrong ones, so an early glow would mislead.
    p.windowFull = this->Window->Samples() >= this->Window->WindowVolumes();
    auto map = std::make_shared<ActivityMap>(this->Window->Compute(this->LiveRequest(p.windowFull)));
    auto shown = std::make_shared<Volume>(map->value.GetGeometry());
    if (p.windowFull)
    {
      this->Grade(*map, p, *shown);
    }
    else
    {
      p.showThreshold = std::numeric_limits<double>::infinity();
    }
    p.mapMs = MsSince(start);
    this->Latest = std::move(map);
    this->Shown = std::move(shown);
    p.mapComputed = true;
  }
  return p;
}

std::string SessionPipeline::GlowLegend(const VolumeProcessing& p) const
{
  const bool glm = this->Settings.activity.method == ActivityMethod::Glm;
  const char* statistic = glm ? "t" : "rho";
  const GlowThreshold& threshold = this->Settings.glowThreshold;
  char rule[96];
  if (threshold.kind == ThresholdKind::Statistic)
  {
    std::snprintf(rule, sizeof(rule), "%s >= %.3g", statistic, this->StatisticThreshold());
  }
  else if (threshold.kind == ThresholdKind::Fdr)
  {
    std::snprintf(rule, sizeof(rule), "FDR q %.3g (p <= %.2g)", threshold.value, p.fdrThreshold);
  }
  else
  {
    std::snprintf(rule, sizeof(rule), "p <= %.3g (uncorrected)", threshold.value);
  }
  char line[256];
  if (!p.windowFull)
  {
    std::snprintf(line, sizeof(line), "Glow: none until the window is full (%d volumes); then where %s",
      this->WindowVolumes(), rule);
  }
  else if (p.shownVoxels == 0)
  {
    std::snprintf(line, sizeof(line), "Glow: no voxel passes %s", rule);
  }
  else
  {
    std::snprintf(line, sizeof(line), "Glow: %ld voxels where %s; dim red at %s %.3g, white at %.3g", p.shownVoxels,
      rule, statistic, p.showThreshold, p.glowTop);
  }
  return line;
}

double SessionPipeline::StatisticThreshold() const
{
  const double value = this->Settings.glowThreshold.value;
  return value > 0.0 ? value : (this->Settings.activity.method == ActivityMethod::Glm ? 5.0 : 0.9);
}

void SessionPipeline::Grade(const ActivityMap& map, VolumeProcessing& p, Volume& shown) const
{
  // The one rule the report and the DICOM export apply too (GlowGrading.h).
  const auto& mask = this->Window->Mask();
  const PassingVoxels passing = FindPassingVoxels(map.value, map.pvalue, std::vector<char>(mask.begin(), mask.end()),
    this->Settings.glowThreshold, this->Settings.activity.method);
  const bool byStatistic = this->Settings.glowThreshold.kind == ThresholdKind::Statistic;
  p.fdrThreshold = passing.pThreshold;
  p.showThreshold = passing.count > 0 || byStatistic ? passing.statisticFrom : std::numeric_limits<double>::infinity();
  p.glowTop = this->Settings.activity.method == ActivityMethod::Glm ? 3.0 * p.showThreshold : 1.0;
  shown = GradedGlow(map.value, passing, this->Settings.activity.method);
  p.shownVoxels = passing.count;
}

double SessionPipeline::AcquisitionS(long index) const
{
  return static_cast<double>(index - this->FirstIndex) * this->Settings.activity.trS + this->Settings.triggerOffsetS;
}

std::optional<ActivityMap> SessionPipeline::Map(bool pvalues) const
{
  if (!this->Window || !this->Window->Ready())
  {
    return std::nullopt;
  }
  return this->Window->Compute(pvalues);
}

std::optional<ActivityMap> SessionPipeline::WholeRunMap(bool pvalues) const
{
  if (!this->WholeRun || !this->WholeRun->Ready())
  {
    return std::nullopt;
  }
  return this->WholeRun->Compute(pvalues);
}

int SessionPipeline::WholeRunVolumes() const
{
  return this->WholeRun ? this->WholeRun->Samples() : 0;
}

int SessionPipeline::WindowVolumes() const
{
  return this->Window ? this->Window->WindowVolumes() : 0;
}

std::vector<std::pair<double, float>> SessionPipeline::TimeCourse(const std::array<int, 3>& voxel) const
{
  return this->Window ? this->Window->TimeCourse(voxel[0], voxel[1], voxel[2])
                      : std::vector<std::pair<double, float>>{};
}

std::optional<std::array<int, 3>> SessionPipeline::FmriVoxelAt(const Eigen::Vector3d& t1WorldMm) const
{
  if (!this->Prepared())
  {
    return std::nullopt;
  }
  const Eigen::Vector4d ijk =
    this->Grid.WorldToIndex() * this->Coregistered.fmriToT1.inverse() * t1WorldMm.homogeneous();
  std::array<int, 3> voxel;
  for (int a = 0; a < 3; ++a)
  {
    voxel[a] = static_cast<int>(std::lround(ijk[a]));
    if (voxel[a] < 0 || voxel[a] >= this->Grid.dims[a])
    {
      return std::nullopt;
    }
  }
  return voxel;
}

const std::vector<unsigned char>& SessionPipeline::BrainMask() const
{
  static const std::vector<unsigned char> none;
  return this->Window ? this->Window->Mask() : none;
}

const std::vector<MotionEstimate>& SessionPipeline::Motion() const
{
  return this->Corrector ? this->Corrector->Estimates() : NoMotion;
}

const Eigen::Vector3d& SessionPipeline::MotionCentre() const
{
  return this->Corrector ? this->Corrector->Centre() : NoCentre;
}

} // namespace neuroglow
