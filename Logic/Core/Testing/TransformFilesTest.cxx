#include "InputError.h"
#include "Resample.h"
#include "RigidTransform.h"
#include "TestData.h"
#include "TransformFiles.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <fstream>

using namespace neuroglow;
using neuroglow::testing::ScratchDir;

TEST(RigidTransform, RotatesAboutTheCentreAndThenTranslates)
{
  RigidParameters p;
  p.rotationRad = Eigen::Vector3d(0.1, -0.2, 0.3);
  p.translationMm = Eigen::Vector3d(1, 2, 3);
  const Eigen::Vector3d centre(10, -5, 20);
  const Eigen::Matrix4d m = RigidMatrix(p, centre);
  // The centre moves only by the translation.
  EXPECT_LT(((m * centre.homogeneous()).head<3>() - (centre + p.translationMm)).norm(), 1e-12);
  // R = Rz Ry Rx, orthonormal.
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
  EXPECT_LT((r - expected).norm(), 1e-12);
}

TEST(TransformFiles, MatrixAndMotionFilesRoundTrip)
{
  ScratchDir dir;
  RigidParameters p;
  p.rotationRad = Eigen::Vector3d(0.01, 0.02, -0.03);
  p.translationMm = Eigen::Vector3d(-1.5, 0.25, 2);
  const Eigen::Matrix4d m = RigidMatrix(p, Eigen::Vector3d(3, 4, 5));
  WriteMatrixFile(dir.File("m.txt"), m);
  EXPECT_LT((ReadMatrixFile(dir.File("m.txt")) - m).norm(), 1e-8);

  const std::vector<Eigen::Matrix4d> motion{ Eigen::Matrix4d::Identity(), m, m.inverse() };
  WriteMotionTsv(dir.File("motion.tsv"), motion);
  const auto back = ReadMotionTsv(dir.File("motion.tsv"));
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
  {
    EXPECT_LT((back[i] - motion[i]).norm(), 1e-8);
  }
  std::ifstream header(dir.File("motion.tsv"));
  std::string first;
  std::getline(header, first);
  EXPECT_EQ(first, "volume\tm00\tm01\tm02\tm03\tm10\tm11\tm12\tm13\tm20\tm21\tm22\tm23");
}

TEST(TransformFiles, RefusesMalformedFiles)
{
  ScratchDir dir;
  std::ofstream(dir.File("short.txt")) << "1 0 0 0\n0 1 0 0\n";
  EXPECT_THROW(ReadMatrixFile(dir.File("short.txt")), InputError);
  std::ofstream(dir.File("long.txt")) << "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n7\n";
  EXPECT_THROW(ReadMatrixFile(dir.File("long.txt")), InputError);
  std::ofstream(dir.File("bad.tsv")) << "volume\tm00\n0\t1\t0\n";
  EXPECT_THROW(ReadMotionTsv(dir.File("bad.tsv")), InputError);
  EXPECT_THROW(ReadMatrixFile(dir.File("absent.txt")), InputError);
}

TEST(Resample, ATranslatedCopyLinesUpAgainThroughTheTransform)
{
  Geometry g;
  g.dims = { 10, 8, 6 };
  g.spacing = { 2, 2, 3 };
  g.origin = { -9, -7, -7.5 };
  Volume source(g);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 10; ++i)
      {
        const Eigen::Vector3d w = g.IndexToWorld(Eigen::Vector3d(i, j, k));
        source.At(i, j, k) = static_cast<float>(1.0 + 0.5 * w.x() - 0.25 * w.y() + 0.1 * w.z());
      }
  // Sampling at p + (2, 0, 0): the value of the linear field there, inside the grid.
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift(0, 3) = 2.0;
  const Volume moved = ResampleToGrid(source, g, shift, -1.0f);
  const Eigen::Vector3d w = g.IndexToWorld(Eigen::Vector3d(3, 4, 2));
  EXPECT_NEAR(moved.At(3, 4, 2), 1.0 + 0.5 * (w.x() + 2.0) - 0.25 * w.y() + 0.1 * w.z(), 1e-5);
  EXPECT_EQ(moved.At(9, 4, 2), -1.0f); // shifted beyond the source
  // Identity onto the same grid reproduces the source.
  EXPECT_EQ(ResampleToGrid(source, g).Data(), source.Data());
}
