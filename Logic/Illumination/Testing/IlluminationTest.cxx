// Local ambient occlusion: the brute-force reference against closed-form answers, and the
// fast sheared-ray method and the incremental AE against the reference.
#include "AmbientOcclusionVolume.h"
#include "GridCoarsening.h"
#include "InputError.h"
#include "LaoReference.h"
#include "ShearedRayLao.h"
#include "NiftiIO.h"
#include "OpticalFields.h"
#include "RayDirections.h"
#include "Resample.h"
#include "TestData.h"
#include "TransferFunction.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>

using namespace neuroglow;

namespace
{

Geometry Cube(int n, double spacing = 1.0)
{
  Geometry g;
  g.dims = { n, n, n };
  g.spacing = { spacing, spacing, spacing };
  return g;
}

/// The reference's own sum in a uniform medium: (1/S) sum_i q^i, q = exp(-tau D).
double UniformMediumSum(double tau, const LaoSettings& s)
{
  const double q = std::exp(-tau * s.StepMm());
  return (1.0 - std::pow(q, s.steps)) / (s.steps * (1.0 - q));
}

/// A blobby, layered phantom with sharp edges: a shell of dense "tissue" with a hollow, plus
/// noise; tau per mm.
Volume Phantom(int n, unsigned seed)
{
  Volume tau(Cube(n));
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> noise(0.0, 0.3);
  const double c = 0.5 * (n - 1);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + 0.6 * (k - c) * (k - c));
        double t = 0.0;
        if (r < 0.42 * n && r > 0.18 * n)
        {
          t = 0.8 + noise(random);
        }
        else if (r <= 0.18 * n)
        {
          t = 0.05;
        }
        tau.At(i, j, k) = static_cast<float>(t);
      }
  return tau;
}

/// A ParaView preset of the project's Resources/Presets.
TransferFunction Preset(const std::string& name)
{
  return TransferFunction::ReadPreset(std::string(NEUROGLOW_SOURCE_DIR) + "/Resources/Presets/" + name);
}

/// The phantom as an 8-bit-like anatomy (0..255) the T1 preset classifies.
Volume PhantomAnatomy(int n, unsigned seed)
{
  Volume t1(Cube(n));
  const Volume shape = Phantom(n, seed);
  for (std::size_t v = 0; v < t1.Data().size(); ++v)
    t1.Data()[v] = std::min(255.0f, shape.Data()[v] * 150.0f);
  return t1;
}

double MeanAbsoluteDifference(const Volume& a, const Volume& b, int sliceStep = 1, int component = 0)
{
  double sum = 0.0;
  long long count = 0;
  const auto& d = a.GetGeometry().dims;
  for (int k = 0; k < d[2]; k += sliceStep)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        sum += std::abs(a.At(i, j, k, component) - b.At(i, j, k, component));
        ++count;
      }
  return sum / count;
}

double MaxAbsoluteDifference(const Volume& a, const Volume& b, int sliceStep = 1, int component = 0)
{
  double worst = 0.0;
  const auto& d = a.GetGeometry().dims;
  for (int k = 0; k < d[2]; k += sliceStep)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        worst = std::max<double>(worst, std::abs(a.At(i, j, k, component) - b.At(i, j, k, component)));
  return worst;
}

} // namespace

TEST(LaoReference, EmptySpaceIsFullyLit)
{
  const Volume tau(Cube(9));
  const LaoSettings s;
  const RayDirections rays = FibonacciDirections(64);
  for (const Eigen::Vector3i& v : { Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(4, 4, 4), Eigen::Vector3i(8, 2, 5) })
  {
    EXPECT_DOUBLE_EQ(AmbientLightAt(tau, s, rays, v), 1.0);
  }
}

TEST(LaoReference, UniformMediumGivesTheClosedFormSumAndConvergesToTheIntegral)
{
  Volume tau(Cube(41));
  const double t = 0.3; // per mm
  std::fill(tau.Data().begin(), tau.Data().end(), static_cast<float>(t));
  const Eigen::Vector3i centre(20, 20, 20); // every ray stays inside (R = 16 mm)
  LaoSettings s;
  const RayDirections rays = FibonacciDirections(32);
  EXPECT_NEAR(AmbientLightAt(tau, s, rays, centre), UniformMediumSum(t, s), 1e-6);
  // The continuous integral (1/(R-a)) int_a^R exp(-tau (s-a)) ds; the left sum converges to it.
  const double window = s.radiusMm - s.offsetMm;
  const double integral = -std::expm1(-t * window) / (t * window);
  double previous = 1.0;
  for (const int steps : { 31, 124, 496 })
  {
    s.steps = steps;
    const double error = std::abs(AmbientLightAt(tau, s, rays, centre) - integral);
    EXPECT_LT(error, 0.6 * previous) << steps << " steps";
    previous = error;
  }
  EXPECT_LT(previous, 2e-3);
}

