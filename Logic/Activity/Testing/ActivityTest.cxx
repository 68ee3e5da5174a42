#include "InputError.h"
#include "NiftiIO.h"
#include "RestrictedCca.h"
#include "Significance.h"
#include "SlidingWindowActivity.h"
#include "SlidingWindowMoments.h"
#include "SpatialFilterBank.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <cmath>
#include <random>

using namespace neuroglow;
using neuroglow::testing::DataFile;

namespace
{
constexpr double Pi = 3.14159265358979323846;

Geometry SmallGrid()
{
  Geometry g;
  g.dims = { 12, 10, 3 };
  g.spacing = { 3, 3, 4 };
  return g;
}

// A run on SmallGrid: baseline 1000 + noise everywhere; voxels with i in [3, 5] carry the
// expected response (amplitude `cnr` x sigma), voxels with i in [8, 9] its negative.
std::vector<Volume> SyntheticRun(int volumes, double tr, const BlockParadigm& paradigm, double cnr,
  double ar, unsigned seed, double sigma = 10.0)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Geometry g = SmallGrid();
  std::vector<double> noise(g.VoxelCount(), 0.0);
  std::vector<Volume> run;
  for (int a = 0; a < volumes; ++a)
  {
    const double response = paradigm.Response(a * tr);
    Volume v(g);
    for (int k = 0; k < g.dims[2]; ++k)
      for (int j = 0; j < g.dims[1]; ++j)
        for (int i = 0; i < g.dims[0]; ++i)
        {
          double& e = noise[v.Offset(i, j, k)];
          e = a == 0 ? sigma * gauss(rng) : ar * e + std::sqrt(1 - ar * ar) * sigma * gauss(rng);
          double signal = 1000.0 + 0.5 * i + e;
          if (i >= 3 && i <= 5)
            signal += cnr * sigma * response;
          if (i >= 8 && i <= 9)
            signal -= cnr * sigma * response;
          v.At(i, j, k) = static_cast<float>(signal);
        }
    run.push_back(v);
  }
  return run;
}

ActivitySettings Settings(ActivityMethod method)
{
  ActivitySettings s;
  s.method = method;
  s.trS = 2.0;
  s.windowS = 60.0;
  s.paradigm.periodS = 30.0;
  s.paradigm.taskS = 15.0;
  return s;
}

double MaxDifference(const Volume& a, const Volume& b)
{
  double d = 0.0;
  for (std::size_t i = 0; i < a.Data().size(); ++i)
  {
    d = std::max(d, std::abs(static_cast<double>(a.Data()[i]) - b.Data()[i]));
  }
  return d;
}
} // namespace

TEST(SpatialFilterBank, AveragesTheNeighbourhoodAlongEachOrientation)
{
  Geometry g;
  g.dims = { 3, 3, 1 };
  Volume v(g);
  // Value = 10 * i + j, so the filters' answers are known.
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      v.At(i, j, 0) = static_cast<float>(10 * i + j);
  const auto f = SpatialFilterBank::Apply(v, 1, 1, 0);
  for (float x : f)
  {
    EXPECT_FLOAT_EQ(x, 11.0f); // every filter is symmetric about the centre of a linear field
  }
  v.At(2, 1, 0) = 100.0f; // east neighbour only: touches the isotropic and 0-degree filters
  const auto g2 = SpatialFilterBank::Apply(v, 1, 1, 0);
  EXPECT_FLOAT_EQ(g2[1], (1.0f + 11.0f + 100.0f) / 3.0f);
  EXPECT_FLOAT_EQ(g2[3], 11.0f);
  EXPECT_FLOAT_EQ(g2[0], 11.0f + (100.0f - 21.0f) * 2.0f / 16.0f);
  // At the slice corner, missing neighbours repeat the centre.
  const auto c = SpatialFilterBank::Apply(v, 0, 0, 0);
  EXPECT_FLOAT_EQ(c[2], (0.0f + 0.0f + 11.0f) / 3.0f);
}

