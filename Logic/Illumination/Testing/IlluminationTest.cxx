// Local ambient occlusion: the brute-force reference against closed-form answers, and the
// fast sheared-ray method and the incremental AE against the reference.
#include "AmbientOcclusionVolume.h"
#include "EmissionClusters.h"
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

/// An fMRI grid of 3 mm voxels over the phantom's T1 cube (1 mm voxels from the origin).
Geometry FmriGrid(int n)
{
  Geometry fmri;
  fmri.dims = { n, n, n };
  fmri.spacing = { 3.0, 3.0, 3.0 };
  return fmri;
}

/// Activity `value` (above the emission preset's threshold of 0.3) in the fMRI voxels of
/// the box [lo, hi], scaled by 1 + 0.1 * a voxel-dependent wobble seeded by `seed`.
void AddBlob(Volume& activity, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, float value, unsigned seed)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> wobble(-0.1f, 0.1f);
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        activity.At(i, j, k) = value * (1.0f + wobble(random));
}

/// The bounding box of the non-zero voxels of an RGB volume within `within`.
IndexBox NonZeroBox(const Volume& rgb, const IndexBox& within)
{
  IndexBox box;
  for (int k = within.lo[2]; k <= within.hi[2]; ++k)
    for (int j = within.lo[1]; j <= within.hi[1]; ++j)
      for (int i = within.lo[0]; i <= within.hi[0]; ++i)
        for (int c = 0; c < 3; ++c)
          if (rgb.At(i, j, k, c) != 0.0f)
            box = box.United({ { i, j, k }, { i, j, k } });
  return box;
}

/// The largest |value| of an RGB volume outside `box` (0 when it is exactly zero there).
float LargestOutside(const Volume& rgb, const IndexBox& box)
{
  float worst = 0.0f;
  const auto& d = rgb.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        for (int c = 0; c < 3 && !box.Contains(i, j, k); ++c)
          worst = std::max(worst, std::abs(rgb.At(i, j, k, c)));
  return worst;
}

