#include "Coregistration.h"

#include "BrainMask.h"
#include "InputError.h"
#include "RegistrationViews.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace neuroglow
{
namespace
{
Eigen::Vector3d GridCentre(const Geometry& g)
{
  return g.IndexToWorld(Eigen::Vector3d(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)));
}

// Intensity-weighted centre (world mm) of the voxels where `mask` is set (all when empty).
Eigen::Vector3d CentreOfMass(const Volume& v, const std::vector<unsigned char>& mask)
{
  const auto& d = v.GetGeometry().dims;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        const std::size_t at = v.Offset(i, j, k);
        const double w = std::max(0.0f, v.Data()[at]);
        if (w > 0.0 && (mask.empty() || mask[at]))
        {
          sum += w * Eigen::Vector3d(i, j, k);
          weight += w;
        }
      }
    }
  }
  if (!(weight > 0.0))
  {
    throw InputError("co-registration: a volume has no positive voxels for its centre of mass");
  }
  return v.GetGeometry().IndexToWorld(Eigen::Vector3d(sum / weight));
}
} // namespace

CoregistrationStart ParseCoregistrationStart(const std::string& name)
{
  if (name == "header")
  {
    return CoregistrationStart::Header;
  }
  if (name == "geometry")
  {
    return CoregistrationStart::Geometry;
  }
  if (name == "moments")
  {
    return CoregistrationStart::CentreOfMass;
  }
  throw InputError("co-registration start '" + name + "': expected header, geometry or moments");
}

CoregistrationResult Coregister(
  const Volume& epi, const Volume& t1, const CoregistrationSettings& s, const std::function<void(double)>& progress)
{
  if (s.levels < 1 || s.levels > 5 || s.iterations < 1 || !(s.samplingFraction > 0.0 && s.samplingFraction <= 1.0) ||
    !(s.t1WorkingMm > 0.0) || s.histogramBins < 8)
  {
    throw InputError("co-registration: levels must be 1-5, iterations >= 1, sampling in (0, 1], "
                     "T1 working spacing > 0, histogram bins >= 8");
  }
  std::string why;
  if (!IsRegistrable(t1, &why))
  {
    throw InputError("co-registration: the T1 is unusable: " + why);
  }
  const auto start = std::chrono::steady_clock::now();
  const BrainMask mask = AutomaticBrainMask(epi); // refuses a non-finite or empty EPI

  const Eigen::Vector3d centre = GridCentre(epi.GetGeometry());
  Eigen::Matrix4d initial = Eigen::Matrix4d::Identity();
  if (s.start == CoregistrationStart::Geometry)
  {
    initial.topRightCorner<3, 1>() = GridCentre(t1.GetGeometry()) - centre;
  }
  else if (s.start == CoregistrationStart::CentreOfMass)
  {
    initial.topRightCorner<3, 1>() = CentreOfMass(t1, {}) - CentreOfMass(epi, mask.inside);
  }

  itkbridge::RegistrationRequest r;
  r.metric = itkbridge::MetricKind::MattesMutualInformation;
  r.transform = s.affine ? itkbridge::TransformKind::Affine : itkbridge::TransformKind::Rigid;
  r.levels.clear();
  for (int l = s.levels - 1; l >= 0; --l)
  {
    r.levels.push_back({ 1 << l, l > 0 ? static_cast<double>(1 << (l - 1)) : 0.0, s.iterations });
  }
  r.samplingFraction = s.samplingFraction;
  r.randomSeed = s.seed;
  r.histogramBins = s.histogramBins;
  r.maxStepMm = s.maxStepMm;
  r.minStepMm = s.minStepMm;
  r.centre = { centre.x(), centre.y(), centre.z() };
  r.initial = ToAffine(initial);
  const int levels = s.levels;
  const int budget = s.iterations;
  if (progress)
  {
    r.onIteration = [&progress, levels, budget](int level, int iteration, double) {
      progress(std::min(1.0, (level + std::min(1.0, (iteration + 1.0) / budget)) / levels));
    };
  }

  CoregistrationResult out;
  try
  {
    const double working =
      std::max(s.t1WorkingMm, *std::min_element(t1.GetGeometry().spacing.begin(), t1.GetGeometry().spacing.end()));
    const itkbridge::OwnedImage t1Working = itkbridge::SmoothAndResample(ViewOf(t1), working);
    const itkbridge::RegistrationResult result = itkbridge::Register(ViewOf(epi), mask.inside, t1Working.view, r);
    out.fmriToT1 = ToMatrix(result.transform);
    out.metric = result.metric;
    out.iterations = result.iterations;
    out.converged = result.converged;
    out.stopReason = result.stopReason;
  }
  catch (const std::runtime_error& failure)
  {
    throw InputError(std::string("co-registration failed: ") + failure.what());
  }
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (progress)
  {
    progress(1.0);
  }
  return out;
}

} // namespace neuroglow
