#include "RestrictedCca.h"

#include "CcaBound.h"
#include "CcaKernels.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace neuroglow
{
namespace
{
using cca::Factor;
using cca::MaxP;
using cca::MaxQ;
using cca::MaxSubsets;
using cca::Subsets;

bool MakeNonNegative(Eigen::Matrix<double, 5, 1>& w)
{
  return cca::MakeNonNegative<double>(w.data());
}

// Top eigenpair of a symmetric m x m matrix (m <= 5) by cyclic Jacobi rotations, accurate
// to rounding; the fallback where the top eigenvalue is (nearly) multiple. `a` is destroyed.
void JacobiTopEigenpair(double a[5][5], int m, double& lambda, double vector[5])
{
  double v[5][5] = {};
  for (int i = 0; i < m; ++i)
  {
    v[i][i] = 1.0;
  }
  for (int sweep = 0; sweep < 50; ++sweep)
  {
    double off = 0.0, diagonal = 0.0;
    for (int i = 0; i < m; ++i)
    {
      diagonal += a[i][i] * a[i][i];
      for (int j = i + 1; j < m; ++j)
      {
        off += a[i][j] * a[i][j];
      }
    }
    if (off <= 1e-26 * diagonal || off == 0.0) // eigenvalue error ~ off^2 / gap: negligible
    {
      break;
    }
    for (int p = 0; p < m; ++p)
    {
      for (int q = p + 1; q < m; ++q)
      {
        if (a[p][q] == 0.0)
        {
          continue;
        }
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < m; ++k)
        {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < m; ++k)
        {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < m; ++k)
        {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  int top = 0;
  for (int i = 1; i < m; ++i)
  {
    if (a[i][i] > a[top][top])
    {
      top = i;
    }
  }
  lambda = a[top][top];
  for (int i = 0; i < m; ++i)
  {
    vector[i] = v[i][top];
  }
}

// The factors of subsets of p filters, built as needed: the prefix chain of the full set
// first (all the unrestricted CCA needs), the others when the restricted search needs them.
struct SubsetLattice
{
  Factor<double> f[MaxSubsets];
  cca::Covariance<double> c;
  int p;
  bool complete = false;

  explicit SubsetLattice(const WhitenedCovariance& covariance)
    : p(covariance.p)
  {
    std::copy(&covariance.cyy[0][0], &covariance.cyy[0][0] + MaxP * MaxP, &this->c.cyy[0][0]);
    std::copy(&covariance.z[0][0], &covariance.z[0][0] + MaxP * MaxQ, &this->c.z[0][0]);
    const unsigned all = (1u << p) - 1;
    for (int m = 0; m < p; ++m)
    {
      cca::Extend(this->c, Subsets.chain[all][m], this->f);
    }
  }

  void Complete()
  {
    if (this->complete)
    {
      return;
    }
    const unsigned all = (1u << p) - 1;
    for (unsigned s = 1; s < all; ++s)
    {
      if ((s & (s + 1)) != 0) // not a prefix of the full set (those are 2^k - 1)
      {
        cca::Extend(this->c, s, this->f);
      }
    }
    this->complete = true;
  }
};

// The top eigenpair by Jacobi rotations where the fast kernel flags it degenerate.
void JacobiSubset(const Factor<double>* f, unsigned s, double& lambda, double wy[MaxP])
{
  const Factor<double>* rows[MaxP];
  const int n = Subsets.size[s];
  for (int m = 0; m < n; ++m)
  {
    rows[m] = &f[Subsets.chain[s][m]];
  }
  double g[MaxQ][MaxQ], a[5][5] = {}, e[5], u[MaxP];
  const int m = cca::Gram(rows, n, g);
  for (int i = 0; i < m; ++i)
  {
    std::copy(g[i], g[i] + m, a[i]);
  }
  JacobiTopEigenpair(a, m, lambda, e);
  for (int i = 0; i < n; ++i)
  {
    u[i] = n == m ? e[i] : rows[i]->k[0] * e[0] + rows[i]->k[1] * e[1] + rows[i]->k[2] * e[2] + rows[i]->k[3] * e[3];
  }
  cca::Weights(rows, s, u, wy);
}

// rho and the weights on subset s; false where s is singular.
bool SolveSubset(const SubsetLattice& lattice, unsigned s, CcaSolution& out)
{
  if (lattice.f[s].singular)
  {
    return false;
  }
  double lambda = 0.0, wy[MaxP];
  if (cca::SolveSubset(lattice.f, s, lambda, wy))
  {
    JacobiSubset(lattice.f, s, lambda, wy);
  }
  out.rho = std::sqrt(std::clamp(lambda, 0.0, 1.0));
  std::copy(wy, wy + MaxP, out.wy.data());
  out.subset = s;
  return true;
}

// An upper bound on rho(s) (cca::TopEigenvalueBound), s non-singular and of size >= 3.
double SubsetBound(const SubsetLattice& lattice, unsigned s)
{
  const Factor<double>* rows[MaxP];
  const int n = Subsets.size[s];
  for (int m = 0; m < n; ++m)
  {
    rows[m] = &lattice.f[Subsets.chain[s][m]];
  }
  double a[MaxQ][MaxQ];
  const int m = cca::Gram(rows, n, a);
  return std::sqrt(cca::TopEigenvalueBound(a, m));
}

// Linearly dependent filters (at the slice edge several coincide): no bound from the full
// set; the answer lies on the non-singular subsets, so solve them all.
CcaSolution SolveEverySubset(SubsetLattice& lattice, int p, bool restricted)
{
  CcaSolution best;
  lattice.Complete();
  for (unsigned s = 1; s + 1 < (1u << p); ++s)
  {
    CcaSolution solved;
    if (!SolveSubset(lattice, s, solved))
    {
      continue;
    }
    const bool admissible = MakeNonNegative(solved.wy);
    if (!admissible && solved.wy.sum() < 0)
    {
      solved.wy = -solved.wy;
    }
    if ((admissible || !restricted) && solved.rho > best.rho)
    {
      best = solved;
    }
  }
  return best;
}

// The restricted optimum where the full set's (`full`) is inadmissible. Singles and pairs
// are cheap and solved first: the best admissible one is the first lower bound. Larger
// subsets are then solved best-first by their upper bound (the smaller of their own
// eigenvalue bound and the smallest rho of a solved superset), until no unsolved one can
// beat the best admissible rho.
CcaSolution SearchSubsets(SubsetLattice& lattice, int p, const CcaSolution& full, unsigned first)
{
  lattice.Complete();
  const unsigned all = (1u << p) - 1;
  CcaSolution best;
  auto consider = [&](unsigned s) {
    CcaSolution solved;
    if (SolveSubset(lattice, s, solved) && MakeNonNegative(solved.wy) && solved.rho > best.rho)
    {
      best = solved;
    }
    return solved.rho;
  };
  double bound[MaxSubsets] = {};
  bool open[MaxSubsets] = {};
  for (unsigned s = 1; s < all; ++s)
  {
    if (Subsets.size[s] <= 2)
    {
      consider(s);
    }
    else if (!lattice.f[s].singular)
    {
      open[s] = true;
      bound[s] = std::min(full.rho, SubsetBound(lattice, s));
    }
  }
  auto solve = [&](unsigned next) {
    open[next] = false;
    const double rho = consider(next);
    for (unsigned s = 1; s < all; ++s)
    {
      if (open[s] && (s & ~next) == 0)
      {
        bound[s] = std::min(bound[s], rho); // rho(subset) <= rho(superset)
      }
    }
  };
  if (first < all && open[first] && bound[first] > best.rho)
  {
    solve(first); // the warm start goes first
  }
  for (;;)
  {
    unsigned next = 0;
    for (unsigned s = 1; s < all; ++s)
    {
      next = open[s] && (next == 0 || bound[s] > bound[next]) ? s : next;
    }
    if (next == 0 || bound[next] <= best.rho)
    {
      return best; // no unsolved subset can beat it
    }
    solve(next);
  }
}
} // namespace

RestrictedCca::RestrictedCca(const Eigen::MatrixXd& cxx)
{
  if (cxx.rows() < 1 || cxx.rows() > MaxBasis || cxx.cols() != cxx.rows())
  {
    return;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cxx);
  if (eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 1e-12 * eig.eigenvalues().maxCoeff())
  {
    this->WhitenX = eig.operatorInverseSqrt();
    this->IsValid = true;
  }
}

WhitenedCovariance RestrictedCca::Whiten(
  const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Eigen::Ref<const Eigen::MatrixXd>& cyx) const
{
  WhitenedCovariance c;
  c.p = static_cast<int>(std::min<Eigen::Index>(cyy.rows(), MaxSignals));
  const Eigen::MatrixXd z = cyx * this->WhitenX; // p x q (Cxx^-1/2 is symmetric)
  for (int a = 0; a < c.p; ++a)
  {
    for (int b = 0; b < c.p; ++b)
    {
      c.cyy[a][b] = cyy(a, b);
    }
    for (int col = 0; col < z.cols(); ++col)
    {
      c.z[a][col] = z(a, col);
    }
  }
  return c;
}

CcaSolution RestrictedCca::Solve(const Eigen::Ref<const Eigen::MatrixXd>& cyy,
  const Eigen::Ref<const Eigen::MatrixXd>& cyx, bool restricted, unsigned firstSubset) const
{
  if (!this->IsValid || cyy.rows() == 0 || cyy.rows() > MaxSignals)
  {
    return {};
  }
  return SolveWhitened(this->Whiten(cyy, cyx), restricted, firstSubset);
}

CcaSolution RestrictedCca::SolveWhitened(const WhitenedCovariance& c, bool restricted, unsigned firstSubset)
{
  const int p = c.p;
  double smallest = std::numeric_limits<double>::infinity(), largest = 1e-300;
  for (int a = 0; a < p; ++a)
  {
    smallest = std::min(smallest, c.cyy[a][a]);
    largest = std::max(largest, c.cyy[a][a]);
  }
  if (p < 1 || p > MaxSignals || !(smallest > RelativeVarianceFloor * largest))
  {
    return {};
  }
  SubsetLattice lattice(c);
  const unsigned all = (1u << p) - 1;
  CcaSolution full;
  if (!SolveSubset(lattice, all, full))
  {
    return SolveEverySubset(lattice, p, restricted);
  }
  const bool admissible = MakeNonNegative(full.wy);
  if (!restricted)
  {
    // Any sign mix is allowed; orient the weights so that they sum to >= 0.
    if (!admissible && full.wy.sum() < 0)
    {
      full.wy = -full.wy;
    }
    return full;
  }
  return admissible ? full : SearchSubsets(lattice, p, full, firstSubset);
}

double RestrictedCca::Bound(
  const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Eigen::Ref<const Eigen::MatrixXd>& cyx) const
{
  if (!this->IsValid || cyy.rows() == 0 || cyy.rows() > MaxSignals)
  {
    return 0.0;
  }
  const WhitenedCovariance c = this->Whiten(cyy, cyx);
  CcaBoundBlock block;
  block.Clear();
  for (int a = 0; a < c.p; ++a)
  {
    for (int b = a; b < c.p; ++b)
    {
      block.cyy[CcaBoundBlock::Packed(a, b, c.p)][0] = c.cyy[a][b];
    }
    for (int col = 0; col < MaxBasis; ++col)
    {
      block.z[a][col][0] = c.z[a][col];
    }
  }
  ComputeCcaBound(block, c.p);
  return block.state[0] == CcaBoundBlock::NoVariance ? 0.0
    : block.state[0] == CcaBoundBlock::Singular      ? std::numeric_limits<double>::infinity()
                                                     : block.bound[0];
}

CcaSolution RestrictedCca::Reference(
  const Eigen::MatrixXd& cxx, const Eigen::MatrixXd& cyy, const Eigen::MatrixXd& cyx, bool restricted)
{
  CcaSolution best;
  const int p = static_cast<int>(cyy.rows());
  const Eigen::MatrixXd cxxInverse = cxx.inverse();
  for (unsigned s = 1; s < (1u << p); ++s)
  {
    std::vector<int> index;
    for (int a = 0; a < p; ++a)
    {
      if (s & (1u << a))
      {
        index.push_back(a);
      }
    }
    const int n = static_cast<int>(index.size());
    Eigen::MatrixXd c(n, n), yx(n, cyx.cols());
    for (int a = 0; a < n; ++a)
    {
      for (int b = 0; b < n; ++b)
      {
        c(a, b) = cyy(index[a], index[b]);
      }
      yx.row(a) = cyx.row(index[a]);
    }
    // Singular (linearly dependent filters): the same rule as the fast path, from the
    // unexplained share of each filter's variance (the squared Cholesky pivots).
    const Eigen::LLT<Eigen::MatrixXd> llt(c);
    if (llt.info() != Eigen::Success ||
      (llt.matrixLLT().diagonal().array().square() <= SingularVariance * c.diagonal().array()).any())
    {
      continue;
    }
    const Eigen::MatrixXd b = yx * cxxInverse * yx.transpose();
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(b, c);
    const double rho = std::sqrt(std::clamp(eig.eigenvalues()(n - 1), 0.0, 1.0));
    Eigen::Matrix<double, 5, 1> w = Eigen::Matrix<double, 5, 1>::Zero();
    for (int a = 0; a < n; ++a)
    {
      w[index[a]] = eig.eigenvectors()(a, n - 1);
    }
    const bool admissible = MakeNonNegative(w);
    if (!admissible && !restricted && w.sum() < 0)
    {
      w = -w;
    }
    if ((admissible || !restricted) && rho > best.rho)
    {
      best.rho = rho;
      best.wy = w;
      best.subset = s;
    }
  }
  return best;
}

} // namespace neuroglow