TEST(SlidingWindowMoments, DetrendedCovariancesEqualTheDirectOnesAfterSliding)
{
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int voxels = 4, p = 3, q = 2, n = 30, window = 12;
  std::vector<std::vector<float>> ys;
  std::vector<Eigen::VectorXd> zs;
  std::vector<double> ts;
  SlidingWindowMoments moments(voxels, p, q);
  for (int s = 0; s < n; ++s)
  {
    std::vector<float> y(voxels * p);
    for (auto& x : y)
      x = static_cast<float>(500.0 + 0.3 * s + gauss(rng));
    Eigen::VectorXd z(q);
    z << std::sin(0.3 * s), gauss(rng);
    ys.push_back(y);
    zs.push_back(z);
    ts.push_back(2.0 * s + 100.0);
    moments.Accumulate(ts[s], y, z, +1.0, {});
    if (s >= window)
      moments.Accumulate(ts[s - window], ys[s - window], zs[s - window], -1.0, {});
  }
  // Direct on the last `window` samples.
  Eigen::MatrixXd d(window, 2), z(window, q);
  for (int s = 0; s < window; ++s)
  {
    d(s, 0) = 1.0;
    d(s, 1) = ts[n - window + s];
    z.row(s) = zs[n - window + s].transpose();
  }
  const auto qr = d.colPivHouseholderQr();
  const Eigen::MatrixXd zr = z - d * qr.solve(z);
  EXPECT_LT((moments.RegressorCovariance() - zr.transpose() * zr / window).norm(), 1e-10);
  for (int v = 0; v < voxels; ++v)
  {
    Eigen::MatrixXd y(window, p);
    for (int s = 0; s < window; ++s)
      for (int a = 0; a < p; ++a)
        y(s, a) = ys[n - window + s][v * p + a];
    const Eigen::MatrixXd coefficients = qr.solve(y);
    const Eigen::MatrixXd yr = y - d * coefficients;
    SlidingWindowMoments::Small cyy, cyz;
    moments.VoxelCovariance(v, moments.PrepareDetrend(), cyy, cyz);
    EXPECT_LT((cyy - yr.transpose() * yr / window).norm(), 1e-8);
    EXPECT_LT((cyz - yr.transpose() * zr / window).norm(), 1e-8);
  }
  EXPECT_EQ(moments.Count(), window);
}

TEST(RestrictedCca, FastSolverAgreesWithTheGeneralEigenproblemOnEverySubset)
{
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int restrictedDiffered = 0;
  for (int trial = 0; trial < 200; ++trial)
  {
    const int n = 40;
    Eigen::MatrixXd x(n, 4), y(n, 5);
    for (int s = 0; s < n; ++s)
    {
      x.row(s) << std::sin(0.3 * s), std::sin(0.6 * s), std::cos(0.3 * s), std::cos(0.6 * s);
      for (int a = 0; a < 5; ++a)
        y(s, a) = gauss(rng) + (trial % 3) * 0.4 * x(s, a % 4) * (a % 2 ? -1 : 1);
    }
    x.rowwise() -= x.colwise().mean();
    y.rowwise() -= y.colwise().mean();
    const Eigen::MatrixXd cxx = x.transpose() * x / n, cyy = y.transpose() * y / n,
                          cyx = y.transpose() * x / n;
    const RestrictedCca solver(cxx);
    for (bool restricted : { false, true })
    {
      const CcaSolution fast = solver.Solve(cyy, cyx, restricted);
      const CcaSolution slow = RestrictedCca::Reference(cxx, cyy, cyx, restricted);
      ASSERT_NEAR(fast.rho, slow.rho, 1e-9) << "trial " << trial << " restricted " << restricted;
      if (restricted)
      {
        EXPECT_TRUE((fast.wy.array() >= -1e-9 * fast.wy.cwiseAbs().maxCoeff()).all());
        const CcaSolution free = solver.Solve(cyy, cyx, false);
        EXPECT_LE(fast.rho, free.rho + 1e-12);
        restrictedDiffered += fast.rho < free.rho - 1e-6;
      }
    }
  }
  EXPECT_GT(restrictedDiffered, 20); // the restriction was exercised, not always admissible
}

