#include "CcaBlockSolver.h"

#include "CcaKernels.h"

namespace neuroglow
{
namespace
{
using cca::MaskOf;
using cca::Subsets;
using cca::V4;
constexpr int P = cca::MaxP;
constexpr unsigned All = cca::MaxSubsets - 1;

NEUROGLOW_KERNEL V4 Load(const double* p)
{
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The block's covariances for lanes o..o+3.
NEUROGLOW_KERNEL void LoadQuarter(const CcaBoundBlock& block, int o, cca::Covariance<V4>& c)
{
  for (int a = 0; a < P; ++a)
  {
    for (int b = a; b < P; ++b)
    {
      c.cyy[a][b] = c.cyy[b][a] = Load(block.cyy[CcaBoundBlock::Packed(a, b, P)] + o);
    }
    for (int col = 0; col < cca::MaxQ; ++col)
    {
      c.z[a][col] = Load(block.z[a][col] + o);
    }
  }
}

struct Best
{
  V4 rho = cca::Splat<V4>(0.0), subset = cca::Splat<V4>(0.0), wy[P] = {};
  MaskOf<V4> fallback = {};

  NEUROGLOW_KERNEL void Take(MaskOf<V4> take, V4 r, unsigned s, const V4 w[P])
  {
    this->rho = take ? r : this->rho;
    this->subset = take ? cca::Splat<V4>(s) : this->subset;
    for (int a = 0; a < P; ++a)
    {
      this->wy[a] = take ? w[a] : this->wy[a];
    }
  }

  NEUROGLOW_KERNEL void Store(int o, CcaBlockSolution& out) const
  {
    for (int i = 0; i < 4; ++i)
    {
      out.rho[o + i] = this->rho[i];
      out.subset[o + i] = static_cast<unsigned char>(this->subset[i]);
      out.fallback[o + i] = this->fallback[i] != 0;
      for (int a = 0; a < P; ++a)
      {
        out.wy[a][o + i] = this->wy[a][i];
      }
    }
  }
};

NEUROGLOW_KERNEL V4 Rho(V4 lambda)
{
  lambda = lambda < 0.0 ? cca::Splat<V4>(0.0) : lambda;
  return cca::Sqrt(lambda > 1.0 ? cca::Splat<V4>(1.0) : lambda);
}

// The subsets of 3 or more filters, triples first: their top eigenvalues are found by
// Newton for all of them together (independent iterations overlap in the pipeline, where
// one subset after the other waits on each step's latency).
struct LargeSubsets
{
  unsigned subset[16] = {};
  int slot[cca::MaxSubsets] = {};
  constexpr LargeSubsets()
  {
    int next = 0;
    for (int size = 3; size <= P; ++size)
    {
      for (unsigned s = 1; s <= All; ++s)
      {
        if (Subsets.size[s] == size)
        {
          this->slot[s] = next;
          this->subset[next++] = s;
        }
      }
    }
  }
};
inline constexpr LargeSubsets Large{};
constexpr int Triples = 10;

const cca::Factor<V4>* const* Chain(const cca::Factor<V4>* f, unsigned s, const cca::Factor<V4>* rows[P])
{
  for (int i = 0; i < Subsets.size[s]; ++i)
  {
    rows[i] = &f[Subsets.chain[s][i]];
  }
  return rows;
}

// Top eigenvalues of the 16 large subsets.
NEUROGLOW_KERNEL void LargeEigenvalues(const cca::Factor<V4>* f, V4 lambda[16])
{
  V4 c[16][4];
  MaskOf<V4> active[16];
  for (int j = 0; j < 16; ++j)
  {
    const cca::Factor<V4>* rows[P];
    V4 a[cca::MaxQ][cca::MaxQ];
    Chain(f, Large.subset[j], rows);
    if (j < Triples)
    {
      cca::Gram<3>(rows, a);
      cca::CharacteristicCoefficients<3>(a, c[j]);
      lambda[j] = cca::TopEigenvalueBound<3>(a);
    }
    else
    {
      j + 1 < 16 ? cca::Gram<4>(rows, a) : cca::Gram<5>(rows, a); // the full set last
      cca::CharacteristicCoefficients<4>(a, c[j]);
      lambda[j] = cca::TopEigenvalueBound<4>(a);
    }
    active[j] = lambda[j] == lambda[j];
  }
  for (int iteration = 0; iteration < 200; ++iteration)
  {
    MaskOf<V4> any = {};
    for (int j = 0; j < Triples; ++j)
    {
      active[j] = cca::NewtonStep<3>(c[j], lambda[j], active[j]);
      any = any | active[j];
    }
    for (int j = Triples; j < 16; ++j)
    {
      active[j] = cca::NewtonStep<4>(c[j], lambda[j], active[j]);
      any = any | active[j];
    }
    if (!cca::Any(any))
    {
      break;
    }
  }
}

// The weights of large subset s for its eigenvalue lambda; returns the degenerate lanes.
template <int n>
NEUROGLOW_KERNEL MaskOf<V4> LargeWeights(const cca::Factor<V4>* f, unsigned s, V4 lambda, V4 wy[P])
{
  constexpr int m = n < cca::MaxQ ? n : cca::MaxQ;
  const cca::Factor<V4>* rows[P];
  V4 a[cca::MaxQ][cca::MaxQ], e[cca::MaxQ], u[P];
  cca::Gram<n>(Chain(f, s, rows), a);
  const auto degenerate = cca::AdjugateEigenvector<m>(a, lambda, e);
  for (int i = 0; i < n; ++i)
  {
    u[i] = n == m ? e[i] : rows[i]->k[0] * e[0] + rows[i]->k[1] * e[1] + rows[i]->k[2] * e[2] + rows[i]->k[3] * e[3];
  }
  cca::Weights<n>(rows, s, u, wy);
  return degenerate;
}

// Every subset, the best admissible one kept in subset order (as the reference).
NEUROGLOW_KERNEL void SolveRestricted(const cca::Covariance<V4>& c, Best& best)
{
  cca::Factor<V4> f[cca::MaxSubsets];
  for (unsigned s = 1; s <= All; ++s)
  {
    cca::Extend(c, s, f);
  }
  V4 large[16];
  LargeEigenvalues(f, large);
  for (unsigned s = 1; s <= All; ++s)
  {
    V4 lambda, wy[P];
    MaskOf<V4> degenerate;
    switch (Subsets.size[s])
    {
      case 1: degenerate = cca::SolveSubset<1>(f, s, lambda, wy); break;
      case 2: degenerate = cca::SolveSubset<2>(f, s, lambda, wy); break;
      case 3: degenerate = LargeWeights<3>(f, s, lambda = large[Large.slot[s]], wy); break;
      case 4: degenerate = LargeWeights<4>(f, s, lambda = large[Large.slot[s]], wy); break;
      default: degenerate = LargeWeights<5>(f, s, lambda = large[Large.slot[s]], wy); break;
    }
    const auto valid = cca::Not(f[s].singular);
    best.fallback = best.fallback | (degenerate & valid);
    const V4 rho = Rho(lambda);
    best.Take(valid & cca::MakeNonNegative(wy) & (rho > best.rho), rho, s, wy);
  }
}

// The full set only; linearly dependent filters fall back to the scalar path.
NEUROGLOW_KERNEL void SolveUnrestricted(const cca::Covariance<V4>& c, Best& best)
{
  cca::Factor<V4> f[cca::MaxSubsets];
  for (int m = 0; m < P; ++m)
  {
    cca::Extend(c, Subsets.chain[All][m], f);
  }
  V4 lambda, wy[P];
  const auto degenerate = cca::SolveSubset<P>(f, All, lambda, wy);
  best.fallback = degenerate | f[All].singular;
  // Any sign mix is allowed; orient the weights so that they sum to >= 0.
  const auto flip = cca::Not(cca::MakeNonNegative(wy)) & (cca::Sum(wy) < 0.0);
  for (int a = 0; a < P; ++a)
  {
    wy[a] = flip ? -wy[a] : wy[a];
  }
  best.Take(lambda == lambda, Rho(lambda), All, wy);
}
} // namespace

__attribute__((target_clones("avx2", "default"))) void SolveCcaBlock(
  const CcaBoundBlock& block, bool restricted, unsigned quarters, CcaBlockSolution& out)
{
  for (int q = 0; q < CcaBlockSolution::Lanes / 4; ++q)
  {
    if (quarters & (1u << q))
    {
      cca::Covariance<V4> c;
      LoadQuarter(block, 4 * q, c);
      Best best;
      if (restricted)
      {
        SolveRestricted(c, best);
      }
      else
      {
        SolveUnrestricted(c, best);
      }
      best.Store(4 * q, out);
    }
  }
}

} // namespace neuroglow