TEST(LaoReference, PointEmitterInEmptySpaceFallsOffAsInverseSquareAndEndsAtTheRadius)
{
  const Geometry g = Cube(49);
  const Volume tau(g);
  Volume emission(g, 3);
  const int c = 24;
  double total = 0.0; // integral of red emission, mm^3 (trilinear keeps the voxel sum)
  for (int k = c - 2; k <= c + 2; ++k)
    for (int j = c - 2; j <= c + 2; ++j)
      for (int i = c - 2; i <= c + 2; ++i)
        if ((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c) <= 2)
        {
          emission.At(i, j, k, 0) = 1.0f;
          emission.At(i, j, k, 1) = 0.5f;
          total += 1.0;
        }
  LaoSettings s;
  s.steps = 62;
  const RayDirections rays = FibonacciDirections(6000);
  for (const Eigen::Vector3i& offset : { Eigen::Vector3i(8, 0, 0), Eigen::Vector3i(0, 7, 7), Eigen::Vector3i(-7, 7, -7) })
  {
    const double r = offset.cast<double>().norm();
    const Eigen::Vector3d ae = AmbientEmissionAt(tau, emission, s, rays, Eigen::Vector3i(c, c, c) + offset);
    // Each ray weight 1/K; int over the sphere of int_a^R cE ds = total / (4 pi r^2).
    EXPECT_NEAR(ae[0], total / (4.0 * M_PI * r * r), 0.1 * total / (4.0 * M_PI * r * r)) << "r = " << r;
    EXPECT_NEAR(ae[1], 0.5 * ae[0], 1e-9);
    EXPECT_EQ(ae[2], 0.0);
  }
  // Beyond R (+ the emitter's 2 mm extent) no ray reaches it.
  EXPECT_EQ(AmbientEmissionAt(tau, emission, s, rays, Eigen::Vector3i(c + 19, c, c))[0], 0.0);
}

TEST(LaoReference, AnOpaqueWallShadowsTheRaysThatReachIt)
{
  // Voxel x = 20 in front of a dense half-space from x = 22 (tau = 50/mm, linear ramp from
  // x = 21): the trilinear optical depth reaches 1 at x = 21.2, so a ray at angle theta to the
  // wall normal is lit for about (1.2 / cos(theta) - a) of the window R - a and dark after.
  Volume tau(Cube(41));
  for (int k = 0; k < 41; ++k)
    for (int j = 0; j < 41; ++j)
      for (int i = 22; i < 41; ++i)
        tau.At(i, j, k) = 50.0f;
  const LaoSettings s;
  const double al = AmbientLightAt(tau, s, FibonacciDirections(4000), Eigen::Vector3i(20, 20, 20));
  // Half the sphere faces away (lit); mu = cos(theta) is uniform on the other half.
  double towards = 0.0;
  const int n = 100000;
  for (int m = 0; m < n; ++m)
  {
    const double mu = (m + 0.5) / n;
    towards += std::clamp((1.2 / mu - s.offsetMm) / (s.radiusMm - s.offsetMm), 0.0, 1.0) / n;
  }
  EXPECT_NEAR(al, 0.5 + 0.5 * towards, 0.02);
  EXPECT_LT(al, 0.7);
}