TEST(RestrictedCca, AnExactSinusoidHasCorrelationOneAndSingularInputGivesZero)
{
  const int n = 30;
  Eigen::MatrixXd x(n, 4), y(n, 2);
  for (int s = 0; s < n; ++s)
  {
    x.row(s) << std::sin(0.4 * s), std::sin(0.8 * s), std::cos(0.4 * s), std::cos(0.8 * s);
    y.row(s) << 3.0 * std::sin(0.4 * s + 0.7), 2.0 * std::sin(0.4 * s + 0.7);
  }
  x.rowwise() -= x.colwise().mean();
  y.rowwise() -= y.colwise().mean();
  const Eigen::MatrixXd cxx = x.transpose() * x / n;
  const RestrictedCca solver(cxx);
  Eigen::MatrixXd cy1 = y.leftCols(1).transpose() * y.leftCols(1) / n;
  EXPECT_NEAR(solver.Solve(cy1, y.leftCols(1).transpose() * x / n, true).rho, 1.0, 1e-9);
  // Two identical (collinear) signals: Cyy is singular; no NaN, just 0.
  const Eigen::MatrixXd cyy = y.transpose() * y / n;
  const CcaSolution s = solver.Solve(cyy, y.transpose() * x / n, true);
  EXPECT_FALSE(std::isnan(s.rho));
  EXPECT_EQ(solver.Solve(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 4), true).rho, 0.0);
}

TEST(SlidingWindowActivity, FindsTaskAndRestActivationWithTheirSigns)
{
  const ActivitySettings s = Settings(ActivityMethod::Cca);
  const auto run = SyntheticRun(60, s.trS, s.paradigm, 1.5, 0.2, 5);
  SlidingWindowActivity activity(SmallGrid(), s);
  for (std::size_t a = 0; a < run.size(); ++a)
  {
    activity.AddVolume(run[a], a * s.trS);
  }
  const ActivityMap map = activity.Compute();
  double task = 0.0, rest = 0.0, none = 0.0;
  int nt = 0, nr = 0, nn = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 1; j < 9; ++j) // away from the in-plane edges
      for (int i = 0; i < 12; ++i)
      {
        const float v = map.value.At(i, j, k);
        if (i >= 4 && i <= 4) { task += v; ++nt; }
        else if (i == 0 || i == 11) { none += std::abs(v); ++nn; }
        else if (i == 8 || i == 9) { rest += v; ++nr; }
      }
  EXPECT_GT(task / nt, 0.7);   // in phase with the task: positive
  EXPECT_LT(rest / nr, -0.6);  // activated in the rest blocks: negative
  EXPECT_LT(none / nn, 0.6);
  EXPECT_LT(map.pvalue.At(4, 5, 1), 1e-3);
}

TEST(SlidingWindowActivity, IncrementalUpdatesEqualTheFullRecomputation)
{
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    ActivitySettings s = Settings(method);
    s.refreshEvery = 1000; // no rebuild: the running sums alone over many slides
    const auto run = SyntheticRun(90, s.trS, s.paradigm, 1.0, 0.3, 9);
    SlidingWindowActivity activity(SmallGrid(), s);
    for (std::size_t a = 0; a < run.size(); ++a)
    {
      activity.AddVolume(run[a], a * s.trS);
      if (a == 20 || a == 50 || a == 89)
      {
        const ActivityMap fast = activity.Compute();
        const ActivityMap slow = activity.ComputeReference();
        EXPECT_LT(MaxDifference(fast.value, slow.value), 1e-5) << "volume " << a;
        EXPECT_LT(MaxDifference(fast.pvalue, slow.pvalue), 1e-5) << "volume " << a;
        EXPECT_EQ(fast.samples, std::min<int>(a + 1, activity.WindowVolumes()));
      }
    }
  }
}

TEST(SlidingWindowActivity, ZeroVarianceAndBackgroundGiveZeroNotNan)
{
  ActivitySettings s = Settings(ActivityMethod::Cca);
  Geometry g = SmallGrid();
  SlidingWindowActivity activity(g, s);
  for (int a = 0; a < 40; ++a)
  {
    Volume v(g);
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 10; ++j)
        for (int i = 0; i < 12; ++i)
          v.At(i, j, k) = i < 6 ? 800.0f : (i < 11 ? 800.0f + static_cast<float>((a * 7919 + i * 31 + j) % 17) : 0.0f);
    activity.AddVolume(v, a * s.trS);
  }
  const ActivityMap map = activity.Compute();
  for (std::size_t i = 0; i < map.value.Data().size(); ++i)
  {
    ASSERT_TRUE(std::isfinite(map.value.Data()[i]));
    ASSERT_TRUE(std::isfinite(map.pvalue.Data()[i]));
  }
  EXPECT_EQ(map.value.At(2, 5, 1), 0.0f);  // constant in time
  EXPECT_EQ(map.value.At(11, 5, 1), 0.0f); // background, outside the mask
  EXPECT_EQ(map.pvalue.At(11, 5, 1), 1.0f);
  EXPECT_FALSE(activity.Mask()[map.value.Offset(11, 5, 1)]);
}

