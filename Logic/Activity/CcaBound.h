#pragma once
// The cheap upper bound of the CCA map, for a block of voxels at once.
//
// With Cyy = L L' (all p filters) and K = L^-1 Cyx Cxx^-1/2 (p x 4), the squared canonical
// correlations are the eigenvalues lambda_i of A = K' K (4 x 4), and for any k
// rho^2 = lambda_1 <= (sum lambda_i^k)^(1/k): k = 1 is the trace (||K||_F^2), k = 2 is
// ||A||_F^2 and k = 4 is ||A^2||_F^2, used here: rho <= ||A^2||_F^(1/4), no eigen-solve.
// The restricted rho (a maximum over fewer weight vectors) is below the unrestricted one, so
// this bounds both. On a 40-volume window of simulated noise, the share of brain voxels whose
// bound reaches 0.9 is about 52% for k = 1, 2.2% for k = 2, 0.47% for k = 4 (0.36% have an
// unrestricted rho >= 0.9): k = 4 costs two 4 x 4 products and leaves almost only the voxels
// that can be shown. RoundingMargin (relative) is added for rounding: a subset's computed rho
// can differ from the exact one by up to the machine precision times the condition number
// of its Cyy, which the singularity rule keeps below about 1e10.
//
// Layout as SlidingWindowMoments: component-major, lanes innermost, so that the compiler
// vectorises the per-voxel arithmetic; built for generic x86-64 and, where the processor has
// it, AVX2 (function multiversioning).

#include "SlidingWindowMoments.h"

namespace neuroglow
{

struct CcaBoundBlock
{
  static constexpr int Lanes = SlidingWindowMoments::Lanes;
  static constexpr double RoundingMargin = 1e-6;
  enum State : unsigned char
  {
    Bounded = 0,    // bound holds an upper bound of rho
    NoVariance = 1, // a filter has (almost) no variance: rho is 0
    Singular = 2,   // the filters are linearly dependent: no bound, solve exactly
  };

  double cyy[15][Lanes]; // Cyy, packed upper triangle (Packed)
  double z[5][4][Lanes]; // Cyx Cxx^-1/2 (p x 4)
  double bound[Lanes];   // upper bound of rho
  unsigned char state[Lanes];

  static int Packed(int a, int b, int p) { return SlidingWindowMoments::PackedIndex(a, b, p); }
  void Clear();
};

/// Fills block.bound and block.state from block.cyy and block.z (p <= 5 filters).
void ComputeCcaBound(CcaBoundBlock& block, int p);

/// block.z = Cyx W, from a block's cyz as SlidingWindowMoments::BlockCovariance gives it
/// (p x q, the first 4 regressors the basis) and W = Cxx^-1/2 (4 x 4, row-major).
void WhitenCcaBlock(const double* cyz, int q, const double w[4][4], int p, CcaBoundBlock& block);

} // namespace neuroglow
