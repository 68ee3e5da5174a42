#pragma once
// The noise's autocorrelation in a window of volumes, and what it does to a statistic's
// variance.
//
// Why not the AR(1) of Bartlett's formula alone: an fMRI window's noise is not AR(1) (the
// real resting runs have a lag-1 autocorrelation near 0 and yet more power at a 40 s block
// period than white noise; AR(2) and 1/f noise fall across the task band), and residuals are
// not the noise: a least-squares fit on smooth regressors (drift, the six realignment
// parameters) takes away the noise's slow part, so the residuals' autocorrelation is biased
// low, the more the more regressors are fitted.
//
// So the autocorrelation is a Toeplitz V = sum_k v_k T_k to lag L (T_0 = I; T_k has ones at
// |i - j| = k), estimated from the residuals e = R y of a fit (R = I - B B', B an orthonormal
// basis of the fit's columns), pooled over many voxels, with the projection's bias removed
// as Worsley et al. (2002) do for AR(p): the expected lagged sums are linear in v,
//   E[sum_t e_t e_t+k] = sum_j v_j tr(T_k R T_j R) / (k > 0 ? 2 : 1),
// and v (v_0 = 1) solves the L equations that equate their ratios to the pooled observed
// ones. V is then used with the exact variances of least squares under it (the "sandwich"):
// a correlation of the residual noise with a fixed regressor x in the residual space has
// variance x'Vx / (x'x tr(R V)), a t statistic's residual variance has expectation
// sigma^2 tr(R V) and Satterthwaite's degrees of freedom tr(R V)^2 / tr(R V R V).
//
// One V for all voxels (a pooled estimate): voxels whose noise is redder than the pool's are
// still under-corrected (measured in Testing/Benchmarks/calibration).

#include <Eigen/Dense>

namespace neuroglow
{

class NoiseAutocorrelation
{
public:
  /// White noise: V = I.
  NoiseAutocorrelation() = default;

  /// From the columns of `series` (n samples x m voxels, oldest first) after least squares on
  /// the columns of `design` (n x d, any rank), to lag `maxLag` (clamped to what the
  /// residuals' degrees of freedom allow). Voxels with no residual variance are left out;
  /// with none left, or a shrunk spectrum that cannot be made positive, white noise.
  static NoiseAutocorrelation FromResiduals(const Eigen::MatrixXd& series, const Eigen::MatrixXd& design, int maxLag);

  /// v_0 = 1, v_1 ... v_L.
  const Eigen::VectorXd& Lags() const { return this->V; }
  int MaxLag() const { return static_cast<int>(this->V.size()) - 1; }

  /// V x for the columns of x (any number of rows: V is the same band of v at every length).
  Eigen::MatrixXd Apply(const Eigen::MatrixXd& x) const;
  /// tr(R V) for R = I - B B' (B: n x r with orthonormal columns; r = 0 for R = I).
  double ResidualTrace(const Eigen::MatrixXd& basis) const;
  /// tr(R V R V) for the same R.
  double ResidualTraceOfSquare(const Eigen::MatrixXd& basis) const;
  /// The mean of x'Vx / x'x over an orthonormal basis of the columns of x: how much the
  /// noise's autocorrelation inflates a correlation's variance with them (1: white).
  double VarianceInflation(const Eigen::MatrixXd& x) const;

private:
  explicit NoiseAutocorrelation(Eigen::VectorXd lags)
    : V(std::move(lags))
  {
  }
  Eigen::VectorXd V = Eigen::VectorXd::Ones(1);
};

/// An orthonormal basis of the column space of m (rank-revealing QR; n x rank).
Eigen::MatrixXd ColumnBasis(const Eigen::MatrixXd& m);

} // namespace neuroglow
