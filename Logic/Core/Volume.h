#pragma once
// Voxel volumes with their geometry in RAS+ world millimetres (the NIfTI convention).
//
// A voxel index (i, j, k) maps to world by
//   world = origin + direction * diag(spacing) * (i, j, k)
// where origin is the world position (mm) of the centre of voxel (0, 0, 0) and the
// columns of `direction` are the unit RAS directions of the i, j and k axes.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <vector>

namespace neuroglow
{

struct Geometry
{
  std::array<int, 3> dims{ 0, 0, 0 };
  std::array<double, 3> spacing{ 1.0, 1.0, 1.0 }; // mm
  std::array<double, 3> origin{ 0.0, 0.0, 0.0 };  // RAS mm of voxel (0,0,0)'s centre
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();

  std::size_t VoxelCount() const;
  /// 4x4 homogeneous matrix mapping voxel index to RAS world (mm).
  Eigen::Matrix4d IndexToWorld() const;
  /// Inverse of IndexToWorld().
  Eigen::Matrix4d WorldToIndex() const;
  Eigen::Vector3d IndexToWorld(const Eigen::Vector3d& ijk) const;
  /// Axis-aligned RAS box (xmin, xmax, ymin, ymax, zmin, zmax) of the voxel centres, mm.
  std::array<double, 6> WorldBounds() const;
  /// True when both grids have the same dims and agree in spacing, origin and direction.
  bool SameGrid(const Geometry& other, double toleranceMm = 1e-4) const;
};

/// A 3D volume of float voxels with `components` values per voxel (1 for scalars, 3 for RGB).
/// Storage is component-fastest, then i, j, k.
class Volume
{
public:
  Volume() = default;
  /// A zero-filled volume on `geometry`.
  explicit Volume(const Geometry& geometry, int components = 1);

  const Geometry& GetGeometry() const { return this->Geom; }
  int GetComponents() const { return this->Components; }
  bool Empty() const { return this->Voxels.empty(); }

  std::size_t Offset(int i, int j, int k, int c = 0) const
  {
    const auto& d = this->Geom.dims;
    return static_cast<std::size_t>(c) +
      static_cast<std::size_t>(this->Components) *
      (static_cast<std::size_t>(i) +
        static_cast<std::size_t>(d[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(d[1]) * k));
  }
  float& At(int i, int j, int k, int c = 0) { return this->Voxels[this->Offset(i, j, k, c)]; }
  float At(int i, int j, int k, int c = 0) const { return this->Voxels[this->Offset(i, j, k, c)]; }

  std::vector<float>& Data() { return this->Voxels; }
  const std::vector<float>& Data() const { return this->Voxels; }

  /// Trilinear interpolation of component c at a continuous voxel index; `outside` beyond the grid.
  float SampleIndex(const Eigen::Vector3d& ijk, int c = 0, float outside = 0.0f) const;
  /// Nearest-voxel value of component c at a continuous voxel index; `outside` beyond the grid.
  float NearestIndex(const Eigen::Vector3d& ijk, int c = 0, float outside = 0.0f) const;

private:
  Geometry Geom;
  int Components = 1;
  std::vector<float> Voxels;
};

/// The 98th percentile of the positive voxels: a robust "white" level (bright outliers and the
/// empty background do not move it); 0 when no voxel is positive.
float RobustMaximum(const std::vector<float>& voxels);

/// A time series of volumes on one grid (an fMRI run). TR in seconds.
struct VolumeSeries
{
  Geometry geometry;
  double trSeconds = 0.0; // 0 when the file carries no timing (a 3D volume)
  std::vector<Volume> volumes;
};

} // namespace neuroglow