TEST(SlidingWindowActivity, RefusesAVolumeOfAnotherGrid)
{
  SlidingWindowActivity activity(SmallGrid(), Settings(ActivityMethod::Cca));
  Geometry other = SmallGrid();
  other.dims[2] = 4;
  EXPECT_THROW(activity.AddVolume(Volume(other), 0.0), InputError);
}

TEST(Significance, FalsePositiveRateOnNullDataIsNearTheNominalLevel)
{
  // Null runs (no activation anywhere), AR(0.3) noise: the share of p < 0.05.
  for (ActivityMethod method : { ActivityMethod::Glm, ActivityMethod::Cca })
  {
    ActivitySettings s = Settings(method);
    s.windowS = 80.0;
    int positives = 0, tested = 0;
    for (unsigned seed = 1; seed <= 6; ++seed)
    {
      const auto run = SyntheticRun(40, s.trS, s.paradigm, 0.0, 0.3, 100 + seed);
      SlidingWindowActivity activity(SmallGrid(), s);
      for (std::size_t a = 0; a < run.size(); ++a)
        activity.AddVolume(run[a], a * s.trS);
      const ActivityMap map = activity.Compute();
      for (float p : map.pvalue.Data())
      {
        positives += p < 0.05f;
        ++tested;
      }
    }
    const double rate = static_cast<double>(positives) / tested;
    RecordProperty(method == ActivityMethod::Cca ? "cca_fpr" : "glm_fpr", std::to_string(rate));
    EXPECT_LT(rate, 0.08) << (method == ActivityMethod::Cca ? "CCA" : "GLM");
    EXPECT_GT(rate, 0.025) << (method == ActivityMethod::Cca ? "CCA" : "GLM");
  }
}

TEST(Significance, BenjaminiHochbergPicksTheLargestPassingPValue)
{
  // m = 5, q = 0.05: thresholds 0.01, 0.02, 0.03, 0.04, 0.05.
  EXPECT_DOUBLE_EQ(FdrThreshold({ 0.001, 0.015, 0.029, 0.5, 0.9 }, 0.05), 0.029);
  EXPECT_DOUBLE_EQ(FdrThreshold({ 0.2, 0.3, 0.4 }, 0.05), 0.0);
  EXPECT_NEAR(CcaPValue(0.0, 5, 4, 40), 1.0, 1e-12);
  // chi2 = -(40 - 1 - 5) ln(1 - 0.81) with 20 df; scipy.stats.chi2.sf gives 2.4735e-05.
  EXPECT_NEAR(CcaPValue(0.9, 5, 4, 40), 2.4735097770772408e-05, 1e-10);
  EXPECT_NEAR(TPValue(1.96, 1e6), 0.05, 1e-3);
}

TEST(SlidingWindowActivityRealData, NitimeRestingRunGivesFiniteBoundedMaps)
{
  const std::string path = DataFile("fmri1.nii.gz");
  NEUROGLOW_REQUIRE_DATA(path);
  const NiftiFile f = ReadNifti(path);
  ActivitySettings s;
  s.trS = f.series.trSeconds;
  s.windowS = 40 * s.trS;
  SlidingWindowActivity activity(f.series.geometry, s);
  for (std::size_t a = 0; a < f.series.volumes.size(); ++a)
    activity.AddVolume(f.series.volumes[a], a * s.trS);
  const ActivityMap map = activity.Compute();
  int masked = 0;
  for (std::size_t i = 0; i < map.value.Data().size(); ++i)
  {
    ASSERT_TRUE(std::isfinite(map.value.Data()[i]));
    ASSERT_LE(std::abs(map.value.Data()[i]), 1.0f);
    masked += activity.Mask()[i];
  }
  EXPECT_GT(masked, 100);
  EXPECT_LT(MaxDifference(map.value, activity.ComputeReference().value), 1e-5);
}