double Peak(const Volume& v)
{
  double peak = 0.0;
  for (const float x : v.Data())
    peak = std::isfinite(x) ? std::max<double>(peak, std::abs(x)) : peak;
  return peak;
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
  for (const Eigen::Vector3i& offset :
    { Eigen::Vector3i(8, 0, 0), Eigen::Vector3i(0, 7, 7), Eigen::Vector3i(-7, 7, -7) })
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
  const Eigen::Vector3d world = (fmriToT1 * fmri.IndexToWorld() * Eigen::Vector4d(7, 8, 5, 1)).head<3>();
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

TEST(ShearedRayLao, VectorisedPassesEqualTheScalarOnes)
{
  // An oblique, anisotropic grid (sheared lines in every direction, groups of lines that
  // start and end at different steps), with one slice per step and with substeps.
  Volume tau = Phantom(30, 5);
  Geometry g = tau.GetGeometry();
  g.spacing = { 1.0, 1.3, 0.8 };
  g.direction = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  Volume oblique(g);
  oblique.Data() = tau.Data();
  Volume emission(g, 3);
  for (int k = 12; k <= 16; ++k)
    for (int j = 8; j <= 13; ++j)
      for (int i = 10; i <= 18; ++i)
      {
        emission.At(i, j, k, 0) = 1.0f;
        emission.At(i, j, k, 2) = 0.1f * (k - 11);
      }
  const RayDirections rays = FibonacciDirections(16);
  for (const double step : { 0.0, 0.5 })
  {
    LaoSettings s;
    s.radiusMm = 8.0;
    s.sweepStepMm = step;
    const Volume vectorised = AmbientLightFast(oblique, s, rays, {}, LinePasses::Vectorised);
    const Volume scalar = AmbientLightFast(oblique, s, rays, {}, LinePasses::Scalar);
    EXPECT_LT(MaxAbsoluteDifference(vectorised, scalar), 1e-6) << "AL, sweep step " << step;
    EXPECT_GT(MeanAbsoluteDifference(vectorised, Volume(g)), 0.3); // not trivially equal
    const Volume glow = AmbientEmissionFast(oblique, emission, s, rays, LinePasses::Vectorised);
    const Volume scalarGlow = AmbientEmissionFast(oblique, emission, s, rays, LinePasses::Scalar);
    Volume sparse(g, 3), scalarSparse(g, 3);
    const std::vector<IndexBox> clusters{ { { 10, 8, 12 }, { 18, 13, 16 } } };
    AccumulateAmbientEmission(oblique, emission, clusters, s, rays, 1.0f, sparse, LinePasses::Vectorised);
    AccumulateAmbientEmission(oblique, emission, clusters, s, rays, 1.0f, scalarSparse, LinePasses::Scalar);
    const double peak = Peak(scalarGlow);
    ASSERT_GT(peak, 0.1);
    for (int c = 0; c < 3; c += 2)
    {
      EXPECT_LT(MaxAbsoluteDifference(glow, scalarGlow, 1, c), 1e-6 * peak) << "AE, sweep step " << step;
      EXPECT_LT(MaxAbsoluteDifference(sparse, scalarSparse, 1, c), 1e-6 * peak) << "sparse AE, sweep step " << step;
      EXPECT_LT(MaxAbsoluteDifference(sparse, glow, 1, c), 1e-6 * peak) << "sparse against full, sweep step " << step;
    }
  }
}

TEST(EmissionClusters, SeparateBlobsAreSeparateBoxesAndOverlappingOrCloseOnesOne)
{
  Volume rgb(Cube(40), 3);
  auto fill = [&](const IndexBox& b, int channel) {
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i)
          rgb.At(i, j, k, channel) = 0.5f;
  };
  EmissionReach reach;
  reach.below = reach.above = { 2, 2, 2 };
  const IndexBox whole = IndexBox::Whole(rgb.GetGeometry().dims);
  EXPECT_TRUE(EmittingClusters(rgb, whole, reach).empty());
  // Two blobs 20 voxels apart (their reach boxes far apart), one emitting only blue.
  const IndexBox a{ { 2, 3, 4 }, { 6, 8, 7 } }, b{ { 28, 20, 30 }, { 33, 25, 34 } };
  fill(a, 0);
  fill(b, 2);
  auto clusters = EmittingClusters(rgb, whole, reach);
  ASSERT_EQ(clusters.size(), 2u);
  std::sort(clusters.begin(), clusters.end(), [](const IndexBox& x, const IndexBox& y) { return x.lo[0] < y.lo[0]; });
  EXPECT_EQ(clusters[0].lo, a.lo);
  EXPECT_EQ(clusters[0].hi, a.hi);
  EXPECT_EQ(clusters[1].lo, b.lo);
  EXPECT_EQ(clusters[1].hi, b.hi);
  EXPECT_EQ(BoundingBox(clusters).lo, a.lo);
  EXPECT_EQ(BoundingBox(clusters).hi, b.hi);
  // Only the clusters within `within` count.
  ASSERT_EQ(EmittingClusters(rgb, IndexBox{ { 20, 0, 0 }, { 39, 39, 39 } }, reach).size(), 1u);
  // Within two boxes that cut blob a in two: its halves touch, and are one cluster again (b the other).
  const std::vector<IndexBox> halves{ { { 0, 0, 0 }, { 4, 39, 39 } }, { { 5, 0, 0 }, { 39, 39, 39 } } };
  EXPECT_EQ(EmittingClusters(rgb, halves, reach).size(), 2u);
  // A thin bridge of voxels joins them into one connected cluster.
  Volume joined = rgb;
  for (int i = 6; i <= 28; ++i)
    joined.At(i, 8, 7, 1) = 0.2f;
  for (int j = 8; j <= 20; ++j)
    joined.At(28, j, 7, 1) = 0.2f;
  for (int k = 7; k <= 30; ++k)
    joined.At(28, 20, k, 1) = 0.2f;
  EXPECT_EQ(EmittingClusters(joined, whole, reach).size(), 1u);
  // Separate but with overlapping boxes (an L around a blob): one box, or the sweep of one
  // would count the other's emission inside it.
  Volume nested(Cube(40), 3);
  for (int i = 5; i <= 30; ++i)
    nested.At(i, 5, 5, 0) = 1.0f;
  for (int j = 5; j <= 30; ++j)
    nested.At(30, j, 5, 0) = 1.0f;
  nested.At(20, 20, 5, 0) = 1.0f; // inside the L's box, not touching it
  EXPECT_EQ(EmittingClusters(nested, whole, reach).size(), 1u);
  // Two blobs 6 voxels apart: separate when they reach little, merged when their reach
  // boxes overlap so much that one sweep of their joint box costs no more than two.
  Volume close(Cube(40), 3);
  for (int k = 5; k <= 9; ++k)
    for (int j = 5; j <= 9; ++j)
      for (int i = 5; i <= 20; ++i)
        close.At(i, j, k, 0) = i <= 9 || i >= 16 ? 1.0f : 0.0f;
  EXPECT_EQ(EmittingClusters(close, whole, reach).size(), 2u);
  EmissionReach wide;
  wide.below = wide.above = { 16, 16, 16 };
  EXPECT_EQ(EmittingClusters(close, whole, wide).size(), 1u);
  EXPECT_EQ(EmittingClusters(rgb, whole, wide).size(), 2u); // far apart: still two
}