TEST(RayDirections, FibonacciSetsAreUnitEvenlyWeightedAndCoverTheSphere)
{
  for (const int k : { 16, 32, 64, 128 })
  {
    const RayDirections d = FibonacciDirections(k);
    ASSERT_EQ(d.Count(), k);
    double sum = 0.0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int r = 0; r < d.Count(); ++r)
    {
      sum += d.weights[r];
      mean += d.weights[r] * d.world[r];
      EXPECT_NEAR(d.world[r].norm(), 1.0, 1e-12);
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_LT(mean.norm(), 0.5 / k); // balanced: no side of the sphere favoured
    // No point of the sphere is far from a direction: the covering angle shrinks as 1/sqrt(K).
    const RayDirections probe = FibonacciDirections(5000);
    double worst = 0.0;
    for (const auto& p : probe.world)
    {
      double best = -1.0;
      for (const auto& w : d.world)
        best = std::max(best, p.dot(w));
      worst = std::max(worst, std::acos(std::min(1.0, best)));
    }
    EXPECT_LT(worst, 3.0 / std::sqrt(static_cast<double>(k))) << k << " directions";
  }
}

TEST(ShearedRayLao, EmptySpaceAndUniformMediumMatchTheReferenceExactly)
{
  const LaoSettings s;
  const Geometry g = Cube(41);
  const RayDirections rays = FibonacciDirections(32);
  const Volume empty(g);
  const Volume lit = AmbientLightFast(empty, s, rays);
  for (const float v : lit.Data())
    ASSERT_NEAR(v, 1.0f, 1e-6f);
  Volume uniform(g);
  std::fill(uniform.Data().begin(), uniform.Data().end(), 0.7f);
  const Volume al = AmbientLightFast(uniform, s, rays);
  const double expected = UniformMediumSum(0.7, s);
  EXPECT_NEAR(al.At(20, 20, 20), expected, 1e-6);
  EXPECT_NEAR(AmbientLightAt(uniform, s, rays, Eigen::Vector3i(20, 20, 20)), expected, 1e-6);
}

TEST(ShearedRayLao, MatchesTheReferenceOnAPhantomWithSharpEdges)
{
  const Volume tau = Phantom(48, 7);
  LaoSettings s;
  const RayDirections rays = FibonacciDirections(32);
  const Volume fast = AmbientLightFast(tau, s, rays);
  const Volume reference = AmbientLightReference(tau, s, rays, 3);
  const double mae = MeanAbsoluteDifference(fast, reference, 3);
  const double worst = MaxAbsoluteDifference(fast, reference, 3);
  RecordProperty("mae", std::to_string(mae));
  RecordProperty("max", std::to_string(worst));
  std::cout << "phantom: mean |fast - reference| " << mae << ", max " << worst << "\n";
  // The stated bound (README, ShearedRayLao.h): mean |AL error| <= 0.008 here; a few voxels
  // at the sharpest edges differ more.
  EXPECT_LT(mae, 0.008);
  EXPECT_LT(worst, 0.2);
}

TEST(ShearedRayLao, MatchesTheReferenceOnTheRealColin27T1)
{
  const std::string path = neuroglow::testing::DataFile("ch2.nii.gz");
  NEUROGLOW_REQUIRE_DATA(path);
  const Volume t1 = ReadNiftiVolume(path);
  // A 64^3 block through cortex, white matter and the scalp above the left motor area.
  Geometry crop = t1.GetGeometry();
  crop.dims = { 64, 64, 64 };
  const Eigen::Vector3d corner = t1.GetGeometry().IndexToWorld(Eigen::Vector3d(30, 80, 100));
  crop.origin = { corner[0], corner[1], corner[2] };
  const Volume block = ResampleToGrid(t1, crop);
  const TransferFunction tf = Preset("T1Brain.json");
  const Volume tau = ExtinctionField(block, tf);
  LaoSettings s;
  const RayDirections rays = FibonacciDirections(32);
  const Volume reference = AmbientLightReference(tau, s, rays, 4);
  for (const double step : { 0.0, 0.5 })
  {
    s.sweepStepMm = step;
    const Volume fast = AmbientLightFast(tau, s, rays);
    const double mae = MeanAbsoluteDifference(fast, reference, 4);
    std::cout << "Colin27 block, sweep step " << step << " mm: mean |fast - reference| " << mae << " (max "
              << MaxAbsoluteDifference(fast, reference, 4) << ")\n";
    // The stated bound on real T1 data: mean |AL error| <= 0.015 (one slice per step), 0.01
    // with 0.5 mm steps.
    EXPECT_LT(mae, step > 0.0 ? 0.01 : 0.015);
  }
}

