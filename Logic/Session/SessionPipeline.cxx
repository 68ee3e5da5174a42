#include "SessionPipeline.h"

#include "InputError.h"
#include "NiftiIO.h"
#include "Significance.h"
#include "TransformVolume.h"

#include <Eigen/Geometry>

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

double RunTrS(double firstVolumeTrS, const SessionSettings& settings)
{
  return firstVolumeTrS > 0.0 ? firstVolumeTrS
    : (settings.activity.trS > 0.0 ? settings.activity.trS : settings.defaultTrS);
}

SessionPipeline::SessionPipeline(const SessionSettings& settings)
  : Settings(settings)
  , Anatomy(std::make_shared<const Volume>(ReadNiftiVolume(settings.t1Path)))
  , QualityOfRun(settings.motion.fdThresholdMm)
{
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
  this->Coregistered = Coregister(first.volume, *this->Anatomy, this->Settings.coregistration,
    [&](double f) { report("co-registration", f); });
  report("co-registration", 1.0);
  this->Corrector = std::make_unique<MotionCorrector>(first.volume, this->Settings.motion);
  this->Window = std::make_unique<SlidingWindowActivity>(this->Grid, this->Settings.activity);
}

VolumeProcessing SessionPipeline::Process(const AcquiredVolume& volume, bool computeMap)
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
    const Volume corrected = Realign(volume.volume, p.motion.motion);
    p.quality = this->QualityOfRun.Add(volume.index, p.acquisitionS, corrected, p.motion.fdMm);
    p.realignMs = MsSince(start);
    start = std::chrono::steady_clock::now();
    this->Window->AddVolume(corrected, p.acquisitionS);
    p.windowMs = MsSince(start);
    p.processed = true;
  }
  catch (const InputError& e)
  {
    p.problem = e.what();
    return p;
  }
  if (computeMap && this->Window->Ready())
  {
    start = std::chrono::steady_clock::now();
    const bool fdr = this->Settings.fdrQ > 0.0;
    const double above = this->Settings.showAbove > 0.0 ? this->Settings.showAbove
      : (this->Settings.activity.method == ActivityMethod::Glm ? 5.0 : 0.9);
    // Nothing glows before the window is full. With fewer volumes a noise voxel's rho is
    // larger (at 10-20 volumes most of the brain passes 0.9); a threshold raised to the same
    // null tail probability for the volumes in the window (Bartlett, restricted CCA) was
    // measured on a simulated motor run with 1.5 mm motion: before the window filled it showed
    // mostly false positives (at 18 volumes 104 wrong voxels and no right one, at 27, 521 and
    // 22) while with it full 91 right and 218 wrong ones, so an early glow would mislead.
    p.windowFull = this->Window->Samples() >= this->Window->WindowVolumes();
    p.showThreshold = p.windowFull ? above : std::numeric_limits<double>::infinity();
    // The live map is exact where it can be shown: a voxel whose bound on |rho| is below the
    // threshold cannot be, so it is not solved and holds 0 (ActivityMap::exactFrom); the
    // exports ask for the exact map everywhere (Map()). FDR needs every voxel's p-value.
    MapRequest request;
    request.pvalues = fdr;
    request.exactFrom = fdr ? 0.0 : p.showThreshold;
    auto map = std::make_shared<ActivityMap>(this->Window->Compute(request));
    auto shown = std::make_shared<Volume>(map->value);
    if (fdr)
    {
      const auto& mask = this->Window->Mask();
      std::vector<double> tested;
      for (std::size_t v = 0; v < mask.size(); ++v)
      {
        if (mask[v])
        {
          tested.push_back(map->pvalue.Data()[v]);
        }
      }
      p.fdrThreshold = FdrThreshold(std::move(tested), this->Settings.fdrQ);
    }
    auto& values = shown->Data();
    for (std::size_t v = 0; v < values.size(); ++v)
    {
      const bool significant = !fdr || (p.fdrThreshold > 0.0 && map->pvalue.Data()[v] <= p.fdrThreshold);
      if (!(values[v] >= p.showThreshold) || !significant)
      {
        values[v] = 0.0f;
      }
      else
      {
        ++p.shownVoxels;
      }
    }
    p.mapMs = MsSince(start);
    this->Latest = std::move(map);
    this->Shown = std::move(shown);
    p.mapComputed = true;
  }
  return p;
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
  const Eigen::Vector4d ijk = this->Grid.WorldToIndex() * this->Coregistered.fmriToT1.inverse() * t1WorldMm.homogeneous();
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
