#include "NoiseAutocorrelation.h"

#include "Significance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace neuroglow;

namespace
{
// The dense n x n Toeplitz matrix of the lags v (v_k at |i - j| = k).
Eigen::MatrixXd DenseToeplitz(const Eigen::VectorXd& v, int n)
{
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (std::abs(i - j) < v.size())
        m(i, j) = v[std::abs(i - j)];
  return m;
}

// m series of n samples of AR(2) noise x_t = phi1 x_t-1 + phi2 x_t-2 + e_t (after a burn-in).
Eigen::MatrixXd Ar2Noise(int n, int m, double phi1, double phi2, std::mt19937& rng)
{
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd y(n, m);
  for (int v = 0; v < m; ++v)
  {
    double x1 = 0.0, x2 = 0.0;
    for (int t = -100; t < n; ++t)
    {
      const double x = phi1 * x1 + phi2 * x2 + gauss(rng);
      x2 = x1;
      x1 = x;
      if (t >= 0)
        y(t, v) = x;
    }
  }
  return y;
}

// [1, t, six random walks (slow, like head motion), sin and cos of a 20-sample period].
Eigen::MatrixXd SmoothDesign(int n, std::mt19937& rng)
{
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::MatrixXd d(n, 10);
  for (int t = 0; t < n; ++t)
  {
    d(t, 0) = 1.0;
    d(t, 1) = t;
    d(t, 8) = std::sin(2.0 * 3.14159265358979 * t / 20.0);
    d(t, 9) = std::cos(2.0 * 3.14159265358979 * t / 20.0);
  }
  for (int c = 2; c < 8; ++c)
  {
    double walk = 0.0;
    for (int t = 0; t < n; ++t)
      d(t, c) = walk += gauss(rng);
  }
  return d;
}
} // namespace

TEST(NoiseAutocorrelation, TracesAndProductsEqualTheDenseMatrices)
{
  // The banded products against the n x n matrices written out: V x, tr(R V), tr(R V R V)
  // with R = I - B B', and the variance inflation x'Vx / x'x of one column.
  std::mt19937 rng(3);
  const int n = 37;
  const Eigen::MatrixXd design = SmoothDesign(n, rng);
  const Eigen::MatrixXd b = ColumnBasis(design);
  ASSERT_EQ(b.cols(), 10);
  EXPECT_LT((b.transpose() * b - Eigen::MatrixXd::Identity(10, 10)).norm(), 1e-12);
  Eigen::MatrixXd series = Ar2Noise(n, 5000, 0.4, 0.2, rng);
  const NoiseAutocorrelation noise = NoiseAutocorrelation::FromResiduals(series, design, 8);
  ASSERT_EQ(noise.MaxLag(), 8);
  const Eigen::MatrixXd v = DenseToeplitz(noise.Lags(), n);
  const Eigen::MatrixXd r = Eigen::MatrixXd::Identity(n, n) - b * b.transpose();
  EXPECT_LT((noise.Apply(design) - v * design).norm(), 1e-9 * (v * design).norm());
  EXPECT_NEAR(noise.ResidualTrace(b), (r * v).trace(), 1e-9 * n);
  EXPECT_NEAR(noise.ResidualTraceOfSquare(b), (r * v * r * v).trace(), 1e-9 * n);
  EXPECT_NEAR(noise.ResidualTrace(Eigen::MatrixXd(n, 0)), n, 1e-12);
  const Eigen::VectorXd x = design.col(8);
  EXPECT_NEAR(noise.VarianceInflation(x), x.dot(v * x) / x.squaredNorm(), 1e-12);
}

