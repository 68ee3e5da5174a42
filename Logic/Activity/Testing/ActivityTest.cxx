#include "CcaBlockSolver.h"
#include "CcaBound.h"
#include "InputError.h"
#include "MathConstants.h"
#include "NiftiIO.h"
#include "RestrictedCca.h"
#include "Significance.h"
#include "SlidingWindowActivity.h"
#include "SlidingWindowMoments.h"
#include "SpatialFilterBank.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <bitset>
#include <cmath>
#include <limits>
#include <random>

using namespace neuroglow;
using neuroglow::testing::DataFile;

namespace
{

Geometry SmallGrid()
{
  Geometry g;
  g.dims = { 12, 10, 3 };
  g.spacing = { 3, 3, 4 };
  return g;
}

// A run on SmallGrid: baseline 1000 + noise everywhere; voxels with i in [3, 5] carry the
// expected response (amplitude `cnr` x sigma), voxels with i in [8, 9] its negative.
std::vector<Volume> SyntheticRun(
  int volumes, double tr, const TaskDesign& design, double cnr, double ar, unsigned seed, double sigma = 10.0)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Geometry g = SmallGrid();
  std::vector<double> noise(g.VoxelCount(), 0.0);
  std::vector<Volume> run;
  for (int a = 0; a < volumes; ++a)
  {
    const double response = design.ContrastResponse({}, a * tr);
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
  s.design = TaskDesign::Periodic({ 30.0, 15.0 });
  return s;
}

// Covariances of a random voxel: five signals against the four-sinusoid basis over 40
// samples. kind 0: noise with some of the basis mixed in (signs vary, so the restriction
// bites); 1: as 0 with signal 4 nearly a combination of 0..2 (unexplained share of its
// variance ~1e-8 to 1e-6: ill-conditioned, not singular); 2: signal 4 exactly signal 1
// (singular); 3: strong signal of one sign in every filter (rho near 1); 4: as 1 with a
// share ~1e-12 to 1e-9, around the singularity rule (1e-10).
struct Covariances
{
  Eigen::MatrixXd cxx, cyy, cyx;
};
Covariances RandomCovariances(std::mt19937& rng, int kind)
{
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int n = 40;
  Eigen::MatrixXd x(n, 4), y(n, 5);
  const double mix = kind == 3 ? 3.0 : 0.5 * gauss(rng);
  const double tiny = kind == 1 ? std::pow(10.0, -4.0 + uniform(rng)) : std::pow(10.0, -6.0 + 1.5 * uniform(rng));
  for (int s = 0; s < n; ++s)
  {
    x.row(s) << std::sin(0.3 * s), std::sin(0.6 * s), std::cos(0.3 * s), std::cos(0.6 * s);
    for (int a = 0; a < 5; ++a)
      y(s, a) = gauss(rng) + mix * x(s, a % 4) * (kind == 3 || a % 2 ? 1 : -1);
  }
  if (kind == 1 || kind == 4)
    y.col(4) = y.col(0) + 0.5 * y.col(1) - y.col(2) +
      tiny * Eigen::VectorXd::NullaryExpr(n, [&](Eigen::Index) { return gauss(rng); });
  if (kind == 2)
    y.col(4) = y.col(1);
  x.rowwise() -= x.colwise().mean();
  y.rowwise() -= y.colwise().mean();
  return { x.transpose() * x / n, y.transpose() * y / n, y.transpose() * x / n };
}

// What the fast paths must agree with the reference to: rounding, but for the
// ill-conditioned kind, the machine precision over the unexplained share (1e-8).
double Tolerance(int kind)
{
  return kind == 1 ? 1e-6 : 1e-9;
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
  // More voxels than one block of lanes, and not a multiple of it.
  const int voxels = SlidingWindowMoments::Lanes + 3, p = 3, q = 2, n = 30, window = 12;
  std::vector<std::vector<float>> ys;
  std::vector<Eigen::VectorXd> zs;
  std::vector<double> ts;
  SlidingWindowMoments moments(voxels, p, q);
  for (int s = 0; s < n; ++s)
  {
    std::vector<float> y(moments.SignalSize());
    for (int v = 0; v < voxels; ++v)
      for (int a = 0; a < p; ++a)
        y[moments.SignalIndex(v, a)] = static_cast<float>(500.0 + 0.3 * s + gauss(rng));
    Eigen::VectorXd z(q);
    z << std::sin(0.3 * s), gauss(rng);
    ys.push_back(y);
    zs.push_back(z);
    ts.push_back(2.0 * s + 100.0);
    if (s < window)
      moments.Accumulate(ts[s], y, z, +1.0);
    else if (s % 2)
      moments.Slide(ts[s], y, z, ts[s - window], ys[s - window], zs[s - window]);
    else
    {
      moments.Accumulate(ts[s], y, z, +1.0);
      moments.Accumulate(ts[s - window], ys[s - window], zs[s - window], -1.0);
    }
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
        y(s, a) = ys[n - window + s][moments.SignalIndex(v, a)];
    const Eigen::MatrixXd coefficients = qr.solve(y);
    const Eigen::MatrixXd yr = y - d * coefficients;
    SlidingWindowMoments::Small cyy, cyz;
    moments.VoxelCovariance(v, moments.PrepareDetrend(), cyy, cyz);
    EXPECT_LT((cyy - yr.transpose() * yr / window).norm(), 1e-8);
    EXPECT_LT((cyz - yr.transpose() * zr / window).norm(), 1e-8);
  }
  EXPECT_EQ(moments.Count(), window);
}

TEST(SlidingWindowMoments, PartialsOutTheNuisanceAsARegressionOnItWould)
{
  // Nuisance like realignment parameters: a drifting translation (mm), a rotation (radians,
  // 1e3 smaller), an axis that never moved (all 0) and a copy of the first (collinear): the
  // pseudo-inverse keeps 2 of the 4 columns.
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int voxels = SlidingWindowMoments::Lanes + 3, p = 3, q = 2, k = 4, n = 40, window = 16;
  SlidingWindowMoments moments(voxels, p, q, k);
  std::vector<std::vector<float>> ys;
  std::vector<Eigen::VectorXd> zs;
  std::vector<double> ts;
  double walk = 0.0;
  for (int s = 0; s < n; ++s)
  {
    walk += 0.1 * gauss(rng);
    const double rotation = 1e-3 * gauss(rng);
    Eigen::VectorXd z(q + k);
    z << std::sin(0.3 * s), gauss(rng), walk, rotation, 0.0, 2.0 * walk;
    std::vector<float> y(moments.SignalSize());
    for (int v = 0; v < voxels; ++v)
      for (int a = 0; a < p; ++a)
        y[moments.SignalIndex(v, a)] =
          static_cast<float>(500.0 + 0.3 * s + 4.0 * walk + 800.0 * rotation + z[0] * (a + 1) + gauss(rng));
    ys.push_back(y);
    zs.push_back(z);
    ts.push_back(1.0 * s);
    if (s < window)
      moments.Accumulate(ts[s], y, z, +1.0);
    else
      moments.Slide(ts[s], y, z, ts[s - window], ys[s - window], zs[s - window]);
  }
  // Direct: residuals of a least-squares fit on [1, t, nuisance] over the window.
  Eigen::MatrixXd d(window, 2 + k), z(window, q);
  for (int s = 0; s < window; ++s)
  {
    const int at = n - window + s;
    d.row(s) << 1.0, ts[at], zs[at].tail(k).transpose();
    z.row(s) = zs[at].head(q).transpose();
  }
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> fit(d);
  const Eigen::MatrixXd zr = z - d * fit.solve(z);
  const SlidingWindowMoments::Detrend detrend = moments.PrepareDetrend();
  EXPECT_EQ(detrend.rank, 2) << "the constant and the copied columns are not counted";
  EXPECT_LT((moments.RegressorCovariance() - zr.transpose() * zr / window).norm(), 1e-9);
  for (int v = 0; v < voxels; ++v)
  {
    Eigen::MatrixXd y(window, p);
    for (int s = 0; s < window; ++s)
      for (int a = 0; a < p; ++a)
        y(s, a) = ys[n - window + s][moments.SignalIndex(v, a)];
    const Eigen::MatrixXd yr = y - d * fit.solve(y);
    SlidingWindowMoments::Small cyy, cyz;
    moments.VoxelCovariance(v, detrend, cyy, cyz);
    EXPECT_LT((cyy - yr.transpose() * yr / window).norm(), 1e-6) << "voxel " << v;
    EXPECT_LT((cyz - yr.transpose() * zr / window).norm(), 1e-6) << "voxel " << v;
  }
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
    const Eigen::MatrixXd cxx = x.transpose() * x / n, cyy = y.transpose() * y / n, cyx = y.transpose() * x / n;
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

TEST(RestrictedCca, TheBoundIsNeverBelowTheExactRho)
{
  std::mt19937 rng(21);
  double gap = 0.0;
  int gaps = 0;
  for (int trial = 0; trial < 1000; ++trial)
  {
    const int kind = trial % 5;
    const Covariances c = RandomCovariances(rng, kind);
    const RestrictedCca solver(c.cxx);
    const double bound = solver.Bound(c.cyy, c.cyx);
    for (bool restricted : { true, false })
    {
      const double rho = solver.Solve(c.cyy, c.cyx, restricted).rho;
      ASSERT_GE(bound, rho) << "trial " << trial << " restricted " << restricted;
      if (kind != 4) // at the singularity rule the reference may take another subset as singular
      {
        ASSERT_GE(bound, RestrictedCca::Reference(c.cxx, c.cyy, c.cyx, restricted).rho - Tolerance(kind))
          << "trial " << trial;
      }
      if (!restricted && kind == 0)
      {
        gap += bound - rho;
        ++gaps;
      }
    }
    if (kind == 2)
    {
      EXPECT_TRUE(std::isinf(bound)) << "singular filters: no bound";
    }
    else if (kind <= 1)
    {
      EXPECT_LT(bound, 1.0) << "noise: informative (with four strong canonical correlations it can exceed 1)";
    }
  }
  // Informative: on noise it is close to the unrestricted rho (0.02 on average here; the
  // trace bound, sqrt of the sum of the squared canonical correlations, is ~0.2 above).
  EXPECT_LT(gap / gaps, 0.05);
}

TEST(RestrictedCca, AWarmStartGivesTheColdStartAnswer)
{
  std::mt19937 rng(23);
  for (int trial = 0; trial < 100; ++trial)
  {
    const Covariances c = RandomCovariances(rng, trial % 5);
    const RestrictedCca solver(c.cxx);
    const CcaSolution cold = solver.Solve(c.cyy, c.cyx, true);
    for (unsigned first = 1; first < 32; ++first)
    {
      const CcaSolution warm = solver.Solve(c.cyy, c.cyx, true, first);
      ASSERT_EQ(warm.rho, cold.rho) << "trial " << trial << " first " << first;
      ASSERT_EQ(warm.subset, cold.subset);
    }
  }
}

TEST(CcaBlockSolver, EveryLaneEqualsTheReference)
{
  // Blocks of random voxels of every kind, solved in SIMD lanes; a lane the block solver
  // leaves to the scalar path must get the reference's answer there too.
  std::mt19937 rng(29);
  constexpr int L = CcaBoundBlock::Lanes;
  int solved = 0;
  for (int b = 0; b < 60; ++b)
  {
    std::vector<Covariances> lanes;
    CcaBoundBlock block;
    block.Clear();
    for (int l = 0; l < L; ++l)
    {
      lanes.push_back(RandomCovariances(rng, (b + l) % 4));
      // One shared basis per block, as in a map: whiten every lane with the first's Cxx.
      const WhitenedCovariance w = RestrictedCca(lanes[0].cxx).Whiten(lanes[l].cyy, lanes[l].cyx);
      for (int a = 0; a < 5; ++a)
      {
        for (int d = a; d < 5; ++d)
          block.cyy[CcaBoundBlock::Packed(a, d, 5)][l] = w.cyy[a][d];
        for (int d = 0; d < 4; ++d)
          block.z[a][d][l] = w.z[a][d];
      }
    }
    for (bool restricted : { true, false })
    {
      CcaBlockSolution out;
      SolveCcaBlock(block, restricted, 3, out);
      for (int l = 0; l < L; ++l)
      {
        const int kind = (b + l) % 4;
        const CcaSolution reference = RestrictedCca::Reference(lanes[0].cxx, lanes[l].cyy, lanes[l].cyx, restricted);
        const CcaSolution scalar = RestrictedCca(lanes[0].cxx).Solve(lanes[l].cyy, lanes[l].cyx, restricted);
        ASSERT_NEAR(scalar.rho, reference.rho, Tolerance(kind)) << "block " << b << " lane " << l;
        if (out.fallback[l])
          continue;
        ++solved;
        ASSERT_NEAR(out.rho[l], reference.rho, Tolerance(kind))
          << "block " << b << " lane " << l << " restricted " << restricted;
        // Duplicate filters (kind 2) tie exactly: then only the number of filters is defined.
        if (reference.rho > 1e-6)
        {
          EXPECT_EQ(std::bitset<5>(out.subset[l]).count(), std::bitset<5>(reference.subset).count());
          EXPECT_TRUE(kind == 2 || out.subset[l] == reference.subset) << "block " << b << " lane " << l;
        }
        double largest = 0.0;
        for (int a = 0; a < 5; ++a)
          largest = std::max(largest, std::abs(out.wy[a][l]));
        for (int a = 0; a < 5; ++a)
          EXPECT_TRUE(!restricted || out.wy[a][l] >= -1e-9 * largest) << "restricted weights are non-negative";
      }
    }
  }
  EXPECT_GT(solved, 800); // most lanes are solved in the block (unrestricted singular ones are not)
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
  const auto run = SyntheticRun(60, s.trS, s.design, 1.5, 0.2, 5);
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
        if (i >= 4 && i <= 4)
        {
          task += v;
          ++nt;
        }
        else if (i == 0 || i == 11)
        {
          none += std::abs(v);
          ++nn;
        }
        else if (i == 8 || i == 9)
        {
          rest += v;
          ++nr;
        }
      }
  EXPECT_GT(task / nt, 0.7);  // in phase with the task: positive
  EXPECT_LT(rest / nr, -0.6); // activated in the rest blocks: negative
  EXPECT_LT(none / nn, 0.6);
  EXPECT_LT(map.pvalue.At(4, 5, 1), 1e-3);
}

TEST(SlidingWindowActivity, IncrementalUpdatesEqualTheFullRecomputation)
{
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    ActivitySettings s = Settings(method);
    s.refreshEvery = 1000; // no rebuild: the running sums alone over many slides
    const auto run = SyntheticRun(90, s.trS, s.design, 1.0, 0.3, 9);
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

namespace
{
// An event-related design: 2 s events, alternating between two conditions, onsets 4-10 s apart.
TaskDesign TwoConditionEvents(double runS, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> gap(4.0, 10.0);
  std::vector<DesignEvent> events;
  int condition = 0;
  for (double t = 3.0; t < runS; t += gap(rng))
  {
    events.push_back({ t, 2.0, condition });
    condition = 1 - condition;
  }
  return TaskDesign::FromEvents({ "finger", "foot" }, events);
}

// SmallGrid, noise sigma 10: voxels with i in [3, 5] respond to "finger" only, i in [8, 9] to
// "foot" only, each with amplitude `amplitude` x sigma.
std::vector<Volume> TwoConditionRun(const TaskDesign& design, int volumes, double tr, double amplitude, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 10.0);
  std::vector<Volume> run;
  for (int a = 0; a < volumes; ++a)
  {
    Volume v(SmallGrid());
    const double finger = design.Response(0, a * tr), foot = design.Response(1, a * tr);
    for (std::size_t n = 0; n < v.Data().size(); ++n)
    {
      const int i = static_cast<int>(n % SmallGrid().dims[0]);
      const double bold = i >= 3 && i <= 5 ? finger : (i >= 8 && i <= 9 ? foot : 0.0);
      v.Data()[n] = static_cast<float>(1000.0 + 0.5 * i + gauss(rng) + amplitude * 10.0 * bold);
    }
    run.push_back(v);
  }
  return run;
}
} // namespace

TEST(SlidingWindowActivity, EventDesignsOfBothMethodsEqualTheReference)
{
  const TaskDesign design = TwoConditionEvents(200.0, 3);
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
    for (bool derivatives : { false, true })
      for (const char* contrast : { "", "finger-foot" })
      {
        ActivitySettings s = Settings(method);
        s.design = design;
        s.contrast = design.Contrast(contrast);
        s.temporalDerivatives = derivatives;
        const auto run = SyntheticRun(70, s.trS, design, 8.0, 0.3, 23); // 2 s events: a small response
        SlidingWindowActivity activity(SmallGrid(), s);
        for (std::size_t a = 0; a < run.size(); ++a)
        {
          activity.AddVolume(run[a], a * s.trS);
          if (a == 35 || a == 69)
          {
            const ActivityMap fast = activity.Compute(), slow = activity.ComputeReference();
            const std::string what = std::string(method == ActivityMethod::Cca ? "CCA" : "GLM") +
              (derivatives ? " with derivatives" : "") + ", contrast \"" + contrast + "\", volume " + std::to_string(a);
            EXPECT_LT(MaxDifference(fast.value, slow.value), 1e-5) << what;
            EXPECT_LT(MaxDifference(fast.pvalue, slow.pvalue), 1e-5) << what;
            if (*contrast == '\0')
            {
              EXPECT_LT(fast.pvalue.At(4, 5, 1), 1e-3) << what; // both conditions drive i in [3, 5]
              EXPECT_GT(fast.value.At(4, 5, 1), 0.0f) << what;
            }
          }
        }
      }
}

namespace
{
// Head motion partly locked to the task: x translation = 0.3 mm x the expected response
// plus a random walk (0.04 mm steps), y a random walk, one rotation jitter (radians), three
// axes still. Rows j >= 7 carry an artefact of 100 per mm of x translation (10 x the noise's
// sigma), as the interpolation and spin history that realignment leaves behind would.
struct MovingRun
{
  std::vector<Volume> volumes;
  std::vector<RealignmentParameters> motion;
};

MovingRun StimulusCorrelatedMotion(const ActivitySettings& s, int volumes, unsigned seed)
{
  MovingRun run{ SyntheticRun(volumes, s.trS, s.design, 5.0, 0.2, seed), {} };
  std::mt19937 rng(seed + 1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double walkX = 0.0, walkY = 0.0;
  for (int a = 0; a < volumes; ++a)
  {
    walkX += 0.04 * gauss(rng);
    walkY += 0.04 * gauss(rng);
    const double tx = 0.3 * s.design.ContrastResponse({}, a * s.trS) + walkX;
    run.motion.push_back({ tx, walkY, 0.0, 0.0, 0.002 * gauss(rng), 0.0 });
    Volume& v = run.volumes[a];
    const auto& d = v.GetGeometry().dims;
    for (int k = 0; k < d[2]; ++k)
      for (int j = 7; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i)
          v.At(i, j, k) += static_cast<float>(100.0 * tx);
  }
  return run;
}

// Outside the activated columns (i = 0, 1, 11): the mean |statistic| of the rows with the
// artefact (j >= 7) over that of the rows without (j < 7): about 1 where the artefact is
// gone, several times that where it passes for activation.
double ArtefactOverNoise(const ActivityMap& map)
{
  double artefact = 0.0, noise = 0.0;
  const auto& d = map.value.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i : { 0, 1, 11 })
      {
        (j >= 7 ? artefact : noise) += std::abs(map.value.At(i, j, k)) / (j >= 7 ? d[1] - 7 : 7);
      }
  return artefact / noise;
}

// Rows without the artefact (j < 7): the mean statistic of the activated columns (i 3-5) over
// the mean |statistic| of the quiet ones (i = 0, 1, 11).
double ActivationOverNoise(const ActivityMap& map)
{
  double active = 0.0, noise = 0.0;
  const auto& d = map.value.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < 7; ++j)
    {
      for (int i : { 3, 4, 5 })
        active += map.value.At(i, j, k);
      for (int i : { 0, 1, 11 })
        noise += std::abs(map.value.At(i, j, k));
    }
  return active / noise;
}
} // namespace

