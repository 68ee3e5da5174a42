#pragma once
// The canonical correlation between a voxel's spatial signals y (p <= 5) and the temporal
// basis x (q = 4), from their covariances, with Friman's restriction: the spatial weights
// wy must all have one sign (a sum of low-pass filters stays low-pass). Where the
// unrestricted optimum has mixed signs, the best admissible solution is on a subset of the
// filters; subsets are searched best-first with the bound rho(subset) <= rho(superset), so
// only subsets that could beat the best admissible one found so far are solved.
//
// Fast path: the temporal side is whitened once for all voxels (Cxx^-1/2 is shared); per
// subset S, with Cyy_S = L L', rho^2 is the top eigenvalue of K K' (or K' K) with
// K = L^-1 Cyx_S Cxx^-1/2, a problem of size min(|S|, 4).

#include <Eigen/Core>

namespace neuroglow
{

struct CcaSolution
{
  double rho = 0.0;                              // canonical correlation, 0..1
  Eigen::Matrix<double, 5, 1> wy = Eigen::Matrix<double, 5, 1>::Zero(); // spatial weights
  unsigned subset = 0;                           // bit a set: filter a used
};

class RestrictedCca
{
public:
  /// `cxx`: the shared (detrended) covariance of the temporal basis (q x q).
  explicit RestrictedCca(const Eigen::MatrixXd& cxx);

  /// `cyy` (p x p), `cyx` (p x q). `restricted` false: the plain (unrestricted) CCA.
  /// A singular cyy (zero variance) gives rho = 0.
  CcaSolution Solve(const Eigen::Ref<const Eigen::MatrixXd>& cyy,
    const Eigen::Ref<const Eigen::MatrixXd>& cyx, bool restricted) const;

  /// The slow, obviously-correct reference: every non-empty, non-singular subset solved as a
  /// generalized eigenproblem Cyx Cxx^-1 Cxy w = rho^2 Cyy w with Eigen's general solvers;
  /// the best (admissible, if restricted) one wins. Unrestricted, that is the full set when
  /// it is non-singular (rho only grows with more filters), else a basis of its span.
  static CcaSolution Reference(const Eigen::MatrixXd& cxx, const Eigen::MatrixXd& cyy,
    const Eigen::MatrixXd& cyx, bool restricted);

private:
  Eigen::MatrixXd WhitenX; // Cxx^-1/2 (q x q)
  bool Valid = false;

  using Whitened = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 5>;
  bool SolveSubset(const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Whitened& z, unsigned subset,
    CcaSolution& out) const;
};

} // namespace neuroglow