TEST(OpticalFields, EmissionIsZeroOnlyWhereNoValueCanEmitAndItsTableIsKeptUntilTheFunctionChanges)
{
  TransferFunction etf = Preset("EmissionRamp.json");
  const Geometry fmri = FmriGrid(10);
  Volume activity(fmri);
  AddBlob(activity, { 3, 3, 3 }, { 5, 6, 4 }, 0.8f, 2);
  activity.At(8, 8, 8) = 0.2f; // below the threshold: its cells cannot emit
  Geometry t1 = Cube(30);
  t1.origin = { 0.7, -0.4, 0.2 };
  Volume rgb(t1, 3);
  const Eigen::Matrix4d identity = Eigen::Matrix4d::Identity();
  const EmissionTransfer table(etf);
  EXPECT_TRUE(table.Tabulates(etf));
  EvaluateEmission(activity, table, identity, IndexBox::Whole(t1.dims), rgb);
  // Against the transfer function itself at the activity sampled at each voxel.
  const Eigen::Matrix4d toFmri = fmri.WorldToIndex() * t1.IndexToWorld();
  int lit = 0;
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 30; ++i)
      {
        const float e = activity.SampleIndex((toFmri * Eigen::Vector4d(i, j, k, 1.0)).head<3>(), 0, 0.0f);
        const auto colour = etf.Color(e);
        for (int c = 0; c < 3; ++c)
        {
          const double expected = colour[c] * etf.Opacity(e);
          ASSERT_NEAR(rgb.At(i, j, k, c), expected, 2e-3) << i << " " << j << " " << k;
          ASSERT_TRUE(expected < 1e-6 || rgb.At(i, j, k, c) > 0.0f) << i << " " << j << " " << k;
        }
        lit += rgb.At(i, j, k, 0) > 0.0f;
      }
  EXPECT_GT(lit, 100);
  const TransferFunction copy = etf; // shares its functions: the same transfer function
  EXPECT_TRUE(table.Tabulates(copy));
  etf.GetColorFunction()->AddRGBPoint(0.5, 0.0, 1.0, 0.0);
  EXPECT_FALSE(table.Tabulates(etf));
  EXPECT_FALSE(table.Tabulates(Preset("EmissionRamp.json")));
}

