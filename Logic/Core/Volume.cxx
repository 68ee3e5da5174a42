#include "Volume.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace neuroglow
{

std::size_t Geometry::VoxelCount() const
{
  return static_cast<std::size_t>(std::max(this->dims[0], 0)) * static_cast<std::size_t>(std::max(this->dims[1], 0)) *
    static_cast<std::size_t>(std::max(this->dims[2], 0));
}

Eigen::Matrix4d Geometry::IndexToWorld() const
{
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const Eigen::Vector3d s(this->spacing[0], this->spacing[1], this->spacing[2]);
  m.topLeftCorner<3, 3>() = this->direction * s.asDiagonal();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(this->origin[0], this->origin[1], this->origin[2]);
  return m;
}

Eigen::Matrix4d Geometry::WorldToIndex() const
{
  return this->IndexToWorld().inverse();
}

Eigen::Vector3d Geometry::IndexToWorld(const Eigen::Vector3d& ijk) const
{
  return (this->IndexToWorld() * ijk.homogeneous()).head<3>();
}

std::array<double, 6> Geometry::WorldBounds() const
{
  std::array<double, 6> b{ std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
    std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
    -std::numeric_limits<double>::max() };
  const Eigen::Matrix4d m = this->IndexToWorld();
  for (int corner = 0; corner < 8; ++corner)
  {
    const Eigen::Vector4d ijk((corner & 1) ? this->dims[0] - 1 : 0, (corner & 2) ? this->dims[1] - 1 : 0,
      (corner & 4) ? this->dims[2] - 1 : 0, 1.0);
    const Eigen::Vector4d w = m * ijk;
    for (int a = 0; a < 3; ++a)
    {
      b[2 * a] = std::min(b[2 * a], w[a]);
      b[2 * a + 1] = std::max(b[2 * a + 1], w[a]);
    }
  }
  return b;
}

bool Geometry::SameGrid(const Geometry& other, double toleranceMm) const
{
  if (this->dims != other.dims)
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (std::abs(this->spacing[a] - other.spacing[a]) > toleranceMm ||
      std::abs(this->origin[a] - other.origin[a]) > toleranceMm)
    {
      return false;
    }
  }
  return (this->direction - other.direction).cwiseAbs().maxCoeff() <= 1e-6;
}

Volume::Volume(const Geometry& geometry, int components)
  : Geom(geometry)
  , Components(components)
  , Voxels(geometry.VoxelCount() * static_cast<std::size_t>(components), 0.0f)
{
}

float Volume::SampleIndex(const Eigen::Vector3d& ijk, int c, float outside) const
{
  const auto& d = this->Geom.dims;
  // Voxel centres span [0, d-1]; allow exactly the edge, nothing beyond.
  if (!(ijk[0] >= 0.0 && ijk[1] >= 0.0 && ijk[2] >= 0.0 && ijk[0] <= d[0] - 1 && ijk[1] <= d[1] - 1 &&
        ijk[2] <= d[2] - 1))
  {
    return outside;
  }
  int i0[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    i0[a] = std::min(static_cast<int>(ijk[a]), std::max(d[a] - 2, 0));
    f[a] = ijk[a] - i0[a];
  }
  const int i1 = std::min(i0[0] + 1, d[0] - 1);
  const int j1 = std::min(i0[1] + 1, d[1] - 1);
  const int k1 = std::min(i0[2] + 1, d[2] - 1);
  const double c00 = this->At(i0[0], i0[1], i0[2], c) * (1 - f[0]) + this->At(i1, i0[1], i0[2], c) * f[0];
  const double c10 = this->At(i0[0], j1, i0[2], c) * (1 - f[0]) + this->At(i1, j1, i0[2], c) * f[0];
  const double c01 = this->At(i0[0], i0[1], k1, c) * (1 - f[0]) + this->At(i1, i0[1], k1, c) * f[0];
  const double c11 = this->At(i0[0], j1, k1, c) * (1 - f[0]) + this->At(i1, j1, k1, c) * f[0];
  const double c0 = c00 * (1 - f[1]) + c10 * f[1];
  const double c1 = c01 * (1 - f[1]) + c11 * f[1];
  return static_cast<float>(c0 * (1 - f[2]) + c1 * f[2]);
}

float Volume::NearestIndex(const Eigen::Vector3d& ijk, int c, float outside) const
{
  const auto& d = this->Geom.dims;
  const long i = std::lround(ijk[0]), j = std::lround(ijk[1]), k = std::lround(ijk[2]);
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    return outside;
  }
  return this->At(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k), c);
}

float RobustMaximum(const std::vector<float>& voxels)
{
  std::vector<float> positive;
  std::copy_if(voxels.begin(), voxels.end(), std::back_inserter(positive), [](float v) { return v > 0.0f; });
  if (positive.empty())
  {
    return 0.0f;
  }
  const auto at = positive.begin() + static_cast<std::ptrdiff_t>(0.98 * static_cast<double>(positive.size() - 1));
  std::nth_element(positive.begin(), at, positive.end());
  return *at;
}

} // namespace neuroglow
