#include "LaoReference.h"

#include "InputError.h"

#include <vtkSMPTools.h>

#include <cmath>
#include <limits>

namespace neuroglow
{
namespace
{

/// Marches the rays of one voxel; calls `sample(index position, transmittance)` at every
/// step s_i with the transmittance exp(-D sum_{j<i} tau_j) from the offset to that step.
template <typename Sample>
void MarchRays(const Volume& tau, const LaoSettings& s, const Eigen::Vector3d& origin,
  const Eigen::Matrix3d& worldToIndex, const Eigen::Vector3d& direction, Sample&& sample)
{
  const double step = s.StepMm();
  const Eigen::Vector3d indexPerMm = worldToIndex * direction;
  double opticalDepth = 0.0;
  for (int i = 0; i < s.steps; ++i)
  {
    const Eigen::Vector3d p = origin + (s.offsetMm + i * step) * indexPerMm;
    sample(p, std::exp(-opticalDepth));
    opticalDepth += step * tau.SampleIndex(p);
  }
}

Eigen::Matrix3d LinearWorldToIndex(const Geometry& g)
{
  return g.WorldToIndex().topLeftCorner<3, 3>();
}

template <typename PerVoxel>
void ForSlices(const Geometry& g, int sliceStep, PerVoxel&& perVoxel)
{
  if (sliceStep < 1)
  {
    throw InputError("LAO: the slice step must be at least 1");
  }
  vtkSMPTools::For(0, g.dims[2], [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
    {
      const bool computed = k % sliceStep == 0;
      for (int j = 0; j < g.dims[1]; ++j)
      {
        for (int i = 0; i < g.dims[0]; ++i)
        {
          perVoxel(Eigen::Vector3i(i, j, k), computed);
        }
      }
    }
  });
}

} // namespace

double AmbientLightAt(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, const Eigen::Vector3i& voxel)
{
  const Eigen::Vector3d origin = voxel.cast<double>();
  const Eigen::Matrix3d toIndex = LinearWorldToIndex(tau.GetGeometry());
  double light = 0.0;
  for (int k = 0; k < directions.Count(); ++k)
  {
    double sum = 0.0;
    MarchRays(tau, settings, origin, toIndex, directions.world[k],
      [&](const Eigen::Vector3d&, double transmittance) { sum += transmittance; });
    light += directions.weights[k] * sum / settings.steps;
  }
  return light;
}

Eigen::Vector3d AmbientEmissionAt(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions, const Eigen::Vector3i& voxel)
{
  const Eigen::Vector3d origin = voxel.cast<double>();
  const Eigen::Matrix3d toIndex = LinearWorldToIndex(tau.GetGeometry());
  const double step = settings.StepMm();
  Eigen::Vector3d glow = Eigen::Vector3d::Zero();
  for (int k = 0; k < directions.Count(); ++k)
  {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    MarchRays(tau, settings, origin, toIndex, directions.world[k], [&](const Eigen::Vector3d& p, double transmittance) {
      for (int c = 0; c < 3; ++c)
      {
        sum[c] += step * emission.SampleIndex(p, c) * transmittance;
      }
    });
    glow += directions.weights[k] * sum;
  }
  return glow;
}

Volume AmbientLightReference(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, int sliceStep)
{
  ValidateLaoInputs(tau, settings, directions);
  Volume light(tau.GetGeometry());
  ForSlices(tau.GetGeometry(), sliceStep, [&](const Eigen::Vector3i& v, bool computed) {
    light.At(v[0], v[1], v[2]) = computed ? static_cast<float>(AmbientLightAt(tau, settings, directions, v))
                                          : std::numeric_limits<float>::quiet_NaN();
  });
  return light;
}

Volume AmbientEmissionReference(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions, int sliceStep)
{
  ValidateLaoInputs(tau, settings, directions);
  if (emission.GetComponents() != 3 || !emission.GetGeometry().SameGrid(tau.GetGeometry()))
  {
    throw InputError("LAO: the emission must be RGB on the extinction's grid");
  }
  Volume glow(tau.GetGeometry(), 3);
  ForSlices(tau.GetGeometry(), sliceStep, [&](const Eigen::Vector3i& v, bool computed) {
    const Eigen::Vector3d e = computed ? AmbientEmissionAt(tau, emission, settings, directions, v)
                                       : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    for (int c = 0; c < 3; ++c)
    {
      glow.At(v[0], v[1], v[2], c) = static_cast<float>(e[c]);
    }
  });
  return glow;
}

} // namespace neuroglow