TEST(NoiseAutocorrelation, RecoversAr2NoiseBehindTheResidualsOfASmoothFit)
{
  // AR(2) 0.4 / 0.2: autocorrelation 0.5, 0.4, 0.28 at lags 1-3. Residuals of 40 samples
  // after a fit on 10 smooth columns have a lag-1 autocorrelation far below 0.5 (what an
  // uncorrected estimate reports, and why the fit's bias must be removed).
  std::mt19937 rng(11);
  const int n = 40;
  const Eigen::MatrixXd design = SmoothDesign(n, rng);
  const Eigen::MatrixXd series = Ar2Noise(n, 4000, 0.4, 0.2, rng);
  const NoiseAutocorrelation noise = NoiseAutocorrelation::FromResiduals(series, design, 10);
  EXPECT_NEAR(noise.Lags()[1], 0.5, 0.05);
  EXPECT_NEAR(noise.Lags()[2], 0.4, 0.06);
  EXPECT_NEAR(noise.Lags()[3], 0.28, 0.07);
  const Eigen::MatrixXd b = ColumnBasis(design);
  const Eigen::MatrixXd e = series - b * (b.transpose() * series);
  double naive = 0.0;
  for (int v = 0; v < e.cols(); ++v)
    naive += e.col(v).head(n - 1).dot(e.col(v).tail(n - 1)) / e.col(v).squaredNorm() / e.cols();
  EXPECT_LT(naive, 0.3) << "the uncorrected residuals' lag-1 autocorrelation";
}

TEST(NoiseAutocorrelation, WhiteNoiseStaysWhiteAndDegenerateInputGivesWhite)
{
  std::mt19937 rng(5);
  const Eigen::MatrixXd design = SmoothDesign(60, rng);
  const NoiseAutocorrelation white = NoiseAutocorrelation::FromResiduals(Ar2Noise(60, 4000, 0.0, 0.0, rng), design, 12);
  EXPECT_LT(white.Lags().tail(white.MaxLag()).cwiseAbs().maxCoeff(), 0.03);
  // No residual variance (the series are the design's columns), or nothing to fit from.
  EXPECT_EQ(NoiseAutocorrelation::FromResiduals(design, design, 8).MaxLag(), 0);
  EXPECT_EQ(NoiseAutocorrelation::FromResiduals(Eigen::MatrixXd(8, 3).setRandom(), design.topRows(8), 8).MaxLag(), 0);
}

TEST(NoiseAutocorrelation, TheCorrectedGlmTHasUnitVarianceUnderRedNoiseAndMotionRegressors)
{
  // A block regressor against AR(2) noise with the 10 smooth columns as nuisance: the
  // least-squares t's variance is far from 1, the t scaled by the sandwich is within 12% of
  // its Student t's (Satterthwaite dof), and so is the share of |t| past the 5% point.
  std::mt19937 rng(21);
  const int n = 60;
  const Eigen::MatrixXd nuisance = SmoothDesign(n, rng).leftCols(8);
  Eigen::MatrixXd design(n, 9);
  design << nuisance, Eigen::VectorXd::NullaryExpr(n, [](Eigen::Index t) { return (t / 10) % 2 ? 1.0 : 0.0; });
  const Eigen::MatrixXd series = Ar2Noise(n, 6000, 0.5, 0.2, rng);
  const NoiseAutocorrelation noise = NoiseAutocorrelation::FromResiduals(series, design, 15);
  const Eigen::MatrixXd basis = ColumnBasis(design);
  const Eigen::MatrixXd pinv = design.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::VectorXd w = pinv.row(8).transpose(); // the block's estimate is w'y
  const double trace = noise.ResidualTrace(basis), dof = trace * trace / noise.ResidualTraceOfSquare(basis);
  const double scale = std::sqrt(w.squaredNorm() * trace / ((n - 9) * w.dot(noise.Apply(w).col(0))));
  double plain = 0.0, corrected = 0.0;
  int past = 0;
  for (int v = 0; v < series.cols(); ++v)
  {
    const Eigen::VectorXd y = series.col(v);
    const Eigen::VectorXd e = y - basis * (basis.transpose() * y);
    const double t = w.dot(y) / std::sqrt(e.squaredNorm() / (n - 9) * w.squaredNorm());
    plain += t * t / series.cols();
    corrected += t * t * scale * scale / series.cols();
    past += TPValue(t * scale, dof) < 0.05;
  }
  const double expected = dof / (dof - 2.0);
  EXPECT_GT(plain / expected, 1.5) << "least squares alone under-states the variance";
  EXPECT_NEAR(corrected / expected, 1.0, 0.12);
  EXPECT_NEAR(past / static_cast<double>(series.cols()), 0.05, 0.012);
}
