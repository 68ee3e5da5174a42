#include "Volume.h"
#include "VolumeImageData.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>

using neuroglow::Geometry;
using neuroglow::Volume;

namespace
{
Geometry ObliqueGrid()
{
  Geometry g;
  g.dims = { 5, 6, 7 };
  g.spacing = { 2.0, 3.0, 4.0 };
  g.origin = { -10.0, 20.0, 5.0 };
  g.direction = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return g;
}
} // namespace

TEST(Geometry, MapsIndexToWorldThroughDirectionAndSpacing)
{
  const Geometry g = ObliqueGrid();
  const Eigen::Vector3d ijk(1, 2, 3);
  const Eigen::Vector3d expected = Eigen::Vector3d(-10, 20, 5) + g.direction.col(0) * 2.0 * 1 +
    g.direction.col(1) * 3.0 * 2 + g.direction.col(2) * 4.0 * 3;
  EXPECT_LT((g.IndexToWorld(ijk) - expected).norm(), 1e-12);
  const Eigen::Vector4d back = g.WorldToIndex() * expected.homogeneous();
  EXPECT_LT((back.head<3>() - ijk).norm(), 1e-12);
}

TEST(Geometry, WorldBoundsAreTheBoxOfTheVoxelCentreCorners)
{
  const Geometry g = ObliqueGrid();
  const auto b = g.WorldBounds();
  for (int c = 0; c < 8; ++c)
  {
    const Eigen::Vector3d corner((c & 1) ? 4 : 0, (c & 2) ? 5 : 0, (c & 4) ? 6 : 0);
    const Eigen::Vector3d w = g.IndexToWorld(corner);
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_GE(w[a], b[2 * a] - 1e-9);
      EXPECT_LE(w[a], b[2 * a + 1] + 1e-9);
    }
  }
  // Each bound is reached by some corner.
  Geometry axis;
  axis.dims = { 3, 4, 5 };
  axis.spacing = { 2, 2, 2 };
  axis.origin = { 1, 2, 3 };
  const auto ab = axis.WorldBounds();
  EXPECT_DOUBLE_EQ(ab[0], 1.0);
  EXPECT_DOUBLE_EQ(ab[1], 5.0);
  EXPECT_DOUBLE_EQ(ab[3], 8.0);
  EXPECT_DOUBLE_EQ(ab[5], 11.0);
}

TEST(Geometry, SameGridNoticesAnyDifference)
{
  const Geometry g = ObliqueGrid();
  EXPECT_TRUE(g.SameGrid(g));
  Geometry other = g;
  other.origin[1] += 0.01;
  EXPECT_FALSE(g.SameGrid(other));
  other = g;
  other.dims[2] = 8;
  EXPECT_FALSE(g.SameGrid(other));
}

TEST(Volume, TrilinearSamplingIsExactForALinearField)
{
  Geometry g;
  g.dims = { 4, 5, 6 };
  Volume v(g);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 4; ++i)
        v.At(i, j, k) = static_cast<float>(1.0 + 2.0 * i - 3.0 * j + 0.5 * k);
  const Eigen::Vector3d p(1.25, 3.5, 4.75);
  EXPECT_NEAR(v.SampleIndex(p), 1.0 + 2.0 * 1.25 - 3.0 * 3.5 + 0.5 * 4.75, 1e-5);
  // The far edge is inside, just beyond it is not.
  EXPECT_NEAR(v.SampleIndex(Eigen::Vector3d(3, 4, 5)), 1.0 + 6 - 12 + 2.5, 1e-5);
  EXPECT_EQ(v.SampleIndex(Eigen::Vector3d(3.01, 0, 0), 0, -7.0f), -7.0f);
  EXPECT_EQ(v.SampleIndex(Eigen::Vector3d(-0.01, 0, 0), 0, -7.0f), -7.0f);
}

TEST(Volume, StoresComponentsFastest)
{
  Geometry g;
  g.dims = { 2, 2, 1 };
  Volume v(g, 3);
  v.At(1, 0, 0, 2) = 5.0f;
  EXPECT_EQ(v.Data()[1 * 3 + 2], 5.0f);
  EXPECT_EQ(v.Data().size(), 12u);
}

TEST(VolumeImageData, MatricesKeepRowsAndColumnsBetweenEigenAndVtk)
{
  Eigen::Matrix4d m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 0, 0, 0, 1;
  vtkNew<vtkMatrix4x4> v;
  neuroglow::ToVtkMatrix(m, v);
  EXPECT_EQ(v->GetElement(0, 3), 4.0); // row 0, column 3: the x translation
  EXPECT_EQ(v->GetElement(2, 1), 10.0);
  EXPECT_EQ(neuroglow::ToEigen(v), m);
}

namespace neuroglow
{

TEST(RobustMaximum, IsThe98thPercentileOfThePositiveVoxelsAlone)
{
  std::vector<float> voxels(500, 0.0f); // background
  for (int v = 1; v <= 100; ++v)
  {
    voxels.push_back(static_cast<float>(v));
    voxels.push_back(-static_cast<float>(v)); // not counted
  }
  voxels.push_back(1e6f); // one bright outlier moves it by one rank only
  // 101 positive values: the one at rank floor(0.98 x 100) = 98 (0-based) of 1..100, 1e6 is 99.
  EXPECT_EQ(RobustMaximum(voxels), 99.0f);
  EXPECT_EQ(RobustMaximum(std::vector<float>(10, 0.0f)), 0.0f);
}

} // namespace neuroglow
