#include "BrainExtraction.h"

#include "BrainMask.h"
#include "HalfResolution.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "RegistrationViews.h"
#include "TransformVolume.h"

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <tuple>
#include <stdexcept>

namespace neuroglow
{
namespace
{
// The Gaussian's sigma whose blurred edge runs from 0.95 to 0.05 over +-band: 1.645 sigma.
constexpr double BandSigmas = 1.645;
constexpr float SureBrain = 0.95f, SureOutside = 0.05f;

Volume VolumeOf(const itkbridge::OwnedImage& image)
{
  Geometry g;
  g.dims = image.view.dims;
  g.spacing = image.view.spacing;
  g.origin = image.view.origin;
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      g.direction(a, b) = image.view.direction[3 * a + b];
    }
  }
  Volume v(g);
  v.Data() = image.voxels;
  return v;
}

// The value below which `fraction` of `values` lie (values reordered).
double Quantile(std::vector<float>& values, double fraction)
{
  if (values.empty())
  {
    return 0.0;
  }
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(fraction * (values.size() - 1));
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

// The head on a working grid: voxels above a tenth of the robust maximum (air and its noise out).
VoxelMask HeadOf(const Volume& v)
{
  std::vector<float> positive;
  for (float x : v.Data())
  {
    if (x > 0.0f)
    {
      positive.push_back(x);
    }
  }
  const double cut = 0.1 * Quantile(positive, 0.98);
  VoxelMask head(v.Data().size(), 0);
  for (std::size_t i = 0; i < head.size(); ++i)
  {
    head[i] = v.Data()[i] > cut ? 1 : 0;
  }
  return head;
}

Eigen::Vector3d CentreOf(const Volume& v, const VoxelMask& mask)
{
  const auto& d = v.GetGeometry().dims;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        if (mask[v.Offset(i, j, k)])
        {
          sum += Eigen::Vector3d(i, j, k);
          count += 1.0;
        }
      }
    }
  }
  if (count < 1.0)
  {
    throw InputError("brain extraction: the T1 shows no head (nothing above a tenth of its robust maximum)");
  }
  return v.GetGeometry().IndexToWorld(Eigen::Vector3d(sum / count));
}

// Template world -> T1 world: affine Mattes MI from the heads' centres, on the working grids.
itkbridge::RegistrationResult RegisterToTemplate(const Volume& t1, const BrainTemplate& tmpl,
  const BrainExtractionSettings& s, const std::function<void(double)>& progress)
{
  const auto& spacing = t1.GetGeometry().spacing;
  const double working = std::max(s.workingMm, *std::min_element(spacing.begin(), spacing.end()));
  const itkbridge::OwnedImage fixedImage = itkbridge::SmoothAndResample(ViewOf(tmpl.head), working);
  const itkbridge::OwnedImage movingImage = itkbridge::SmoothAndResample(ViewOf(t1), working);
  const Volume fixed = VolumeOf(fixedImage), moving = VolumeOf(movingImage);
  const VoxelMask fixedHead = HeadOf(fixed);
  const Eigen::Vector3d fixedCentre = CentreOf(fixed, fixedHead);
  const Eigen::Vector3d movingCentre = CentreOf(moving, HeadOf(moving));

  itkbridge::RegistrationRequest r;
  r.metric = itkbridge::MetricKind::MattesMutualInformation;
  r.transform = itkbridge::TransformKind::Affine;
  r.levels = { { 2, 1.0, s.iterations }, { 1, 0.0, s.iterations } };
  r.samplingFraction = s.samplingFraction;
  r.randomSeed = s.seed;
  r.histogramBins = s.histogramBins;
  r.maxStepMm = s.maxStepMm;
  r.minStepMm = s.minStepMm;
  r.radiusMm = 70.0; // about a head's radius: a matrix entry's step moves its surface by the step
  r.centre = { fixedCentre.x(), fixedCentre.y(), fixedCentre.z() };
  Eigen::Matrix4d initial = Eigen::Matrix4d::Identity();
  initial.topRightCorner<3, 1>() = movingCentre - fixedCentre;
  r.initial = ToAffine(initial);
  const int budget = s.iterations;
  if (progress)
  {
    r.onIteration = [&progress, budget](int level, int iteration, double) {
      progress(0.8 * std::min(1.0, (level + std::min(1.0, (iteration + 1.0) / budget)) / 2.0));
    };
  }
  try
  {
    return itkbridge::Register(fixedImage.view, fixedHead, movingImage.view, r);
  }
  catch (const std::runtime_error& failure)
  {
    throw InputError(
      std::string("brain extraction: the T1 does not register to the template (") + failure.what() + ")");
  }
}