TEST(OpticalFields, EachGroupOfEmittingCellsHasItsOwnBoxHoldingAllItsEmission)
{
  const TransferFunction etf = Preset("EmissionRamp.json");
  const EmissionTransfer table(etf);
  Volume activity(FmriGrid(16));
  AddBlob(activity, { 2, 2, 2 }, { 4, 5, 3 }, 0.8f, 1);
  AddBlob(activity, { 11, 10, 9 }, { 13, 12, 12 }, 0.6f, 2);
  Geometry t1 = Cube(48);
  t1.origin = { -0.5, 0.3, 0.1 };
  const Eigen::Matrix4d identity = Eigen::Matrix4d::Identity();
  const std::vector<IndexBox> boxes = EmittingBoxes(activity, table, identity, t1);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_FALSE(boxes[0].Overlaps(boxes[1]));
  // Every emitting T1 voxel lies in a box, and each box is inside the single box around all.
  const Volume everywhere = ComputeEmission(activity, etf, identity, t1);
  const IndexBox all = EmittingBox(activity, table, identity, t1);
  long long outside = 0, inside = 0;
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i)
        if (everywhere.At(i, j, k, 0) != 0.0f)
          (boxes[0].Contains(i, j, k) || boxes[1].Contains(i, j, k) ? inside : outside) += 1;
  EXPECT_EQ(outside, 0);
  EXPECT_GT(inside, 200);
  for (const IndexBox& b : boxes)
  {
    EXPECT_EQ(all.United(b).lo, all.lo);
    EXPECT_EQ(all.United(b).hi, all.hi);
  }
  EXPECT_LT(boxes[0].VoxelCount() + boxes[1].VoxelCount(), all.VoxelCount() / 4);
  // Cells touching at a corner are one group.
  activity.At(5, 6, 4) = 0.9f;
  activity.At(6, 7, 5) = 0.9f;
  AddBlob(activity, { 7, 8, 6 }, { 10, 9, 8 }, 0.7f, 3);
  EXPECT_EQ(EmittingBoxes(activity, table, identity, t1).size(), 1u);
  EXPECT_TRUE(EmittingBoxes(Volume(FmriGrid(16)), table, identity, t1).empty());
}