TEST(SlidingWindowActivity, MotionRegressorsEqualTheReferenceAndRemoveTaskLockedMotion)
{
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
    for (bool derivatives : { false, true })
    {
      ActivitySettings plain = Settings(method);
      plain.windowS = 160.0; // the whole run of 80 volumes
      ActivitySettings s = plain;
      s.motionRegressors = true;
      s.motionDerivatives = derivatives;
      const std::string what =
        std::string(method == ActivityMethod::Cca ? "CCA" : "GLM") + (derivatives ? " with derivatives" : "");
      const MovingRun run = StimulusCorrelatedMotion(s, 80, 41);
      SlidingWindowActivity with(SmallGrid(), s), without(SmallGrid(), plain);
      for (std::size_t a = 0; a < run.volumes.size(); ++a)
      {
        with.AddVolume(run.volumes[a], a * s.trS, run.motion[a]);
        without.AddVolume(run.volumes[a], a * s.trS);
      }
      const ActivityMap fast = with.Compute(), slow = with.ComputeReference(), uncorrected = without.Compute();
      EXPECT_LT(MaxDifference(fast.value, slow.value), 1e-5) << what;
      EXPECT_LT(MaxDifference(fast.pvalue, slow.pvalue), 1e-5) << what;
      EXPECT_EQ(fast.nuisanceRank, derivatives ? 6 : 3) << what << ": three axes never moved";
      EXPECT_GT(ArtefactOverNoise(uncorrected), 2.0) << what << ": the artefact passes for activation";
      EXPECT_LT(ArtefactOverNoise(fast), 1.4) << what << ": the motion regressors take it out";
      EXPECT_GT(ActivationOverNoise(fast), 2.0)
        << what << ": the activation stays (" << ActivationOverNoise(fast) << " over the noise; "
        << ActivationOverNoise(uncorrected) << " without)";
    }
}