// The template's brain probability on the T1 grid: its mask blurred across the band, carried back.
Volume CarriedProbability(
  const BrainTemplate& tmpl, const Geometry& grid, const Eigen::Matrix4d& gridToTemplate, double bandMm)
{
  const auto& spacing = tmpl.brain.GetGeometry().spacing;
  const double sigmaVoxels = bandMm / BandSigmas / *std::min_element(spacing.begin(), spacing.end());
  const Volume blurred = sigmaVoxels > 0.05 ? GaussianSmoothed(tmpl.brain, sigmaVoxels) : tmpl.brain;
  return TransformVolume(blurred, grid, gridToTemplate, Interpolation::Linear, 0.0f);
}

// The band's tissue range from the sure brain's intensities: [dark, bright].
std::pair<double, double> TissueRange(const Volume& t1, const Volume& probability, const BrainExtractionSettings& s)
{
  std::vector<float> sure;
  const auto& p = probability.Data();
  for (std::size_t v = 0; v < p.size(); ++v)
  {
    if (p[v] >= SureBrain)
    {
      sure.push_back(t1.Data()[v]);
    }
  }
  if (sure.size() < 64)
  {
    throw InputError("brain extraction: the template's brain falls outside the T1 (no overlap)");
  }
  const double median = Quantile(sure, 0.5);
  const double top = Quantile(sure, 0.99);
  return { s.darkFraction * median, s.brightFraction * top };
}
} // namespace

std::string DefaultBrainTemplateFolder()
{
  const char* overridden = std::getenv("NEUROGLOW_BRAIN_TEMPLATE");
  return overridden && *overridden ? overridden : "/usr/share/mricron/templates";
}

BrainTemplate ReadBrainTemplate(const std::string& folder)
{
  const std::filesystem::path dir(folder);
  for (const char* name : { "ch2.nii.gz", "ch2bet.nii.gz" })
  {
    if (!std::filesystem::is_regular_file(dir / name))
    {
      throw InputError("brain extraction: no template " + (dir / name).string() +
        " (install Debian's mricron-data, or give --brain-template DIR with ch2.nii.gz and ch2bet.nii.gz)");
    }
  }
  BrainTemplate t;
  t.head = ReadNiftiVolume((dir / "ch2.nii.gz").string());
  const Volume bet = ReadNiftiVolume((dir / "ch2bet.nii.gz").string());
  if (!bet.GetGeometry().SameGrid(t.head.GetGeometry()) || bet.GetComponents() != 1 || t.head.GetComponents() != 1)
  {
    throw InputError(
      "brain extraction: " + folder + ": ch2.nii.gz and ch2bet.nii.gz are not scalar volumes on one grid");
  }
  t.brain = Volume(bet.GetGeometry());
  for (std::size_t v = 0; v < bet.Data().size(); ++v)
  {
    t.brain.Data()[v] = bet.Data()[v] > 0.0f ? 1.0f : 0.0f;
  }
  return t;
}

VoxelMask CarriedBrainMask(const BrainTemplate& tmpl, const Geometry& grid, const Eigen::Matrix4d& gridToTemplate)
{
  const Volume carried = TransformVolume(tmpl.brain, grid, gridToTemplate, Interpolation::Linear, 0.0f);
  VoxelMask mask(carried.Data().size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    mask[v] = carried.Data()[v] >= 0.5f ? 1 : 0;
  }
  return mask;
}

