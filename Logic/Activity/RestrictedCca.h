#pragma once
// The canonical correlation between a voxel's spatial signals y (p <= 5) and the temporal
// basis x (q <= 4), from their covariances, with Friman's restriction: the spatial weights
// wy must all have one sign (a sum of low-pass filters stays low-pass). Where the
// unrestricted optimum has mixed signs, the best admissible solution is on a subset of the
// filters (the maximum of a Rayleigh quotient over a cone lies on a face of the cone when
// the top eigenvector is outside it); subsets are searched best-first with the bound
// rho(subset) <= rho(superset), so only subsets that could beat the best admissible one
// found so far are solved.
//
// Fast path: the temporal side is whitened once for all voxels (Cxx^-1/2 is shared). For a
// subset S with Cyy_S = L L', rho^2 is the top eigenvalue of G = K K' with
// K = L^-1 Cyx_S Cxx^-1/2. The factors of the subsets are built along the prefix tree (a
// subset extends its prefix by one row of L, K and G); the top eigenpair is closed-form for
// sizes 1 and 2 and, for 3 and 4, Newton on the characteristic polynomial from an upper
// bound (monotone: every root is real) with the eigenvector from the adjugate of
// G - rho^2 I (Jacobi rotations where the top eigenvalue is (nearly) multiple). The
// kernels (CcaKernels.h) are shared with CcaBlockSolver, which solves the voxels of a map
// block in SIMD lanes. Every subset of three or more filters is pruned by its own bound
// (sum of lambda^4)^(1/4) as well as by the rho of its solved supersets: on the benchmark
// slab's noise voxels 12 of the 16 are then solved (near the 11 whose rho beats the answer).
//
// Bound: rho <= (sum of the fourth powers of the canonical correlations)^(1/8)
// = ||A^2||_F^(1/4), A = K' K over all filters (4 x 4), no eigen-solve (CcaBound.h). It
// holds for the restricted and the unrestricted rho alike.

#include <Eigen/Core>

namespace neuroglow
{

struct CcaSolution
{
  double rho = 0.0;                                                     // canonical correlation, 0..1
  Eigen::Matrix<double, 5, 1> wy = Eigen::Matrix<double, 5, 1>::Zero(); // spatial weights
  unsigned subset = 0;                                                  // bit a set: filter a used
};

/// One voxel's covariances with the temporal side whitened: what the fast solver works on.
struct WhitenedCovariance
{
  int p = 0;             // spatial signals, 1..5
  double cyy[5][5] = {}; // Cyy (p x p, both triangles)
  double z[5][4] = {};   // Cyx Cxx^-1/2 (p x q); columns past q are 0
};

class RestrictedCca
{
public:
  static constexpr int MaxSignals = 5;
  static constexpr int MaxBasis = 4;

  /// `cxx`: the shared (detrended) covariance of the temporal basis (q x q, q <= 4).
  explicit RestrictedCca(const Eigen::MatrixXd& cxx);

  /// False when cxx is singular: every rho is then 0.
  bool Valid() const { return this->IsValid; }
  /// Cxx^-1/2 (q x q).
  const Eigen::MatrixXd& Whitening() const { return this->WhitenX; }

  /// `cyy` (p x p), `cyx` (p x q). `restricted` false: the plain (unrestricted) CCA.
  /// A singular cyy (zero variance) gives rho = 0. `firstSubset` (a warm start, e.g. the
  /// previous window's best subset): solved first, so that its rho prunes the search; the
  /// answer does not depend on it. (Measured on the benchmark slab with the previous
  /// window's subsets: no gain, 9.06 against 9.11 us per voxel; the per-subset bounds find
  /// a near-optimal lower bound as early. The map does not use it.)
  CcaSolution Solve(const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Eigen::Ref<const Eigen::MatrixXd>& cyx,
    bool restricted, unsigned firstSubset = 0) const;

  /// The same from whitened covariances (the map's inner loop).
  static CcaSolution SolveWhitened(const WhitenedCovariance& c, bool restricted, unsigned firstSubset = 0);

  /// The whitened covariances of (cyy, cyx).
  WhitenedCovariance Whiten(
    const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Eigen::Ref<const Eigen::MatrixXd>& cyx) const;

  /// An upper bound on rho, restricted or not, without an eigen-solve (the map's bound,
  /// through the same kernel); +infinity where the full filter set is singular (no bound:
  /// the map solves such voxels exactly), 0 where Solve gives 0 for lack of variance.
  double Bound(const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Eigen::Ref<const Eigen::MatrixXd>& cyx) const;

  /// The slow, obviously-correct reference: every non-empty, non-singular subset solved as a
  /// generalized eigenproblem Cyx Cxx^-1 Cxy w = rho^2 Cyy w with Eigen's general solvers;
  /// the best (admissible, if restricted) one wins. Unrestricted, that is the full set when
  /// it is non-singular (rho only grows with more filters), else a basis of its span.
  static CcaSolution Reference(
    const Eigen::MatrixXd& cxx, const Eigen::MatrixXd& cyy, const Eigen::MatrixXd& cyx, bool restricted);

  /// Shared thresholds of the fast path, the bound and the reference.
  static constexpr double RelativeVarianceFloor = 1e-10; // below this a signal has no variance
  static constexpr double SingularVariance = 1e-10;      // share of a filter's variance left unexplained

private:
  Eigen::MatrixXd WhitenX; // Cxx^-1/2 (q x q)
  bool IsValid = false;
};

} // namespace neuroglow