TEST(SlidingWindowActivity, PolynomialDriftTakesOutACubicTrendAndEqualsTheReference)
{
  // AFNI's degree rule: the 80 s window keeps its linear drift, 300 s gets a cubic, the
  // whole run a cubic.
  ActivitySettings rule = Settings(ActivityMethod::Cca);
  rule.polynomialDrift = true;
  rule.windowS = 80.0;
  EXPECT_EQ(DriftDegree(rule), 1);
  rule.windowS = 160.0;
  EXPECT_EQ(DriftDegree(rule), 2);
  rule.wholeRun = true;
  EXPECT_EQ(DriftDegree(rule), 3);
  rule.polynomialDrift = false;
  EXPECT_EQ(DriftDegree(rule), 1);
  // A cubic of the run's time added to every voxel (10 sigma over the run) is in the
  // nuisance's span: with the drift regressed the map does not see it; without, it does.
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    ActivitySettings s = Settings(method);
    s.windowS = 300.0;
    s.polynomialDrift = true;
    ActivitySettings linear = s;
    linear.polynomialDrift = false;
    const auto run = SyntheticRun(100, s.trS, s.design, 1.0, 0.3, 17);
    SlidingWindowActivity clean(SmallGrid(), s), drifting(SmallGrid(), s), linearOnly(SmallGrid(), linear),
      linearClean(SmallGrid(), linear);
    for (std::size_t a = 0; a < run.size(); ++a)
    {
      const double u = (a * s.trS - 100.0) / 100.0;
      Volume moved = run[a];
      for (float& v : moved.Data())
        v += static_cast<float>(100.0 * (u * u * u - 0.5 * u * u));
      clean.AddVolume(run[a], a * s.trS);
      linearClean.AddVolume(run[a], a * s.trS);
      drifting.AddVolume(moved, a * s.trS);
      linearOnly.AddVolume(moved, a * s.trS);
    }
    const ActivityMap fast = drifting.Compute(), slow = drifting.ComputeReference();
    const std::string what = method == ActivityMethod::Cca ? "CCA" : "GLM";
    EXPECT_EQ(fast.nuisanceRank, 2) << what;
    EXPECT_LT(MaxDifference(fast.value, slow.value), 1e-5) << what;
    EXPECT_LT(MaxDifference(fast.pvalue, slow.pvalue), 1e-5) << what;
    EXPECT_LT(MaxDifference(fast.value, clean.Compute().value), 1e-3) << what << ": the cubic is gone";
    EXPECT_GT(MaxDifference(linearOnly.Compute().value, linearClean.Compute().value), 0.1)
      << what << ": a linear drift alone leaves it";
  }
}