BrainExtractionResult ExtractBrain(const Volume& t1, const BrainTemplate& tmpl, const BrainExtractionSettings& s,
  const std::function<void(double)>& progress)
{
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!IsRegistrable(t1, &why))
  {
    throw InputError("brain extraction: the T1 is unusable: " + why);
  }
  if (!(s.workingMm > 0.0) || s.iterations < 1 || !(s.edgeBandMm >= 0.0) || s.histogramBins < 8 ||
    !(s.samplingFraction > 0.0 && s.samplingFraction <= 1.0))
  {
    throw InputError("brain extraction: working spacing > 0, iterations >= 1, band >= 0 mm, bins >= 8 and "
                     "sampling in (0, 1] are needed");
  }
  BrainExtractionResult out;
  const itkbridge::RegistrationResult registered = RegisterToTemplate(t1, tmpl, s, progress);
  out.t1ToTemplate = ToMatrix(registered.transform).inverse();
  out.metric = registered.metric;
  out.iterations = registered.iterations;
  out.converged = registered.converged;

  const Volume probability = CarriedProbability(tmpl, t1.GetGeometry(), out.t1ToTemplate, s.edgeBandMm);
  std::tie(out.darkThreshold, out.brightThreshold) = TissueRange(t1, probability, s);
  const auto& p = probability.Data();
  const auto& intensity = t1.Data();
  VoxelMask mask(p.size(), 0);
  for (std::size_t v = 0; v < p.size(); ++v)
  {
    const bool tissue = intensity[v] >= out.darkThreshold && intensity[v] <= out.brightThreshold;
    mask[v] = p[v] >= SureBrain || (p[v] > SureOutside && tissue) ? 1 : 0;
  }
  if (progress)
  {
    progress(0.9);
  }
  const auto& dims = t1.GetGeometry().dims;
  out.mask = FilledHoles(LargestComponent(mask, dims), dims);
  out.voxels = CountInside(out.mask);
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (progress)
  {
    progress(1.0);
  }
  return out;
}

Volume BrainOnly(const Volume& t1, const VoxelMask& mask)
{
  if (t1.GetComponents() != 1 || mask.size() != t1.Data().size())
  {
    throw std::invalid_argument("BrainOnly: a scalar T1 and a mask on its grid are needed");
  }
  Volume brain = t1;
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    brain.Data()[v] = mask[v] ? brain.Data()[v] : 0.0f;
  }
  return brain;
}

Volume MaskVolume(const Geometry& grid, const VoxelMask& mask)
{
  Volume v(grid);
  if (mask.size() != v.Data().size())
  {
    throw std::invalid_argument("MaskVolume: the mask is not on the grid");
  }
  std::transform(mask.begin(), mask.end(), v.Data().begin(), [](unsigned char m) { return m ? 1.0f : 0.0f; });
  return v;
}

BrainChoice ParseBrainChoice(const std::string& name)
{
  if (name == "auto")
  {
    return BrainChoice::Auto;
  }
  if (name == "off")
  {
    return BrainChoice::Off;
  }
  throw InputError("--brain '" + name + "': expected auto or off");
}

std::string BrainChoiceName(BrainChoice choice)
{
  return choice == BrainChoice::Auto ? "auto" : "off";
}

T1ForDisplay ChooseT1ForDisplay(const std::shared_ptr<const Volume>& t1, BrainChoice choice,
  const std::string& templateFolder, const std::function<void(double)>& progress)
{
  T1ForDisplay shown;
  shown.t1 = t1;
  if (choice == BrainChoice::Off)
  {
    return shown;
  }
  try
  {
    const BrainTemplate tmpl =
      ReadBrainTemplate(templateFolder.empty() ? DefaultBrainTemplateFolder() : templateFolder);
    shown.brain = ExtractBrain(*t1, tmpl, {}, progress);
    shown.t1 = std::make_shared<const Volume>(BrainOnly(*t1, shown.brain->mask));
  }
  catch (const InputError& e)
  {
    shown.note = std::string(e.what()) + "; showing the whole T1, scalp included (the glow may be hidden under it)";
  }
  return shown;
}

} // namespace neuroglow