TEST(ShearedRayLao, EmissionMatchesTheReferenceAndTheSparsePathLosesNothing)
{
  const Volume tau = Phantom(40, 3);
  Volume emission(tau.GetGeometry(), 3);
  IndexBox emitters{ { 12, 14, 16 }, { 16, 18, 19 } };
  for (int k = emitters.lo[2]; k <= emitters.hi[2]; ++k)
    for (int j = emitters.lo[1]; j <= emitters.hi[1]; ++j)
      for (int i = emitters.lo[0]; i <= emitters.hi[0]; ++i)
      {
        emission.At(i, j, k, 0) = 1.0f;
        emission.At(i, j, k, 1) = 0.3f + 0.05f * (i - 12);
      }
  const LaoSettings s;
  const RayDirections rays = FibonacciDirections(32);
  const Volume full = AmbientEmissionFast(tau, emission, s, rays);
  Volume sparse(tau.GetGeometry(), 3);
  AccumulateAmbientEmission(tau, emission, emitters, s, rays, 1.0f, sparse);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT(MaxAbsoluteDifference(full, sparse, 1, c), 1e-7);
  const Volume reference = AmbientEmissionReference(tau, emission, s, rays, 2);
  double peak = 0.0;
  for (const float v : reference.Data())
    peak = std::isfinite(v) ? std::max<double>(peak, v) : peak;
  ASSERT_GT(peak, 0.1);
  for (int c = 0; c < 2; ++c)
  {
    const double worst = MaxAbsoluteDifference(full, reference, 2, c);
    std::cout << "emission channel " << c << ": max |fast - reference| " << worst << " of peak " << peak << "\n";
    EXPECT_LT(MeanAbsoluteDifference(full, reference, 2, c), 0.002 * peak);
    EXPECT_LT(worst, 0.1 * peak);
  }
}

TEST(OpticalFields, ExtinctionFollowsTheTransferFunctionAndItsUnit)
{
  const TransferFunction tf = Preset("T1Brain.json");
  Volume t1(Cube(4));
  for (std::size_t v = 0; v < t1.Data().size(); ++v)
    t1.Data()[v] = static_cast<float>((v * 37) % 256);
  const Volume tau = ExtinctionField(t1, tf);
  const Volume tau2 = ExtinctionField(t1, tf, 2.0);
  for (std::size_t v = 0; v < t1.Data().size(); ++v)
  {
    EXPECT_NEAR(tau.Data()[v], tf.Extinction(t1.Data()[v]), 1e-6);
    EXPECT_NEAR(tau2.Data()[v], 0.5 * tau.Data()[v], 1e-6);
  }
  Volume bad(Cube(2));
  bad.Data()[3] = std::nanf("");
  EXPECT_THROW(ExtinctionField(bad, tf), InputError);
}

TEST(OpticalFields, EmissionLandsThroughAnObliqueMatrixAndItsBoxHoldsAllOfIt)
{
  const TransferFunction etf = Preset("EmissionRamp.json");
  Geometry fmri;
  fmri.dims = { 16, 16, 10 };
  fmri.spacing = { 3.0, 3.0, 4.0 };
  fmri.origin = { -20.0, -22.0, -18.0 };
  fmri.direction = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Volume activity(fmri);
  activity.At(7, 8, 5) = 0.9f;
  activity.At(8, 8, 5) = 0.7f;
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  fmriToT1.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  fmriToT1.topRightCorner<3, 1>() = Eigen::Vector3d(2.0, -1.0, 3.0);
  Geometry t1 = Cube(60);
  t1.origin = { -30.0, -30.0, -30.0 };
  const IndexBox box = EmittingBox(activity, etf, fmriToT1, t1);
  ASSERT_FALSE(box.Empty());
  Volume everywhere(t1, 3);
  EvaluateEmission(activity, etf, fmriToT1, IndexBox::Whole(t1.dims), everywhere);
  const Volume boxed = ComputeEmission(activity, etf, fmriToT1, t1);
  double sum = 0.0;
  for (std::size_t v = 0; v < everywhere.Data().size(); ++v)
  {
    ASSERT_EQ(everywhere.Data()[v], boxed.Data()[v]);
    sum += everywhere.Data()[v];
  }
  EXPECT_GT(sum, 0.0);
  // The brightest T1 voxel is where the fMRI voxel (7, 8, 5) lands in T1 world.
  const Eigen::Vector3d world =
    (fmriToT1 * fmri.IndexToWorld() * Eigen::Vector4d(7, 8, 5, 1)).head<3>();
  const Eigen::Vector3d expected = (t1.WorldToIndex() * Eigen::Vector4d(world[0], world[1], world[2], 1.0)).head<3>();
  int best = 0;
  for (int v = 0; v < static_cast<int>(t1.VoxelCount()); ++v)
    if (everywhere.Data()[3 * v] > everywhere.Data()[3 * best])
      best = v;
  const Eigen::Vector3d found(best % 60, (best / 60) % 60, best / 3600);
  EXPECT_LT((found - expected).norm(), 1.8);
  // Nothing glows: an empty box.
  EXPECT_TRUE(EmittingBox(Volume(fmri), etf, fmriToT1, t1).Empty());
}

