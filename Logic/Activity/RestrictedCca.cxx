#include "RestrictedCca.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace neuroglow
{
namespace
{
constexpr double RelativeVarianceFloor = 1e-10; // below this a signal has no variance
constexpr double SingularVariance = 1e-10;      // share of a filter's variance left unexplained

int Bits(unsigned s)
{
  int n = 0;
  for (; s; s &= s - 1)
  {
    ++n;
  }
  return n;
}

// Weights of one sign (zeros allowed); flips them to the non-negative side. Tiny negative
// values from rounding count as zero.
bool MakeNonNegative(Eigen::Matrix<double, 5, 1>& w)
{
  const double scale = w.cwiseAbs().maxCoeff();
  if (scale == 0.0)
  {
    return false;
  }
  const double tolerance = 1e-9 * scale;
  const bool allPositive = (w.array() >= -tolerance).all();
  const bool allNegative = (w.array() <= tolerance).all();
  if (!allPositive && allNegative)
  {
    w = -w;
  }
  return allPositive || allNegative;
}
} // namespace

RestrictedCca::RestrictedCca(const Eigen::MatrixXd& cxx)
{
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cxx);
  if (eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 1e-12 * eig.eigenvalues().maxCoeff())
  {
    this->WhitenX = eig.operatorInverseSqrt();
    this->Valid = true;
  }
}

namespace
{
// Small dense kernels on plain arrays (n <= 5): Eigen's general solvers cost more in set-up
// than in arithmetic at this size, and this loop runs for every voxel and subset.

// Top eigenpair of a symmetric m x m matrix (m <= 5) by cyclic Jacobi rotations, accurate
// to rounding. `a` is destroyed.
void TopEigenpair(double a[5][5], int m, double& lambda, double vector[5])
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
} // namespace

bool RestrictedCca::SolveSubset(const Eigen::Ref<const Eigen::MatrixXd>& cyy, const Whitened& z,
  unsigned subset, CcaSolution& out) const
{
  // z = Cxx^-1/2 Cxy (q x p). Work on the subset's principal submatrix.
  const int p = static_cast<int>(cyy.rows()), q = static_cast<int>(z.rows());
  int index[5];
  int n = 0;
  for (int a = 0; a < p; ++a)
  {
    if (subset & (1u << a))
    {
      index[n++] = a;
    }
  }
  // Cholesky Cyy_S = L L'.
  double l[5][5] = {};
  for (int i = 0; i < n; ++i)
  {
    for (int j = 0; j <= i; ++j)
    {
      double sum = cyy(index[i], index[j]);
      for (int k = 0; k < j; ++k)
      {
        sum -= l[i][k] * l[j][k];
      }
      if (i == j)
      {
        if (!(sum > SingularVariance * cyy(index[i], index[i])))
        {
          // The filter adds (almost) no variance beyond the others: linearly dependent.
          // From float data an exact dependence leaves ~1e-14 relative variance.
          return false;
        }
        l[i][i] = std::sqrt(sum);
      }
      else
      {
        l[i][j] = sum / l[j][j];
      }
    }
  }
  // K = L^-1 Z_S' (n x q), by forward substitution per column.
  double k[5][5];
  for (int c = 0; c < q; ++c)
  {
    for (int i = 0; i < n; ++i)
    {
      double sum = z(c, index[i]);
      for (int j = 0; j < i; ++j)
      {
        sum -= l[i][j] * k[j][c];
      }
      k[i][c] = sum / l[i][i];
    }
  }
  // rho^2 = top eigenvalue of K K' (n x n) or, the same, of K' K (q x q): take the smaller.
  double a[5][5] = {}, e[5] = {}, lambda = 0.0;
  const bool rows = n <= q;
  const int m = rows ? n : q;
  for (int i = 0; i < m; ++i)
  {
    for (int j = 0; j < m; ++j)
    {
      double sum = 0.0;
      if (rows)
      {
        for (int c = 0; c < q; ++c)
        {
          sum += k[i][c] * k[j][c];
        }
      }
      else
      {
        for (int r = 0; r < n; ++r)
        {
          sum += k[r][i] * k[r][j];
        }
      }
      a[i][j] = sum;
    }
  }
  TopEigenpair(a, m, lambda, e);
  double u[5];
  for (int i = 0; i < n; ++i)
  {
    if (rows)
    {
      u[i] = e[i];
    }
    else
    {
      u[i] = 0.0;
      for (int c = 0; c < q; ++c)
      {
        u[i] += k[i][c] * e[c];
      }
    }
  }
  // wy = L^-T u, by back substitution.
  double w[5];
  for (int i = n - 1; i >= 0; --i)
  {
    double sum = u[i];
    for (int j = i + 1; j < n; ++j)
    {
      sum -= l[j][i] * w[j];
    }
    w[i] = sum / l[i][i];
  }
  out.rho = std::sqrt(std::clamp(lambda, 0.0, 1.0));
  out.wy.setZero();
  for (int i = 0; i < n; ++i)
  {
    out.wy[index[i]] = w[i];
  }
  out.subset = subset;
  return true;
}

