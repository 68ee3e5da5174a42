// The frames the glow shader moves between, against direct evaluation.
#include "TextureFrames.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

using namespace neuroglow;

namespace
{
Geometry ObliqueGrid()
{
  Geometry g;
  g.dims = { 20, 16, 12 };
  g.spacing = { 3.0, 2.5, 4.0 };
  g.origin = { -31.0, 12.0, -7.5 };
  g.direction = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                  .toRotationMatrix();
  return g;
}
} // namespace

TEST(TextureFrames, TexelCentresMapToVoxelCentresInTheWorld)
{
  const Geometry g = ObliqueGrid();
  const Eigen::Matrix4d m = TextureToWorld(g);
  for (const Eigen::Vector3d& ijk : { Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(19, 15, 11), Eigen::Vector3d(4, 9, 2) })
  {
    const Eigen::Vector4d tex((ijk[0] + 0.5) / 20.0, (ijk[1] + 0.5) / 16.0, (ijk[2] + 0.5) / 12.0, 1.0);
    EXPECT_LT(((m * tex).head<3>() - g.IndexToWorld(ijk)).norm(), 1e-9);
  }
}

TEST(TextureFrames, T1TextureFindsTheSameWorldPointInTheActivityTexture)
{
  Geometry t1;
  t1.dims = { 50, 60, 40 };
  t1.spacing = { 1.0, 1.2, 0.9 };
  t1.origin = { -25.0, -30.0, -18.0 };
  const Geometry fmri = ObliqueGrid();
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  fmriToT1.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  fmriToT1.topRightCorner<3, 1>() = Eigen::Vector3d(4.0, -2.0, 7.0);

  const Eigen::Matrix4d m = T1TextureToActivityTexture(t1, fmri, fmriToT1);
  // A T1 texture point, through the world, back to the fMRI voxel it shows.
  const Eigen::Vector4d t1Tex(0.3, 0.55, 0.7, 1.0);
  const Eigen::Vector4d t1World = TextureToWorld(t1) * t1Tex;
  const Eigen::Vector4d fmriWorld = fmriToT1.inverse() * t1World;
  const Eigen::Vector4d expected = TextureToWorld(fmri).inverse() * fmriWorld;
  EXPECT_LT((m * t1Tex - expected).norm(), 1e-9);
}

TEST(TextureFrames, ColumnMajorIsWhatOpenGlReads)
{
  Eigen::Matrix4d m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16;
  float f[16];
  ToColumnMajor(m, f);
  EXPECT_EQ(f[1], 5.0f);  // column 0, row 1
  EXPECT_EQ(f[12], 4.0f); // column 3, row 0: the translation x
}