TEST(SlidingWindowActivity, AContrastBetweenConditionsSignsTheVoxelsThatPreferEach)
{
  const TaskDesign design = TwoConditionEvents(240.0, 5);
  const auto run = TwoConditionRun(design, 120, 2.0, 8.0, 41);
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    ActivitySettings s = Settings(method);
    s.design = design;
    s.contrast = design.Contrast("finger-foot");
    s.wholeRun = true;
    SlidingWindowActivity activity(SmallGrid(), s);
    for (std::size_t a = 0; a < run.size(); ++a)
    {
      activity.AddVolume(run[a], a * s.trS);
    }
    const ActivityMap map = activity.Compute();
    for (int k = 0; k < 3; ++k)
      for (int j = 1; j < 9; ++j)
      {
        EXPECT_GT(map.value.At(4, j, k), 0.0f) << "finger voxel " << j << " " << k;
        EXPECT_LT(map.value.At(8, j, k), 0.0f) << "foot voxel " << j << " " << k;
        EXPECT_LT(map.pvalue.At(4, j, k), 1e-3);
        EXPECT_LT(map.pvalue.At(8, j, k), 1e-3);
      }
  }
}

TEST(SlidingWindowActivity, AWholeRunMapEqualsAWindowAsLongAsTheRun)
{
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    ActivitySettings whole = Settings(method), windowed = Settings(method);
    whole.wholeRun = true;
    windowed.windowS = 1000.0; // longer than the run
    const auto run = SyntheticRun(80, whole.trS, whole.design, 1.0, 0.3, 29);
    SlidingWindowActivity growing(SmallGrid(), whole), sliding(SmallGrid(), windowed);
    for (std::size_t a = 0; a < run.size(); ++a)
    {
      growing.AddVolume(run[a], a * whole.trS);
      sliding.AddVolume(run[a], a * whole.trS);
    }
    EXPECT_EQ(growing.Samples(), 80);
    const ActivityMap a = growing.Compute(), b = sliding.Compute();
    EXPECT_LT(MaxDifference(a.value, b.value), 1e-5);
    EXPECT_LT(MaxDifference(a.pvalue, b.pvalue), 1e-5);
    EXPECT_LT(MaxDifference(b.value, sliding.ComputeReference().value), 1e-5);
    EXPECT_TRUE(growing.TimeCourse(4, 5, 1).empty()); // no volumes kept
    EXPECT_THROW(growing.ComputeReference(), std::logic_error);
  }
}

