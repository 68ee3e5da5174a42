#include "NoiseAutocorrelation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace neuroglow
{

namespace
{
// T_k x: x shifted by k both ways (T_0 x = x).
Eigen::MatrixXd Shifted(const Eigen::MatrixXd& x, int k)
{
  if (k == 0)
  {
    return x;
  }
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(n, x.cols());
  if (k < n)
  {
    y.topRows(n - k) += x.bottomRows(n - k);
    y.bottomRows(n - k) += x.topRows(n - k);
  }
  return y;
}

// The pooled ratios sum_t e_t e_t+k / sum_t e_t^2, k = 0..L, over the residual columns that
// keep more than rounding of their series' variance (their count in `used`).
Eigen::VectorXd PooledRatios(const Eigen::MatrixXd& series, const Eigen::MatrixXd& residuals, int lags, int& used)
{
  Eigen::VectorXd ratios = Eigen::VectorXd::Zero(lags + 1);
  const Eigen::Index n = residuals.rows();
  used = 0;
  for (Eigen::Index v = 0; v < residuals.cols(); ++v)
  {
    const auto e = residuals.col(v);
    const double squares = e.squaredNorm();
    if (!(squares > 1e-20 * series.col(v).squaredNorm()))
    {
      continue;
    }
    for (int k = 0; k <= lags; ++k)
    {
      ratios[k] += e.head(n - k).dot(e.tail(n - k)) / squares;
    }
    ++used;
  }
  return used > 0 ? Eigen::VectorXd(ratios / used) : ratios;
}

// A(k, j) = tr(T_k R T_j R) / (k > 0 ? 2 : 1): the expected lag-k sum of the residuals per
// unit of v_j. With R = I - B B': tr(T_k T_j) - 2 tr(B' T_k T_j B) + tr(B'T_k B B'T_j B).
Eigen::MatrixXd ExpectedLagSums(const Eigen::MatrixXd& basis, int lags)
{
  const Eigen::Index n = basis.rows();
  std::vector<Eigen::MatrixXd> shifted(lags + 1), projected(lags + 1);
  for (int j = 0; j <= lags; ++j)
  {
    shifted[j] = Shifted(basis, j);
    projected[j] = basis.transpose() * shifted[j];
  }
  Eigen::MatrixXd a(lags + 1, lags + 1);
  for (int k = 0; k <= lags; ++k)
  {
    for (int j = 0; j <= lags; ++j)
    {
      const double plain = k != j ? 0.0 : (k == 0 ? static_cast<double>(n) : 2.0 * (n - k));
      const double value =
        plain - 2.0 * shifted[k].cwiseProduct(shifted[j]).sum() + projected[k].cwiseProduct(projected[j]).sum();
      a(k, j) = k > 0 ? 0.5 * value : value;
    }
  }
  return a;
}

constexpr double SpectrumFloor = 0.05; // of the spectrum's mean (v_0 = 1)

// The lowest value of the spectrum v_0 + 2 sum v_k cos(wk) over w in [0, pi].
double LowestSpectrum(const Eigen::VectorXd& v)
{
  const int lags = static_cast<int>(v.size()) - 1, points = 64 * (lags + 1);
  constexpr double Pi = 3.14159265358979323846;
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= points; ++i)
  {
    double s = v[0];
    for (int k = 1; k <= lags; ++k)
    {
      s += 2.0 * v[k] * std::cos(Pi * i / points * k);
    }
    lowest = std::min(lowest, s);
  }
  return lowest;
}

// Shrinks v_1.. toward 0 just enough that the spectrum stays at or above SpectrumFloor at
// every frequency: a Toeplitz V with a spectrum that dips below zero is not a covariance.
Eigen::VectorXd KeepSpectrumPositive(Eigen::VectorXd v)
{
  const double lowest = LowestSpectrum(v);
  if (lowest < SpectrumFloor)
  {
    v.tail(v.size() - 1) *= (1.0 - SpectrumFloor) / (1.0 - lowest);
  }
  return v;
}

// v to lag l from the observed ratios: ratio_k = sum_j v_j A(k, j) / sum_j v_j A(0, j),
// k = 1..l, with v_0 = 1, is linear in v. Nothing when the equations are ill-conditioned
// (reciprocal condition below 1e-3) or the solution is not finite.
std::optional<Eigen::VectorXd> SolveLags(const Eigen::MatrixXd& a, const Eigen::VectorXd& observed, int l)
{
  Eigen::MatrixXd m(l, l);
  Eigen::VectorXd rhs(l);
  for (int k = 1; k <= l; ++k)
  {
    for (int j = 1; j <= l; ++j)
    {
      m(k - 1, j - 1) = a(k, j) - observed[k] * a(0, j);
    }
    rhs[k - 1] = -(a(k, 0) - observed[k] * a(0, 0));
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> solve(m);
  if (!solve.isInvertible() || solve.rcond() < 1e-3)
  {
    return std::nullopt;
  }
  Eigen::VectorXd v(l + 1);
  v[0] = 1.0;
  v.tail(l) = solve.solve(rhs);
  return v.allFinite() ? std::optional<Eigen::VectorXd>(v) : std::nullopt;
}
} // namespace

Eigen::MatrixXd ColumnBasis(const Eigen::MatrixXd& m)
{
  if (m.cols() == 0)
  {
    return Eigen::MatrixXd(m.rows(), 0);
  }
  // Columns scaled to unit length first, so that the rank does not depend on their units
  // (seconds for the drift, radians for rotations).
  Eigen::MatrixXd scaled = m;
  for (Eigen::Index c = 0; c < m.cols(); ++c)
  {
    const double norm = m.col(c).norm();
    scaled.col(c) = norm > 0.0 ? Eigen::VectorXd(m.col(c) / norm) : Eigen::VectorXd::Zero(m.rows());
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  qr.setThreshold(1e-9);
  const Eigen::Index rank = qr.rank();
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(m.rows(), rank);
  return q;
}

NoiseAutocorrelation NoiseAutocorrelation::FromResiduals(
  const Eigen::MatrixXd& series, const Eigen::MatrixXd& design, int maxLag)
{
  const Eigen::MatrixXd basis = ColumnBasis(design);
  const int n = static_cast<int>(series.rows()), residualDof = n - static_cast<int>(basis.cols());
  const int lags = std::min(maxLag, (residualDof - 1) / 2);
  if (lags < 1 || series.cols() == 0)
  {
    return NoiseAutocorrelation();
  }
  const Eigen::MatrixXd residuals = series - basis * (basis.transpose() * series);
  int used = 0;
  const Eigen::VectorXd observed = PooledRatios(series, residuals, lags, used);
  if (used == 0)
  {
    return NoiseAutocorrelation();
  }
  // With many regressors the equations for the highest lags are nearly singular (the
  // projection leaves little of them to see): measured on a 100-volume whole run with 14
  // columns (drift, task, motion), lag 25 gave rcond 2e-5 and a nonsense v whose spectrum had
  // to be shrunk to white. So the largest lag whose equations are well conditioned and whose
  // spectrum is a covariance's is taken; only lag 1 is ever shrunk.
  const Eigen::MatrixXd a = ExpectedLagSums(basis, lags);
  for (int l = lags; l >= 1; l -= std::max(1, l / 4))
  {
    std::optional<Eigen::VectorXd> v = SolveLags(a, observed, l);
    if (v && (l == 1 || LowestSpectrum(*v) >= SpectrumFloor))
    {
      return NoiseAutocorrelation(KeepSpectrumPositive(*v));
    }
  }
  return NoiseAutocorrelation();
}

Eigen::MatrixXd NoiseAutocorrelation::Apply(const Eigen::MatrixXd& x) const
{
  Eigen::MatrixXd y = this->V[0] * x;
  for (int k = 1; k <= this->MaxLag(); ++k)
  {
    y += this->V[k] * Shifted(x, k);
  }
  return y;
}

double NoiseAutocorrelation::ResidualTrace(const Eigen::MatrixXd& basis) const
{
  return basis.rows() * this->V[0] - basis.cwiseProduct(this->Apply(basis)).sum();
}

double NoiseAutocorrelation::ResidualTraceOfSquare(const Eigen::MatrixXd& basis) const
{
  // tr(V V) - 2 tr(B'V V B) + tr((B'V B)^2); tr(V V) = n v_0^2 + 2 sum_k (n - k) v_k^2.
  const Eigen::Index n = basis.rows();
  double plain = n * this->V[0] * this->V[0];
  for (int k = 1; k <= this->MaxLag() && k < n; ++k)
  {
    plain += 2.0 * (n - k) * this->V[k] * this->V[k];
  }
  const Eigen::MatrixXd vb = this->Apply(basis);
  const Eigen::MatrixXd bvb = basis.transpose() * vb;
  return plain - 2.0 * vb.squaredNorm() + bvb.squaredNorm();
}

double NoiseAutocorrelation::VarianceInflation(const Eigen::MatrixXd& x) const
{
  const Eigen::MatrixXd basis = ColumnBasis(x);
  if (basis.cols() == 0)
  {
    return 1.0;
  }
  return basis.cwiseProduct(this->Apply(basis)).sum() / static_cast<double>(basis.cols());
}

} // namespace neuroglow