TEST(AmbientOcclusionVolume, SeparateClustersUpdateOnTheirOwnAndMatchARecomputation)
{
  // Two activations far apart (about 28 mm, R = 8 mm): each change sweeps only its own
  // cluster; after every map AE equals AE of the current emission from scratch, is exactly
  // zero outside AmbientEmissionBox, and that box is the clusters' reach.
  const Volume t1 = PhantomAnatomy(48, 17);
  const TransferFunction tf = Preset("T1Brain.json");
  const TransferFunction etf = Preset("EmissionRamp.json");
  LaoSettings s;
  s.rays = 16;
  s.radiusMm = 8.0;
  AmbientOcclusionVolume lao(s);
  lao.SetAnatomy(t1);
  lao.SetTransferFunction(tf);
  const Geometry fmri = FmriGrid(16);
  const Eigen::Matrix4d identity = Eigen::Matrix4d::Identity();
  const EmissionReach reach = AmbientEmissionReach(t1.GetGeometry(), s, lao.Directions());
  // The reach is R and a step (at most sqrt(3) mm here) upstream, plus 3 voxels, along each axis.
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_GE(reach.below[a], 8 + 1 + 3);
    EXPECT_LE(reach.below[a], 8 + 2 + 3);
    EXPECT_EQ(reach.below[a], reach.above[a]);
  }
  // Blob A near x = 6..12 mm, blob B near x = 36..42 mm (fMRI voxels 2..4 and 12..14).
  struct Map
  {
    bool a, b;
    unsigned seedA, seedB;
    int sweptClusters; // the clusters the update sweeps
  };
  const std::vector<Map> maps{ { true, true, 1, 2, 2 }, { true, true, 3, 2, 1 }, { true, true, 3, 4, 1 },
    { false, true, 0, 4, 1 }, { true, true, 5, 4, 1 }, { false, false, 0, 0, 2 } };
  const int half = 24; // the T1 voxels x < 24 belong to A
  for (std::size_t n = 0; n < maps.size(); ++n)
  {
    Volume activity(fmri);
    if (maps[n].a)
      AddBlob(activity, { 2, 5, 5 }, { 4, 8, 7 }, 0.8f, maps[n].seedA);
    if (maps[n].b)
      AddBlob(activity, { 12, 6, 4 }, { 14, 9, 8 }, 0.7f, maps[n].seedB);
    lao.SetActivity(activity, identity, etf);
    const auto& update = lao.LastEmissionUpdate();
    EXPECT_EQ(update.incremental, n > 0);
    EXPECT_EQ(update.clusters, maps[n].sweptClusters) << "map " << n;
    EXPECT_EQ(lao.EmittingClusterBoxes().size(), static_cast<std::size_t>(maps[n].a + maps[n].b)) << "map " << n;
    // The box: the reach of each blob's emitting voxels, found here by brute force.
    const Volume& emission = lao.Emission();
    IndexBox expected;
    for (const IndexBox& side :
      { IndexBox{ { 0, 0, 0 }, { half - 1, 47, 47 } }, IndexBox{ { half, 0, 0 }, { 47, 47, 47 } } })
      expected = expected.United(reach.Around(NonZeroBox(emission, side), t1.GetGeometry().dims));
    const IndexBox box = lao.AmbientEmissionBox();
    EXPECT_EQ(box.lo, expected.lo) << "map " << n;
    EXPECT_EQ(box.hi, expected.hi) << "map " << n;
    const Volume& glow = lao.EmissionGridAmbientEmission();
    EXPECT_EQ(LargestOutside(glow, box), 0.0f) << "map " << n;
    const Volume scratch = AmbientEmissionFast(lao.Extinction(), emission, s, lao.Directions());
    const double peak = std::max(1.0, Peak(scratch));
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(MaxAbsoluteDifference(glow, scratch, 1, c), 1e-5 * peak) << "map " << n;
  }
  EXPECT_TRUE(lao.AmbientEmissionBox().Empty());
  EXPECT_EQ(Peak(lao.AmbientEmission()), 0.0);
}

TEST(AmbientOcclusionVolume, OnACoarserGridTheT1AmbientEmissionIsInterpolatedWhenAskedForAndFollowsTheGlow)
{
  const Volume t1 = PhantomAnatomy(40, 19);
  LaoSettings s;
  s.rays = 16;
  s.radiusMm = 6.0;
  s.emissionGridFactor = 2;
  AmbientOcclusionVolume lao(s);
  lao.SetAnatomy(t1);
  lao.SetTransferFunction(Preset("T1Brain.json"));
  const TransferFunction etf = Preset("EmissionRamp.json");
  const Eigen::Matrix4d identity = Eigen::Matrix4d::Identity();
  // The glow moves from one corner to the far one: nothing of the first may stay on the T1 grid.
  for (const int at : { 1, 9 })
  {
    Volume activity(FmriGrid(14));
    AddBlob(activity, { at, at, at }, { at + 2, at + 2, at + 2 }, 0.9f, at);
    lao.SetActivity(activity, identity, etf);
    const Volume& coarse = lao.EmissionGridAmbientEmission();
    EXPECT_EQ(LargestOutside(coarse, lao.AmbientEmissionBox()), 0.0f);
    Volume everywhere(t1.GetGeometry(), 3);
    InterpolateToFiner(coarse, 2, IndexBox::Whole(t1.GetGeometry().dims), everywhere);
    ASSERT_GT(Peak(everywhere), 0.01);
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(MaxAbsoluteDifference(lao.AmbientEmission(), everywhere, 1, c), 0.0) << "blob at " << at;
  }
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