TEST(AmbientOcclusionVolume, RecomputesLightOnlyWhenOpacityChangesAndUpdatesEmissionIncrementally)
{
  const Volume t1 = PhantomAnatomy(36, 11);
  TransferFunction tf = Preset("T1Brain.json");
  const TransferFunction etf = Preset("EmissionRamp.json");
  LaoSettings s;
  s.rays = 16;
  s.radiusMm = 10.0;
  AmbientOcclusionVolume lao(s);
  std::vector<double> progress;
  lao.SetProgress([&](double f) { progress.push_back(f); });
  lao.SetAnatomy(t1);
  EXPECT_TRUE(lao.SetTransferFunction(tf));
  lao.AmbientLight();
  lao.AmbientLight();
  EXPECT_EQ(lao.AmbientLightComputations(), 1);
  ASSERT_FALSE(progress.empty());
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  // A colour-only change leaves AL alone; an opacity change recomputes it.
  tf.GetColorFunction()->AddRGBPoint(100.0, 0.1, 0.9, 0.1);
  EXPECT_FALSE(lao.SetTransferFunction(tf));
  lao.AmbientLight();
  EXPECT_EQ(lao.AmbientLightComputations(), 1);
  tf.GetOpacityFunction()->AddPoint(100.0, 0.9);
  EXPECT_TRUE(lao.SetTransferFunction(tf));
  lao.AmbientLight();
  EXPECT_EQ(lao.AmbientLightComputations(), 2);

  // A sequence of activity maps on a coarse grid; incremental AE equals AE from scratch.
  Geometry fmri;
  fmri.dims = { 12, 12, 12 };
  fmri.spacing = { 3.0, 3.0, 3.0 };
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  fmriToT1(0, 3) = 0.5;
  std::mt19937 random(5);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  for (int update = 0; update < 4; ++update)
  {
    Volume activity(fmri);
    for (int n = 0; n < 6; ++n)
      activity.At(3 + update + n % 3, 4 + n / 3, 5 + update % 2) = value(random);
    lao.SetActivity(activity, fmriToT1, etf);
    EXPECT_EQ(lao.LastEmissionUpdate().incremental, update > 0);
    EXPECT_LT(lao.LastEmissionUpdate().changed.VoxelCount(), 36LL * 36 * 36);
    const Volume scratch = AmbientEmissionFast(lao.Extinction(), lao.Emission(), s, lao.Directions());
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(MaxAbsoluteDifference(lao.AmbientEmission(), scratch, 1, c), 1e-5) << "update " << update;
  }
  // The emission is the activity's: the last map's cE recomputed directly.
  tf.GetOpacityFunction()->AddPoint(120.0, 0.1);
  EXPECT_TRUE(lao.SetTransferFunction(tf)); // AE recomputed from the current emission
  const Volume scratch = AmbientEmissionFast(lao.Extinction(), lao.Emission(), s, lao.Directions());
  EXPECT_LT(MaxAbsoluteDifference(lao.AmbientEmission(), scratch), 1e-6);
}

