#include "BrainMask.h"
#include "HalfResolution.h"
#include "InputError.h"
#include "MotionMeasures.h"
#include "RigidTransform.h"
#include "SampledRigidRegistration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

using namespace neuroglow;

namespace
{
// A smooth synthetic "head": a few Gaussian blobs of different sizes (world mm), so the
// registration has edges in every direction and interpolation errors are small.
double Blobs(const Eigen::Vector3d& p)
{
  const Eigen::Vector3d centres[] = { { 0, 0, 0 }, { 18, -10, 6 }, { -15, 14, -8 }, { 5, 20, 12 }, { -8, -18, 10 } };
  const double sigmas[] = { 30, 8, 10, 7, 9 };
  const double heights[] = { 600, 300, -200, 250, 280 };
  double v = 0.0;
  for (int b = 0; b < 5; ++b)
  {
    v += heights[b] * std::exp(-0.5 * (p - centres[b]).squaredNorm() / (sigmas[b] * sigmas[b]));
  }
  return v;
}

Geometry BlobGrid(const std::array<int, 3>& dims, double spacing)
{
  Geometry g;
  g.dims = dims;
  g.spacing = { spacing, spacing, spacing };
  for (int a = 0; a < 3; ++a)
  {
    g.origin[a] = -0.5 * (dims[a] - 1) * spacing;
  }
  return g;
}

// The head moved by `motion` (reference world -> volume world): volume(p) = head(motion^-1 p).
Volume MovedBlobs(const Geometry& g, const Eigen::Matrix4d& motion)
{
  Volume v(g);
  const Eigen::Matrix4d inverse = motion.inverse();
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const Eigen::Vector3d p = g.IndexToWorld(Eigen::Vector3d(i, j, k));
        v.At(i, j, k) = static_cast<float>(Blobs((inverse * p.homogeneous()).head<3>()));
      }
  return v;
}

std::vector<unsigned char> InteriorMask(const Geometry& g, int margin)
{
  std::vector<unsigned char> mask(g.VoxelCount(), 0);
  std::size_t o = 0;
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i, ++o)
        mask[o] = i >= margin && j >= margin && k >= margin && i < g.dims[0] - margin && j < g.dims[1] - margin &&
          k < g.dims[2] - margin;
  return mask;
}

Eigen::Matrix4d KnownMotion()
{
  RigidParameters p;
  p.translationMm = Eigen::Vector3d(1.2, -0.8, 0.6);
  p.rotationRad = Eigen::Vector3d(1.0, -1.5, 0.8) * M_PI / 180.0;
  return RigidMatrix(p, Eigen::Vector3d::Zero());
}
} // namespace

TEST(HalfResolution, KeepsAConstantAndPlacesEveryOtherVoxel)
{
  Geometry g = BlobGrid({ 9, 8, 5 }, 2.0);
  Volume v(g);
  for (float& x : v.Data())
    x = 7.0f;
  const Volume half = HalfResolution(v);
  EXPECT_EQ(half.GetGeometry().dims, (std::array<int, 3>{ 5, 4, 3 }));
  EXPECT_DOUBLE_EQ(half.GetGeometry().spacing[0], 4.0);
  for (float x : half.Data())
    EXPECT_NEAR(x, 7.0f, 1e-5) << "renormalised at the edges";
  // Voxel (I, J, K) of the half is voxel (2I, 2J, 2K) of the input in world mm.
  EXPECT_TRUE(
    half.GetGeometry().IndexToWorld(Eigen::Vector3d(2, 1, 1)).isApprox(g.IndexToWorld(Eigen::Vector3d(4, 2, 2))));
}

TEST(HalfResolution, KeepsALinearRampInsideTheGrid)
{
  // A symmetric kernel leaves a linear function unchanged away from the edges.
  Geometry g = BlobGrid({ 16, 16, 16 }, 1.0);
  Volume v(g);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i)
        v.At(i, j, k) = static_cast<float>(i + 2 * j - 3 * k);
  const Volume half = HalfResolution(v);
  for (int K = 2; K < 6; ++K)
    for (int J = 2; J < 6; ++J)
      for (int I = 2; I < 6; ++I)
        EXPECT_NEAR(half.At(I, J, K), 2 * I + 4 * J - 6 * K, 1e-4);
}

TEST(GaussianSmoothed, KeepsAConstantAndTheGrid)
{
  Geometry g = BlobGrid({ 7, 6, 5 }, 3.0);
  Volume v(g);
  for (float& x : v.Data())
    x = -2.5f;
  const Volume smooth = GaussianSmoothed(v, 0.7);
  EXPECT_TRUE(smooth.GetGeometry().SameGrid(g));
  for (float x : smooth.Data())
    EXPECT_NEAR(x, -2.5f, 1e-5);
}

namespace
{
SampledRegistrationSettings BlobSettings()
{
  SampledRegistrationSettings s;
  s.points = 3000;
  s.radiusMm = 40.0;
  s.minStepMm = 1e-4;
  return s;
}
} // namespace