CcaSolution RestrictedCca::Solve(const Eigen::Ref<const Eigen::MatrixXd>& cyy,
  const Eigen::Ref<const Eigen::MatrixXd>& cyx, bool restricted) const
{
  CcaSolution best;
  const int p = static_cast<int>(cyy.rows());
  if (!this->Valid || p == 0 || !(cyy.diagonal().minCoeff() > RelativeVarianceFloor * std::max(cyy.diagonal().maxCoeff(), 1e-300)))
  {
    return best;
  }
  const Whitened z = this->WhitenX * cyx.transpose(); // q x p
  const unsigned full = (1u << p) - 1;
  CcaSolution candidate;
  if (!this->SolveSubset(cyy, z, full, candidate))
  {
    // Linearly dependent filters (at the slice edge several coincide): no bound from the
    // full set; the answer lies on the non-singular subsets, so solve them all.
    for (unsigned s = 1; s < full; ++s)
    {
      CcaSolution solved;
      if (!this->SolveSubset(cyy, z, s, solved))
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
  if (!restricted)
  {
    // Any sign mix is allowed; orient the weights so that they sum to >= 0.
    if (!MakeNonNegative(candidate.wy) && candidate.wy.sum() < 0)
    {
      candidate.wy = -candidate.wy;
    }
    return candidate;
  }
  if (MakeNonNegative(candidate.wy))
  {
    return candidate; // the unrestricted optimum is admissible
  }
  // Single filters are always admissible: they give the first lower bound.
  for (int a = 0; a < p; ++a)
  {
    CcaSolution single;
    if (this->SolveSubset(cyy, z, 1u << a, single) && single.rho > best.rho)
    {
      MakeNonNegative(single.wy);
      best = single;
    }
  }
  // Best-first over subsets of decreasing size: expand an inadmissible subset only while
  // its rho (an upper bound for its subsets) beats the best admissible one.
  bool queued[32] = {};
  double bound[32] = {};
  bound[full] = candidate.rho;
  queued[full] = true;
  for (int size = p; size >= 2; --size)
  {
    for (unsigned s = 1; s <= full; ++s)
    {
      if (!queued[s] || Bits(s) != size || bound[s] <= best.rho)
      {
        continue;
      }
      CcaSolution solved;
      if (size < p)
      {
        if (!this->SolveSubset(cyy, z, s, solved))
        {
          continue;
        }
      }
      else
      {
        solved = candidate;
      }
      if (solved.rho <= best.rho)
      {
        continue;
      }
      if (MakeNonNegative(solved.wy))
      {
        best = solved;
        continue;
      }
      for (int a = 0; a < p; ++a)
      {
        const unsigned child = s & ~(1u << a);
        if ((s & (1u << a)) && Bits(child) >= 2)
        {
          queued[child] = true;
          bound[child] = std::max(bound[child], solved.rho);
        }
      }
    }
  }
  return best;
}

CcaSolution RestrictedCca::Reference(const Eigen::MatrixXd& cxx, const Eigen::MatrixXd& cyy,
  const Eigen::MatrixXd& cyx, bool restricted)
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
