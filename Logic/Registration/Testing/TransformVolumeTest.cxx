#include "InputError.h"
#include "TransformVolume.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace neuroglow;

namespace
{
// A smooth, band-limited pattern on a 2 mm grid.
Volume Pattern(Geometry g)
{
  Volume v(g);
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const Eigen::Vector3d w = g.IndexToWorld(Eigen::Vector3d(i, j, k));
        v.At(i, j, k) = static_cast<float>(
          100.0 + 30.0 * std::sin(0.6 * w.x()) * std::cos(0.4 * w.y()) + 5.0 * std::sin(0.3 * w.z()));
      }
  return v;
}

Geometry Grid()
{
  Geometry g;
  g.dims = { 32, 32, 16 };
  g.spacing = { 2.0, 2.0, 2.0 };
  g.origin = { -31.0, -31.0, -15.0 };
  return g;
}
} // namespace

TEST(TransformVolume, AWholeVoxelShiftMovesValuesExactlyWithBothInterpolations)
{
  const Volume v = Pattern(Grid());
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift(0, 3) = 2.0; // one voxel along x
  for (Interpolation method : { Interpolation::Linear, Interpolation::WindowedSinc })
  {
    const Volume out = TransformVolume(v, v.GetGeometry(), shift, method);
    for (int k = 0; k < 16; ++k)
      for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 30; ++i)
          ASSERT_NEAR(out.At(i, j, k), v.At(i + 1, j, k), 1e-3) << i << "," << j << "," << k;
    EXPECT_EQ(out.At(31, 5, 5), 0.0f) << "off the grid: outside value";
  }
}

TEST(TransformVolume, WindowedSincIsCloserThanTrilinearOnAHalfVoxelShift)
{
  const Geometry g = Grid();
  const Volume v = Pattern(g);
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift(0, 3) = 1.0; // half a voxel
  Geometry shifted = g;
  shifted.origin[0] += 1.0;
  const Volume truth = Pattern(shifted); // the pattern evaluated at the shifted points
  double errLinear = 0.0, errSinc = 0.0;
  const Volume linear = TransformVolume(v, g, shift, Interpolation::Linear);
  const Volume sinc = TransformVolume(v, g, shift, Interpolation::WindowedSinc);
  for (int k = 4; k < 12; ++k)
    for (int j = 4; j < 28; ++j)
      for (int i = 4; i < 28; ++i)
      {
        errLinear = std::max(errLinear, std::abs(double(linear.At(i, j, k)) - truth.At(i, j, k)));
        errSinc = std::max(errSinc, std::abs(double(sinc.At(i, j, k)) - truth.At(i, j, k)));
      }
  EXPECT_GT(errLinear, 1.0);
  EXPECT_LT(errSinc, 0.25 * errLinear) << "linear " << errLinear << ", sinc " << errSinc;
  EXPECT_THROW(ParseInterpolation("cubic"), InputError);
}
