#include "BrainMask.h"
#include "InputError.h"
#include "MotionMeasures.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <random>

using namespace neuroglow;

namespace
{
RigidParameters Params(double rx, double ry, double rz, double tx, double ty, double tz)
{
  RigidParameters p;
  p.rotationRad = { rx, ry, rz };
  p.translationMm = { tx, ty, tz };
  return p;
}

// Slow, obviously correct: the mean of |(a b^-1 - I) x|^2 over a fine grid of points x in
// the solid sphere of radius r about c.
double BruteForceRms(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, const Eigen::Vector3d& c, double r)
{
  const Eigen::Matrix4d m = a * b.inverse() - Eigen::Matrix4d::Identity();
  const int n = 60;
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const Eigen::Vector3d u =
          (Eigen::Vector3d(i, j, k) + Eigen::Vector3d::Constant(0.5)) * (2.0 / n) - Eigen::Vector3d::Ones();
        if (u.squaredNorm() > 1.0)
          continue;
        const Eigen::Vector4d x((c + r * u).homogeneous());
        sum += (m * x).head<3>().squaredNorm();
        ++count;
      }
  return std::sqrt(sum / count);
}
} // namespace

TEST(MotionMeasures, ParametersFromMatrixInvertsRigidMatrix)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.4, 0.4), shift(-20.0, 20.0);
  const Eigen::Vector3d centre(10.0, -20.0, 35.0);
  for (int trial = 0; trial < 50; ++trial)
  {
    const RigidParameters p = Params(angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng));
    const RigidParameters q = ParametersFromMatrix(RigidMatrix(p, centre), centre);
    EXPECT_LT((q.rotationRad - p.rotationRad).norm(), 1e-9);
    EXPECT_LT((q.translationMm - p.translationMm).norm(), 1e-9);
  }
}

TEST(MotionMeasures, FramewiseDisplacementSumsTranslationsAndFiftyMillimetreArcs)
{
  const RigidParameters a = Params(0.0, 0.01, 0.0, 1.0, 0.0, 0.0);
  const RigidParameters b = Params(0.0, -0.01, 0.02, 1.5, -1.0, 0.25);
  // |0.5| + |-1| + |0.25| + 50 * (|-0.02| + |0.02|) = 1.75 + 2.0
  EXPECT_NEAR(FramewiseDisplacement(a, b), 3.75, 1e-12);
  EXPECT_NEAR(FramewiseDisplacement(b, a), 3.75, 1e-12);
  EXPECT_EQ(FramewiseDisplacement(a, a), 0.0);
}

TEST(MotionMeasures, RmsDeviationMatchesTheMeanOverTheSphere)
{
  const Eigen::Vector3d centre(5.0, -12.0, 20.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-0.1, 0.1), shift(-4.0, 4.0);
  for (int trial = 0; trial < 5; ++trial)
  {
    const Eigen::Matrix4d a =
      RigidMatrix(Params(angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng)), centre);
    const Eigen::Matrix4d b =
      RigidMatrix(Params(angle(rng), angle(rng), angle(rng), shift(rng), shift(rng), shift(rng)));
    const double fast = RmsDeviation(a, b, centre, 50.0);
    const double slow = BruteForceRms(a, b, centre, 50.0);
    EXPECT_NEAR(fast, slow, 0.01 * slow) << "trial " << trial;
  }
  const Eigen::Matrix4d a = RigidMatrix(Params(0.05, 0.0, -0.02, 1, 2, 3));
  EXPECT_LT(RmsDeviation(a, a, centre), 1e-12);
  // A pure translation of 3 mm deviates by exactly 3 mm everywhere.
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(0, 3) = 3.0;
  EXPECT_NEAR(RmsDeviation(t, Eigen::Matrix4d::Identity(), centre), 3.0, 1e-12);
}

TEST(BrainMask, KeepsTheBrightObjectWithAOneVoxelRimAndRefusesUnusableVolumes)
{
  Geometry g;
  g.dims = { 20, 20, 10 };
  Volume v(g);
  for (int k = 2; k < 8; ++k)
    for (int j = 5; j < 15; ++j)
      for (int i = 5; i < 15; ++i)
        v.At(i, j, k) = 100.0f;
  v.At(0, 0, 0) = 3.0f; // faint background, below a quarter of the robust maximum
  const BrainMask mask = AutomaticBrainMask(v);
  EXPECT_EQ(mask.count, 10u * 10 * 6 + 2 * (10 * 10 + 10 * 6 + 10 * 6)); // block plus its face rim
  EXPECT_EQ(mask.inside[v.Offset(4, 10, 5)], 1);                         // rim
  EXPECT_EQ(mask.inside[v.Offset(3, 10, 5)], 0);                         // two voxels out
  EXPECT_EQ(mask.inside[v.Offset(0, 0, 0)], 0);

  EXPECT_THROW(AutomaticBrainMask(Volume(g)), InputError); // all zero
  Volume withNan = v;
  withNan.At(10, 10, 5) = NAN;
  std::string why;
  EXPECT_FALSE(IsRegistrable(withNan, &why));
  EXPECT_NE(why.find("NaN"), std::string::npos);
  EXPECT_THROW(AutomaticBrainMask(withNan), InputError);
}
