#pragma once
// The small kernels of the fast CCA (internal to Logic/Activity), written once for a lane
// type T: `double` (one voxel: RestrictedCca's pruned search) or `V4` (four voxels in a GCC
// vector: CcaBlockSolver's exhaustive search across voxels). Branches that depend on the
// data are selects (`mask ? a : b` works for both), so both instantiations compute the same
// thing; a lane whose top eigenvalue is (nearly) multiple is flagged `degenerate` and
// solved by Jacobi rotations (RestrictedCca) instead.
//
// Subsets of the p <= 5 filters are bit masks; a subset extends its prefix (the subset
// without its last filter) by one row of the Cholesky factor L of Cyy_S, of
// K = L^-1 Cyx_S Cxx^-1/2 and of G = K K' (rho^2 = the top eigenvalue of G).

#include "RestrictedCca.h"

#include <cmath>
#include <cstring>

#define NEUROGLOW_KERNEL __attribute__((always_inline)) inline

namespace neuroglow
{
namespace cca
{
constexpr int MaxP = RestrictedCca::MaxSignals;
constexpr int MaxQ = RestrictedCca::MaxBasis;
constexpr unsigned MaxSubsets = 1u << MaxP;

typedef double V4 __attribute__((vector_size(32)));
template <class T>
using MaskOf = decltype(T{} > T{}); // bool for double, a vector of 64-bit integers for V4

NEUROGLOW_KERNEL bool Any(bool m)
{
  return m;
}
NEUROGLOW_KERNEL bool Any(MaskOf<V4> m)
{
  return (m[0] | m[1] | m[2] | m[3]) != 0;
}
NEUROGLOW_KERNEL bool Not(bool m)
{
  return !m;
}
NEUROGLOW_KERNEL MaskOf<V4> Not(MaskOf<V4> m)
{
  return ~m;
}
template <class T>
NEUROGLOW_KERNEL T Splat(double x)
{
  return T{} + x;
}
NEUROGLOW_KERNEL double Sqrt(double x)
{
  return std::sqrt(x);
}
NEUROGLOW_KERNEL V4 Sqrt(V4 x)
{
  for (int i = 0; i < 4; ++i)
  {
    x[i] = __builtin_sqrt(x[i]); // vsqrtpd where built with -fno-math-errno
  }
  return x;
}
template <class T>
NEUROGLOW_KERNEL T Abs(T x)
{
  return x < 0.0 ? -x : x;
}

// Per subset: its size, its filters in increasing order, and its prefix chain: chain[m] is
// the subset of its first m + 1 filters (chain[size - 1] is the subset itself).
struct SubsetTable
{
  int size[MaxSubsets] = {};
  int index[MaxSubsets][MaxP] = {};
  unsigned chain[MaxSubsets][MaxP] = {};
  constexpr SubsetTable()
  {
    for (unsigned s = 1; s < MaxSubsets; ++s)
    {
      for (int a = 0; a < MaxP; ++a)
      {
        if (s & (1u << a))
        {
          this->index[s][this->size[s]] = a;
          this->chain[s][this->size[s]++] = s & ((2u << a) - 1);
        }
      }
    }
  }
};
inline constexpr SubsetTable Subsets{};

template <class T>
struct Covariance
{
  T cyy[MaxP][MaxP]; // both triangles
  T z[MaxP][MaxQ];   // Cyx Cxx^-1/2
};

// What subset s adds to its prefix (the subset without its last filter j): row j of L
// (l[0..n-2] against the earlier filters, l[n-1] the diagonal), row j of K and row j of G
// (g[m] against the m-th filter, g[n-1] the diagonal). Singular: a filter adds (almost) no
// variance to the earlier ones (then the row holds finite stand-ins).
template <class T>
struct Factor
{
  T l[MaxP];
  T inverse; // 1 / l[n-1]
  T k[MaxQ];
  T g[MaxP];
  MaskOf<T> singular;
};

// Fills f[s] from its prefix's rows (already filled). The arithmetic is that of a Cholesky
// factorisation of Cyy_S in filter order; from float data an exact dependence (coinciding
// filters at the slice edge) leaves ~1e-14 relative variance.
template <int n, class T>
NEUROGLOW_KERNEL void Extend(const Covariance<T>& c, unsigned s, Factor<T>* f)
{
  const int j = Subsets.index[s][n - 1];
  Factor<T>& out = f[s];
  T d = c.cyy[j][j];
  for (int m = 0; m + 1 < n; ++m)
  {
    const Factor<T>& row = f[Subsets.chain[s][m]];
    T sum = c.cyy[j][Subsets.index[s][m]];
    for (int r = 0; r < m; ++r)
    {
      sum -= out.l[r] * row.l[r];
    }
    out.l[m] = sum * row.inverse;
    d -= out.l[m] * out.l[m];
  }
  const auto ok = d > RestrictedCca::SingularVariance * c.cyy[j][j];
  out.singular = Not(ok);
  if (n > 1)
  {
    out.singular = out.singular | f[Subsets.chain[s][n - 2]].singular;
  }
  out.l[n - 1] = Sqrt(ok ? d : Splat<T>(1.0));
  out.inverse = 1.0 / out.l[n - 1];
  const T inverse = out.inverse;
  for (int col = 0; col < MaxQ; ++col)
  {
    T sum = c.z[j][col];
    for (int r = 0; r + 1 < n; ++r)
    {
      sum -= out.l[r] * f[Subsets.chain[s][r]].k[col];
    }
    out.k[col] = sum * inverse;
  }
  for (int m = 0; m < n; ++m)
  {
    const T* other = m + 1 < n ? f[Subsets.chain[s][m]].k : out.k;
    out.g[m] = out.k[0] * other[0] + out.k[1] * other[1] + out.k[2] * other[2] + out.k[3] * other[3];
  }
}

// Extend for any size (the sizes are compile-time inside: loops unrolled).
template <class T>
NEUROGLOW_KERNEL void Extend(const Covariance<T>& c, unsigned s, Factor<T>* f)
{
  switch (Subsets.size[s])
  {
    case 1: Extend<1>(c, s, f); break;
    case 2: Extend<2>(c, s, f); break;
    case 3: Extend<3>(c, s, f); break;
    case 4: Extend<4>(c, s, f); break;
    default: Extend<5>(c, s, f); break;
  }
}

// The eigenproblem of subset s: G = K K' (n x n) for n <= q; above, G has rank <= q and
// the same top eigenvalue as K' K (q x q), used instead. Returns the size.
template <int n, class T>
NEUROGLOW_KERNEL int Gram(const Factor<T>* const rows[MaxP], T a[MaxQ][MaxQ])
{
  if (n <= MaxQ)
  {
    for (int m = 0; m < n; ++m)
    {
      for (int r = 0; r <= m; ++r)
      {
        a[m][r] = a[r][m] = rows[m]->g[r];
      }
    }
    return n;
  }
  for (int c = 0; c < MaxQ; ++c)
  {
    for (int d = 0; d <= c; ++d)
    {
      T sum = Splat<T>(0.0);
      for (int m = 0; m < n; ++m)
      {
        sum += rows[m]->k[c] * rows[m]->k[d];
      }
      a[c][d] = a[d][c] = sum;
    }
  }
  return MaxQ;
}

template <class T>
NEUROGLOW_KERNEL int Gram(const Factor<T>* const rows[MaxP], int n, T a[MaxQ][MaxQ])
{
  switch (n)
  {
    case 1: return Gram<1>(rows, a);
    case 2: return Gram<2>(rows, a);
    case 3: return Gram<3>(rows, a);
    case 4: return Gram<4>(rows, a);
    default: return Gram<5>(rows, a);
  }
}

// An upper bound on the top eigenvalue of positive semi-definite a (m x m):
// (sum lambda_i^4)^(1/4) = ||a^2||_F^(1/2).
template <int m, class T>
NEUROGLOW_KERNEL T TopEigenvalueBound(const T a[MaxQ][MaxQ])
{
  T sum = Splat<T>(0.0);
  for (int i = 0; i < m; ++i)
  {
    for (int j = i; j < m; ++j)
    {
      T e = Splat<T>(0.0);
      for (int k = 0; k < m; ++k)
      {
        e += a[i][k] * a[k][j];
      }
      sum += (i == j ? 1.0 : 2.0) * e * e;
    }
  }
  return Sqrt(Sqrt(sum));
}

template <class T>
NEUROGLOW_KERNEL T TopEigenvalueBound(const T a[MaxQ][MaxQ], int m)
{
  return m == 1 ? a[0][0]
    : m == 2    ? TopEigenvalueBound<2>(a)
    : m == 3    ? TopEigenvalueBound<3>(a)
                : TopEigenvalueBound<4>(a);
}

template <class T>
NEUROGLOW_KERNEL T Det3(const T a[MaxQ][MaxQ], const int r[3], const int c[3])
{
  return a[r[0]][c[0]] * (a[r[1]][c[1]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[1]]) -
    a[r[0]][c[1]] * (a[r[1]][c[0]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[0]]) +
    a[r[0]][c[2]] * (a[r[1]][c[0]] * a[r[2]][c[1]] - a[r[1]][c[1]] * a[r[2]][c[0]]);
}

// Determinant of b (m x m, m = 3 or 4) without row `row` and column `col`.
template <int m, class T>
NEUROGLOW_KERNEL T Minor(const T b[MaxQ][MaxQ], int row, int col)
{
  int r[3] = {}, c[3] = {};
  for (int i = 0, nr = 0, nc = 0; i < m; ++i)
  {
    if (i != row)
    {
      r[nr++] = i;
    }
    if (i != col)
    {
      c[nc++] = i;
    }
  }
  return m == 3 ? b[r[0]][c[0]] * b[r[1]][c[1]] - b[r[0]][c[1]] * b[r[1]][c[0]] : Det3(b, r, c);
}

// det(x I - a) = x^m - c[0] x^(m-1) + c[1] x^(m-2) - ... for symmetric a, m = 3 or 4: c[k]
// is the sum of the principal (k+1) x (k+1) minors.
template <int m, class T>
NEUROGLOW_KERNEL void CharacteristicCoefficients(const T a[MaxQ][MaxQ], T c[4])
{
  static constexpr int minors3[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };
  for (int k = 0; k < 4; ++k)
  {
    c[k] = Splat<T>(0.0);
  }
  for (int i = 0; i < m; ++i)
  {
    c[0] += a[i][i];
    for (int j = i + 1; j < m; ++j)
    {
      c[1] += a[i][i] * a[j][j] - a[i][j] * a[i][j];
    }
  }
  for (int i = (m == 3 ? 3 : 0); i < 4; ++i) // m = 3: the determinant of rows 0..2 only
  {
    c[2] += Det3(a, minors3[i], minors3[i]);
  }
  if constexpr (m == 4)
  {
    // The determinant from the 2 x 2 minors of rows 0-1 and rows 2-3.
    const T s0 = a[0][0] * a[1][1] - a[0][1] * a[1][0], s1 = a[0][0] * a[1][2] - a[0][2] * a[1][0];
    const T s2 = a[0][0] * a[1][3] - a[0][3] * a[1][0], s3 = a[0][1] * a[1][2] - a[0][2] * a[1][1];
    const T s4 = a[0][1] * a[1][3] - a[0][3] * a[1][1], s5 = a[0][2] * a[1][3] - a[0][3] * a[1][2];
    const T c5 = a[2][2] * a[3][3] - a[2][3] * a[3][2], c4 = a[2][1] * a[3][3] - a[2][3] * a[3][1];
    const T c3 = a[2][1] * a[3][2] - a[2][2] * a[3][1], c2 = a[2][0] * a[3][3] - a[2][3] * a[3][0];
    const T c1 = a[2][0] * a[3][2] - a[2][2] * a[3][0], c0 = a[2][0] * a[3][1] - a[2][1] * a[3][0];
    c[3] = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
  }
}

// One Newton step towards the largest root of det(x I - a) from above, in the `active`
// lanes; returns the lanes still moving. Every root is real, so from above the iterates
// fall monotonically to the largest one.
template <int m, class T>
NEUROGLOW_KERNEL MaskOf<T> NewtonStep(const T c[4], T& x, MaskOf<T> active)
{
  constexpr double signs[4] = { -1.0, 1.0, -1.0, 1.0 };
  T p = Splat<T>(1.0), dp = Splat<T>(0.0); // Horner for p and p'
  for (int k = 0; k < m; ++k)
  {
    dp = dp * x + p;
    p = p * x + signs[k] * c[k];
  }
  const auto go = active & (p > 0.0) & (dp > 0.0); // else at the root, to rounding
  const T step = go ? p / dp : Splat<T>(0.0);
  x -= step;
  return go & (step > 1e-14 * x); // else converged: the next step would be below rounding
}

// The largest eigenvalue of positive semi-definite a (m = 3 or 4), by Newton from `upper`.
template <int m, class T>
NEUROGLOW_KERNEL T NewtonTopEigenvalue(const T a[MaxQ][MaxQ], T upper)
{
  T c[4];
  CharacteristicCoefficients<m>(a, c);
  T x = upper;
  auto active = x == x;
  for (int iteration = 0; iteration < 200 && Any(active); ++iteration)
  {
    active = NewtonStep<m>(c, x, active);
  }
  return x;
}

// Eigenvector of symmetric a (m = 3, 4) for its eigenvalue lambda: the column of the
// adjugate of a - lambda I (= prod(lambda_i - lambda) v v') with the largest diagonal
// entry. Returns the lanes where that entry is too small for the column to be accurate: a
// (nearly) multiple eigenvalue.
template <int m, class T>
NEUROGLOW_KERNEL MaskOf<T> AdjugateEigenvector(const T a[MaxQ][MaxQ], T lambda, T u[MaxQ])
{
  T b[MaxQ][MaxQ], adjugate[MaxQ][MaxQ];
  for (int i = 0; i < m; ++i)
  {
    for (int j = 0; j < m; ++j)
    {
      b[i][j] = i == j ? a[i][j] - lambda : a[i][j];
    }
  }
  for (int i = 0; i < m; ++i)
  {
    for (int k = i; k < m; ++k)
    {
      adjugate[i][k] = adjugate[k][i] = ((i + k) % 2 ? -1.0 : 1.0) * Minor<m>(b, i, k);
    }
  }
  T largest = Abs(adjugate[0][0]);
  for (int k = 0; k < m; ++k)
  {
    u[k] = adjugate[0][k];
  }
  for (int i = 1; i < m; ++i)
  {
    const auto better = Abs(adjugate[i][i]) > largest;
    largest = better ? Abs(adjugate[i][i]) : largest;
    for (int k = 0; k < m; ++k)
    {
      u[k] = better ? adjugate[i][k] : u[k];
    }
  }
  const T scale = m == 3 ? lambda * lambda : lambda * lambda * lambda;
  return Not(lambda > 0.0) | Not(largest > 1e-6 * scale);
}

// Top eigenpair of positive semi-definite a (m <= 4): closed-form for m <= 2, Newton and
// the adjugate above. Returns the degenerate lanes (m >= 3).
template <int m, class T>
NEUROGLOW_KERNEL MaskOf<T> TopEigenpair(const T a[MaxQ][MaxQ], T& lambda, T u[MaxQ])
{
  if constexpr (m == 1)
  {
    lambda = a[0][0];
    u[0] = Splat<T>(1.0);
    return MaskOf<T>{};
  }
  else if constexpr (m == 2)
  {
    const T half = 0.5 * (a[0][0] - a[1][1]), r = Sqrt(half * half + a[0][1] * a[0][1]);
    lambda = 0.5 * (a[0][0] + a[1][1]) + r;
    const auto zero = r == 0.0, upper = half >= 0.0;            // zero: a multiple of I, any vector
    u[0] = zero ? Splat<T>(1.0) : (upper ? half + r : a[0][1]); // lambda - a11: no cancellation
    u[1] = zero ? Splat<T>(0.0) : (upper ? a[0][1] : r - half); // lambda - a00
    return MaskOf<T>{};
  }
  else
  {
    lambda = NewtonTopEigenvalue<m>(a, TopEigenvalueBound<m>(a));
    return AdjugateEigenvector<m>(a, lambda, u);
  }
}

// wy (all p entries; 0 off the subset) = L^-T u, by back substitution.
template <int n, class T>
NEUROGLOW_KERNEL void Weights(const Factor<T>* const rows[MaxP], unsigned s, const T u[MaxP], T wy[MaxP])
{
  T w[MaxP];
  for (int i = n - 1; i >= 0; --i)
  {
    T sum = u[i];
    for (int j = i + 1; j < n; ++j)
    {
      sum -= rows[j]->l[i] * w[j];
    }
    w[i] = sum * rows[i]->inverse;
  }
  for (int a = 0; a < MaxP; ++a)
  {
    wy[a] = Splat<T>(0.0);
  }
  for (int i = 0; i < n; ++i)
  {
    wy[Subsets.index[s][i]] = w[i];
  }
}

template <class T>
NEUROGLOW_KERNEL void Weights(const Factor<T>* const rows[MaxP], unsigned s, const T u[MaxP], T wy[MaxP])
{
  switch (Subsets.size[s])
  {
    case 1: Weights<1>(rows, s, u, wy); break;
    case 2: Weights<2>(rows, s, u, wy); break;
    case 3: Weights<3>(rows, s, u, wy); break;
    case 4: Weights<4>(rows, s, u, wy); break;
    default: Weights<5>(rows, s, u, wy); break;
  }
}

// rho^2 and the weights of subset s (its prefix chain filled): the top eigenpair, then wy.
// Returns the degenerate lanes.
template <int n, class T>
NEUROGLOW_KERNEL MaskOf<T> SolveSubset(const Factor<T>* f, unsigned s, T& lambda, T wy[MaxP])
{
  constexpr int m = n < MaxQ ? n : MaxQ;
  const Factor<T>* rows[MaxP];
  for (int i = 0; i < n; ++i)
  {
    rows[i] = &f[Subsets.chain[s][i]];
  }
  T a[MaxQ][MaxQ], e[MaxQ], u[MaxP];
  Gram<n>(rows, a);
  const auto degenerate = TopEigenpair<m>(a, lambda, e);
  for (int i = 0; i < n; ++i)
  {
    u[i] = n == m ? e[i] : rows[i]->k[0] * e[0] + rows[i]->k[1] * e[1] + rows[i]->k[2] * e[2] + rows[i]->k[3] * e[3];
  }
  Weights<n>(rows, s, u, wy);
  return degenerate;
}

// SolveSubset for any size.
template <class T>
NEUROGLOW_KERNEL MaskOf<T> SolveSubset(const Factor<T>* f, unsigned s, T& lambda, T wy[MaxP])
{
  switch (Subsets.size[s])
  {
    case 1: return SolveSubset<1>(f, s, lambda, wy);
    case 2: return SolveSubset<2>(f, s, lambda, wy);
    case 3: return SolveSubset<3>(f, s, lambda, wy);
    case 4: return SolveSubset<4>(f, s, lambda, wy);
    default: return SolveSubset<5>(f, s, lambda, wy);
  }
}

// Weights of one sign (zeros allowed) are admissible; flips them to the non-negative side.
// Tiny negative values from rounding count as zero.
template <class T>
NEUROGLOW_KERNEL MaskOf<T> MakeNonNegative(T w[MaxP])
{
  T scale = Splat<T>(0.0);
  for (int a = 0; a < MaxP; ++a)
  {
    scale = Abs(w[a]) > scale ? Abs(w[a]) : scale;
  }
  const T tolerance = 1e-9 * scale;
  auto positive = scale == scale, negative = scale == scale;
  for (int a = 0; a < MaxP; ++a)
  {
    positive = positive & (w[a] >= -tolerance);
    negative = negative & (w[a] <= tolerance);
  }
  const auto flip = Not(positive) & negative;
  for (int a = 0; a < MaxP; ++a)
  {
    w[a] = flip ? -w[a] : w[a];
  }
  return (positive | negative) & (scale != 0.0);
}

template <class T>
NEUROGLOW_KERNEL T Sum(const T w[MaxP])
{
  return w[0] + w[1] + w[2] + w[3] + w[4];
}

} // namespace cca
} // namespace neuroglow
