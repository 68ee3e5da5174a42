#include "CcaBound.h"

#include "RestrictedCca.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace neuroglow
{
namespace
{
constexpr int L = CcaBoundBlock::Lanes;
}

void CcaBoundBlock::Clear()
{
  std::fill(&this->cyy[0][0], &this->cyy[0][0] + 15 * L, 0.0);
  std::fill(&this->z[0][0][0], &this->z[0][0][0] + 20 * L, 0.0);
  std::fill(this->bound, this->bound + L, 0.0);
  std::fill(this->state, this->state + L, NoVariance);
}

__attribute__((target_clones("avx2", "default"))) void WhitenCcaBlock(
  const double* cyz, int q, const double w[4][4], int p, CcaBoundBlock& block)
{
  for (int a = 0; a < p; ++a)
  {
    for (int c = 0; c < 4; ++c)
    {
      double* out = block.z[a][c];
      for (int l = 0; l < L; ++l)
      {
        out[l] = cyz[(a * q) * L + l] * w[0][c] + cyz[(a * q + 1) * L + l] * w[1][c] +
          cyz[(a * q + 2) * L + l] * w[2][c] + cyz[(a * q + 3) * L + l] * w[3][c];
      }
    }
  }
}

namespace
{
// Four lanes at a time as GCC vector types: one AVX2 register in the AVX2 build, two SSE2
// registers in the generic one. (Plain loops over lanes were left partly scalar by the
// vectoriser: the pivot test and the square roots.)
typedef double V4 __attribute__((vector_size(32)));

#define NEUROGLOW_INLINE __attribute__((always_inline)) inline

NEUROGLOW_INLINE V4 Load(const double* p)
{
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

NEUROGLOW_INLINE V4 Splat(double x)
{
  return V4{ x, x, x, x };
}

NEUROGLOW_INLINE V4 Sqrt(V4 x)
{
  for (int i = 0; i < 4; ++i)
  {
    x[i] = __builtin_sqrt(x[i]); // vsqrtpd with -fno-math-errno (CMakeLists.txt)
  }
  return x;
}

// The bound for four lanes starting at `o`; P fixed at compile time unrolls the loops.
template <int P>
NEUROGLOW_INLINE void BoundQuarter(CcaBoundBlock& b, int o)
{
  // Cholesky of Cyy; a lane whose pivot fails the fast path's singularity rule is flagged,
  // its pivot replaced by 1 to keep the arithmetic finite.
  V4 l[P][P], inverse[P], singular = Splat(0.0), smallest = Splat(1e300), largest = Splat(1e-300);
  for (int a = 0; a < P; ++a)
  {
    const V4 caa = Load(b.cyy[CcaBoundBlock::Packed(a, a, P)] + o);
    smallest = caa < smallest ? caa : smallest;
    largest = caa > largest ? caa : largest;
    V4 d = caa;
    for (int c = 0; c < a; ++c)
    {
      V4 sum = Load(b.cyy[CcaBoundBlock::Packed(c, a, P)] + o);
      for (int r = 0; r < c; ++r)
      {
        sum -= l[a][r] * l[c][r];
      }
      l[a][c] = sum * inverse[c];
      d -= l[a][c] * l[a][c];
    }
    const auto ok = d > RestrictedCca::SingularVariance * caa;
    singular = ok ? singular : Splat(1.0);
    inverse[a] = 1.0 / Sqrt(ok ? d : Splat(1.0));
  }
  // K = L^-1 Z (P x 4), then A = K' K and A^2 (symmetric 4 x 4).
  V4 k[P][4], at[4][4];
  for (int a = 0; a < P; ++a)
  {
    for (int c = 0; c < 4; ++c)
    {
      V4 sum = Load(b.z[a][c] + o);
      for (int r = 0; r < a; ++r)
      {
        sum -= l[a][r] * k[r][c];
      }
      k[a][c] = sum * inverse[a];
    }
  }
  for (int c = 0; c < 4; ++c)
  {
    for (int d = c; d < 4; ++d)
    {
      V4 sum = Splat(0.0);
      for (int a = 0; a < P; ++a)
      {
        sum += k[a][c] * k[a][d];
      }
      at[c][d] = at[d][c] = sum;
    }
  }
  V4 t4 = Splat(0.0);
  for (int c = 0; c < 4; ++c)
  {
    for (int d = c; d < 4; ++d)
    {
      const V4 e = at[c][0] * at[0][d] + at[c][1] * at[1][d] + at[c][2] * at[2][d] + at[c][3] * at[3][d];
      t4 += (c == d ? 1.0 : 2.0) * e * e;
    }
  }
  const V4 bound = Sqrt(Sqrt(Sqrt(t4))) * (1.0 + CcaBoundBlock::RoundingMargin);
  const auto variance = smallest > RestrictedCca::RelativeVarianceFloor * largest;
  for (int i = 0; i < 4; ++i)
  {
    b.bound[o + i] = bound[i];
    b.state[o + i] = !variance[i] ? CcaBoundBlock::NoVariance
      : singular[i] > 0.0         ? CcaBoundBlock::Singular
                                  : CcaBoundBlock::Bounded;
  }
}

template <int P>
NEUROGLOW_INLINE void Bound(CcaBoundBlock& b)
{
  static_assert(L % 4 == 0, "lanes come in fours");
  for (int o = 0; o < L; o += 4)
  {
    BoundQuarter<P>(b, o);
  }
}
} // namespace

__attribute__((target_clones("avx2", "default"))) void ComputeCcaBound(CcaBoundBlock& block, int p)
{
  switch (p)
  {
    case 1: Bound<1>(block); break;
    case 2: Bound<2>(block); break;
    case 3: Bound<3>(block); break;
    case 4: Bound<4>(block); break;
    default: Bound<5>(block); break;
  }
}

} // namespace neuroglow