TEST(GridCoarsening, BlocksAverageAndInterpolateALinearFieldExactly)
{
  Geometry fine = Cube(12);
  fine.spacing = { 1.0, 1.5, 2.0 };
  fine.origin = { -5.0, 3.0, 7.0 };
  fine.direction = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  Volume field(fine, 2);
  auto linear = [](const Eigen::Vector3d& w, int c) { return 0.3 * w[0] - 0.2 * w[1] + 0.1 * w[2] + c; };
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i)
        for (int c = 0; c < 2; ++c)
          field.At(i, j, k, c) = static_cast<float>(linear(fine.IndexToWorld(Eigen::Vector3d(i, j, k)), c));
  const Geometry coarse = CoarserGrid(fine, 3);
  EXPECT_EQ(coarse.dims, (std::array<int, 3>{ 4, 4, 4 }));
  // A coarse voxel's centre is its block's centre, and the block mean of a linear field is its value there.
  const Volume mean = BlockMean(field, coarse, 3);
  for (int K = 0; K < 4; ++K)
    for (int J = 0; J < 4; ++J)
      for (int I = 0; I < 4; ++I)
      {
        const Eigen::Vector3d w = coarse.IndexToWorld(Eigen::Vector3d(I, J, K));
        EXPECT_NEAR((w - fine.IndexToWorld(Eigen::Vector3d(3 * I + 1, 3 * J + 1, 3 * K + 1))).norm(), 0.0, 1e-9);
        EXPECT_NEAR(mean.At(I, J, K, 1), linear(w, 1), 1e-4);
      }
  // Back to the fine grid: trilinear reproduces the field between the outermost coarse centres.
  Volume back(fine, 2);
  InterpolateToFiner(mean, 3, IndexBox::Whole(fine.dims), back);
  for (int k = 1; k <= 10; ++k)
    for (int j = 1; j <= 10; ++j)
      for (int i = 1; i <= 10; ++i)
        ASSERT_NEAR(back.At(i, j, k, 0), field.At(i, j, k, 0), 1e-4);
}

TEST(AmbientOcclusionVolume, OnACoarserEmissionGridIncrementalUpdatesMatchARecomputation)
{
  const Volume t1 = PhantomAnatomy(40, 13);
  const TransferFunction tf = Preset("T1Brain.json");
  const TransferFunction etf = Preset("EmissionRamp.json");
  LaoSettings s;
  s.rays = 16;
  s.radiusMm = 8.0;
  s.emissionGridFactor = 2;
  AmbientOcclusionVolume live(s);
  live.SetAnatomy(t1);
  live.SetTransferFunction(tf);
  Geometry fmri;
  fmri.dims = { 12, 12, 12 };
  fmri.spacing = { 3.0, 3.0, 3.0 };
  const Eigen::Matrix4d identity = Eigen::Matrix4d::Identity();
  std::mt19937 random(9);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  Volume activity(fmri);
  for (int update = 0; update < 3; ++update)
  {
    activity = Volume(fmri);
    for (int n = 0; n < 8; ++n)
      activity.At(2 + 2 * update + n % 3, 3 + n / 3, 4 + update) = value(random);
    live.SetActivity(activity, identity, etf);
  }
  AmbientOcclusionVolume fresh(s);
  fresh.SetAnatomy(t1);
  fresh.SetTransferFunction(tf);
  fresh.SetActivity(activity, identity, etf);
  EXPECT_FALSE(fresh.LastEmissionUpdate().incremental);
  double peak = 0.0;
  for (const float v : fresh.AmbientEmission().Data())
    peak = std::max<double>(peak, v);
  ASSERT_GT(peak, 0.01);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT(MaxAbsoluteDifference(live.AmbientEmission(), fresh.AmbientEmission(), 1, c), 1e-5 * std::max(1.0, peak));
  EXPECT_EQ(live.EmissionGridAmbientEmission().GetGeometry().dims, (std::array<int, 3>{ 20, 20, 20 }));
}

TEST(LaoSettings, RefusesNonsense)
{
  LaoSettings s;
  s.rays = 0;
  EXPECT_THROW(s.Validate(), InputError);
  s = LaoSettings{};
  s.offsetMm = 20.0;
  EXPECT_THROW(s.Validate(), InputError);
  s = LaoSettings{};
  s.radiusMm = std::nan("");
  EXPECT_THROW(s.Validate(), InputError);
  s = LaoSettings{};
  s.emissionGridFactor = 0;
  EXPECT_THROW(s.Validate(), InputError);
  const Volume rgb(Cube(4), 3);
  EXPECT_THROW(AmbientLightFast(rgb, LaoSettings{}, FibonacciDirections(16)), InputError);
  EXPECT_THROW(AmbientLightFast(Volume(Cube(4)), LaoSettings{}, RayDirections{}), InputError);
  EXPECT_THROW(FibonacciDirections(0), InputError);
}