TEST(SlidingWindowActivity, AConditionWithNoEventInTheWindowLeavesTheOthersMapped)
{
  // "foot" happens only in the first 20 s; the window (60 s) has long left it.
  std::vector<DesignEvent> events{ { 2.0, 2.0, 1 }, { 12.0, 2.0, 1 } };
  for (double t = 30.0; t < 200.0; t += 12.0)
  {
    events.push_back({ t, 2.0, 0 });
  }
  const TaskDesign design = TaskDesign::FromEvents({ "finger", "foot" }, events);
  const auto run = TwoConditionRun(design, 100, 2.0, 8.0, 43);
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    ActivitySettings s = Settings(method);
    s.design = design;
    SlidingWindowActivity activity(SmallGrid(), s);
    for (std::size_t a = 0; a < run.size(); ++a)
    {
      activity.AddVolume(run[a], a * s.trS);
    }
    const ActivityMap fast = activity.Compute(), slow = activity.ComputeReference();
    EXPECT_LT(MaxDifference(fast.value, slow.value), 1e-5);
    EXPECT_GT(fast.value.At(4, 5, 1), 0.0f);
    EXPECT_LT(fast.pvalue.At(4, 5, 1), 1e-3);
  }
}

TEST(SlidingWindowActivity, RefusesADesignTheMethodCannotTake)
{
  const TaskDesign three = TaskDesign::FromEvents({ "a", "b", "c" }, { { 1.0, 2.0, 0 } });
  ActivitySettings s = Settings(ActivityMethod::Cca);
  s.design = three;
  s.temporalDerivatives = true; // 6 temporal columns: more than CCA's 4
  EXPECT_THROW(SlidingWindowActivity(SmallGrid(), s), InputError);
  s.method = ActivityMethod::Glm; // the GLM takes them
  EXPECT_NO_THROW(SlidingWindowActivity(SmallGrid(), s));
  s.contrast = { 1.0, -1.0 }; // two weights for three conditions
  EXPECT_THROW(SlidingWindowActivity(SmallGrid(), s), InputError);
}