TEST(SampledRigidRegistration, RecoversAKnownRigidMotionOfASmoothVolume)
{
  const Geometry g = BlobGrid({ 40, 40, 30 }, 3.0);
  const Volume reference = MovedBlobs(g, Eigen::Matrix4d::Identity());
  const Eigen::Matrix4d truth = KnownMotion();
  const SampledRigidRegistration registration(reference, InteriorMask(g, 3), Eigen::Vector3d::Zero(), BlobSettings());
  const SampledRegistrationResult r = registration.Register(MovedBlobs(g, truth), 1.0, Eigen::Matrix4d::Identity());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 20) << "Gauss-Newton needs a handful of steps per level";
  // The motion is 1.6 mm RMS; what is left is the interpolation's error on 3 mm voxels.
  EXPECT_GT(RmsDeviation(truth, Eigen::Matrix4d::Identity(), Eigen::Vector3d::Zero()), 1.5);
  EXPECT_LT(RmsDeviation(r.motion, truth, Eigen::Vector3d::Zero()), 0.05) << "mm over a 50 mm sphere";
  EXPECT_LT(r.metric, registration.Metric(MovedBlobs(g, truth), 1.0, Eigen::Matrix4d::Identity()) / 100.0);
}

TEST(SampledRigidRegistration, CorrelationRecoversTheMotionWhateverTheGainAndOffset)
{
  const Geometry g = BlobGrid({ 40, 40, 30 }, 3.0);
  const Volume reference = MovedBlobs(g, Eigen::Matrix4d::Identity());
  const Eigen::Matrix4d truth = KnownMotion();
  Volume moved = MovedBlobs(g, truth);
  for (float& x : moved.Data())
    x = 1.4f * x + 80.0f;
  SampledRegistrationSettings s = BlobSettings();
  const SampledRigidRegistration meanSquares(reference, InteriorMask(g, 3), Eigen::Vector3d::Zero(), s);
  s.correlation = true;
  const SampledRigidRegistration correlation(reference, InteriorMask(g, 3), Eigen::Vector3d::Zero(), s);
  const SampledRegistrationResult r = correlation.Register(moved, 1.0, Eigen::Matrix4d::Identity());
  EXPECT_LT(RmsDeviation(r.motion, truth, Eigen::Vector3d::Zero()), 0.05);
  EXPECT_LT(r.metric, 1e-3) << "1 - r^2";
  // Mean squares with the wrong gain is led astray: the test would catch a fit that did nothing.
  const SampledRegistrationResult wrong = meanSquares.Register(moved, 1.0, Eigen::Matrix4d::Identity());
  EXPECT_GT(wrong.metric, 100.0);
}

TEST(SampledRigidRegistration, ThePointCountIsTheSameOnAnyGrid)
{
  // The same head on a coarse and an 8x larger fine grid: the same work per iteration.
  SampledRegistrationSettings s = BlobSettings();
  s.points = 2000;
  for (const double spacing : { 3.0, 1.5 })
  {
    const Geometry g = BlobGrid(
      { static_cast<int>(120 / spacing), static_cast<int>(120 / spacing), static_cast<int>(90 / spacing) }, spacing);
    const std::vector<unsigned char> mask = InteriorMask(g, 3);
    const SampledRigidRegistration registration(
      MovedBlobs(g, Eigen::Matrix4d::Identity()), mask, Eigen::Vector3d::Zero(), s);
    ASSERT_EQ(registration.LevelCount(), 2);
    std::size_t inside = 0;
    for (unsigned char m : mask)
      inside += m;
    EXPECT_GT(inside, 8u * 2000u) << "the mask has many more voxels than points";
    for (int l = 0; l < 2; ++l)
      EXPECT_EQ(registration.PointCount(l), 2000u) << "level " << l << " at " << spacing << " mm";
  }
}

TEST(SampledRigidRegistration, RefusesAVolumeThatLeavesTheGrid)
{
  const Geometry g = BlobGrid({ 30, 30, 20 }, 3.0);
  const Volume reference = MovedBlobs(g, Eigen::Matrix4d::Identity());
  const SampledRigidRegistration registration(reference, InteriorMask(g, 2), Eigen::Vector3d::Zero(), BlobSettings());
  Eigen::Matrix4d far = Eigen::Matrix4d::Identity();
  far(0, 3) = 500.0; // no point lands on the volume
  EXPECT_THROW(registration.Register(reference, 1.0, far), std::runtime_error);
}

TEST(SampledRigidRegistration, ASmallFieldOfViewStartsAtTheFinestLevel)
{
  // 10x10x18 voxels (the nitime crop's grid): the halved level has too few points for a
  // stable step, so it is left out rather than refusing the run.
  const Geometry g = BlobGrid({ 10, 10, 18 }, 2.5);
  const Volume reference = MovedBlobs(g, Eigen::Matrix4d::Identity());
  const SampledRigidRegistration registration(reference, InteriorMask(g, 1), Eigen::Vector3d::Zero(), BlobSettings());
  EXPECT_EQ(registration.LevelCount(), 1);
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift(1, 3) = 0.5;
  const SampledRegistrationResult r = registration.Register(MovedBlobs(g, shift), 1.0, Eigen::Matrix4d::Identity());
  EXPECT_LT(RmsDeviation(r.motion, shift, Eigen::Vector3d::Zero()), 0.1);
}

TEST(SampledRigidRegistration, RefusesAMaskWithoutPoints)
{
  const Geometry g = BlobGrid({ 20, 20, 10 }, 3.0);
  EXPECT_THROW(SampledRigidRegistration(MovedBlobs(g, Eigen::Matrix4d::Identity()),
                 std::vector<unsigned char>(g.VoxelCount(), 0), Eigen::Vector3d::Zero(), BlobSettings()),
    InputError);
}