TEST(SlidingWindowActivity, TheExactMapOfEveryCcaVariantEqualsTheReference)
{
  for (int variant = 0; variant < 2; ++variant)
  {
    ActivitySettings s = Settings(ActivityMethod::Cca);
    s.restricted = variant != 0;
    s.spatialFilters = variant == 0 ? true : false;
    if (variant == 0)
      s.restricted = false; // unrestricted, five filters; 1: the voxel alone
    const auto run = SyntheticRun(45, s.trS, s.design, 1.0, 0.3, 17);
    SlidingWindowActivity activity(SmallGrid(), s);
    for (std::size_t a = 0; a < run.size(); ++a)
      activity.AddVolume(run[a], a * s.trS);
    const ActivityMap fast = activity.Compute(), slow = activity.ComputeReference();
    EXPECT_LT(MaxDifference(fast.value, slow.value), 1e-5) << "variant " << variant;
    EXPECT_LT(MaxDifference(fast.pvalue, slow.pvalue), 1e-5) << "variant " << variant;
    EXPECT_EQ(fast.boundedVoxels, 0);
  }
}

TEST(SlidingWindowActivity, TheLiveMapIsExactWhereItCanReachTheThreshold)
{
  // A short window (30 volumes: noise rho is high, many voxels near 0.9) on a run with
  // activation.
  ActivitySettings s = Settings(ActivityMethod::Cca);
  const auto run = SyntheticRun(50, s.trS, s.design, 1.2, 0.3, 31);
  SlidingWindowActivity activity(SmallGrid(), s);
  for (std::size_t a = 0; a < run.size(); ++a)
    activity.AddVolume(run[a], a * s.trS);
  const ActivityMap reference = activity.ComputeReference();
  const ActivityMap live = activity.Compute(MapRequest{ true, 0.9 });
  const ActivityMap exact = activity.Compute(MapRequest{ true, 0.0 });
  const ActivityMap none = activity.Compute(MapRequest{ false, std::numeric_limits<double>::infinity() });
  int shown = 0, below = 0, brain = 0;
  for (std::size_t v = 0; v < reference.value.Data().size(); ++v)
  {
    const double r = reference.value.Data()[v], l = live.value.Data()[v];
    brain += activity.Mask()[v];
    ASSERT_NEAR(exact.value.Data()[v], r, 1e-5) << "voxel " << v;
    if (std::abs(r) >= 0.9)
    {
      ++shown;
      ASSERT_NEAR(l, r, 1e-5) << "voxel " << v << ": can be shown, must be exact";
      ASSERT_NEAR(live.pvalue.Data()[v], reference.pvalue.Data()[v], 1e-5);
    }
    else if (l == 0.0f)
    {
      below += r != 0.0; // left at 0: allowed only because the reference is below 0.9
      ASSERT_EQ(live.pvalue.Data()[v], 1.0f);
    }
    else
    {
      ASSERT_NEAR(l, r, 1e-5) << "voxel " << v << ": computed, so exact";
    }
    ASSERT_EQ(none.value.Data()[v], 0.0f);
  }
  RecordProperty("shown", shown);
  RecordProperty("bounded", below);
  EXPECT_GT(shown, 20);
  EXPECT_GT(below, brain / 2); // the bound left most of the brain alone
  EXPECT_EQ(live.boundedVoxels, below);
  EXPECT_EQ(live.exactFrom, 0.9);
  EXPECT_EQ(exact.boundedVoxels, 0);
  EXPECT_EQ(none.boundedVoxels, brain); // bounds only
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
      const auto run = SyntheticRun(40, s.trS, s.design, 0.0, 0.3, 100 + seed);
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

TEST(Significance, TheOffTaskNullFindsTheNoisesEffectiveSamples)
{
  // White noise: Neff near N. AR(0.3) noise: fewer, but more than Bartlett's N (1 - a r) /
  // (1 + a r) for the fundamental (r = cos(2 pi TR / period)): AR(1) noise has less power at
  // 1.5 and 2.5 times the task frequency than at it, the weakness the calibration benchmark
  // measures (why this is not the default). The map's p-values use it, as the reference's.
  for (double ar : { 0.0, 0.3 })
    for (ActivityMethod method : { ActivityMethod::Glm, ActivityMethod::Cca })
    {
      ActivitySettings s = Settings(method);
      s.windowS = 240.0;
      s.noiseModel = ActivitySettings::NoiseModel::OffTaskNull;
      const auto run = SyntheticRun(120, s.trS, s.design, 0.0, ar, 7);
      SlidingWindowActivity activity(SmallGrid(), s);
      for (std::size_t a = 0; a < run.size(); ++a)
        activity.AddVolume(run[a], a * s.trS);
      const ActivityMap map = activity.Compute();
      ASSERT_TRUE(map.offTaskCalibrated);
      const double expected = EffectiveSamples(120, ar, std::cos(2.0 * Pi * 2.0 / 30.0));
      if (ar == 0.0)
      {
        EXPECT_NEAR(map.effectiveSamples / 120.0, 1.0, 0.15) << "Neff " << map.effectiveSamples;
      }
      else
      {
        EXPECT_LT(map.effectiveSamples, 0.9 * 120.0) << "the noise's autocorrelation is seen";
        EXPECT_GT(map.effectiveSamples, expected) << "and under-estimated at the task frequency";
      }
      EXPECT_LT(MaxDifference(map.pvalue, activity.ComputeReference().pvalue), 1e-5);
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
