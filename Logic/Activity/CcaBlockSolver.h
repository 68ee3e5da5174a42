#pragma once
// The exact CCA of the voxels of a block at once: the exact map's inner loop.
//
// Where RestrictedCca prunes the subsets of the filters voxel by voxel (branches that differ
// from voxel to voxel), this solves every subset for four voxels at a time in SIMD lanes
// (GCC vector types; AVX2 where the processor has it) and keeps, per lane, the best
// admissible one: the reference's exhaustive search, with the kernels of the fast path
// (CcaKernels.h: closed-form and Newton eigenvalues, adjugate eigenvectors). On the
// covariances of the 64x64x22 benchmark slab's last window (noise voxels: most subsets
// inadmissible) it takes 1.1 us per voxel against 5.8-7.2 us for the pruned scalar search
// and 23 us for the solver before it (one core, same run); the answers are identical.
// The Newton iterations of the 16 subsets of three or more filters run side by side.

#include "CcaBound.h"

namespace neuroglow
{

struct CcaBlockSolution
{
  static constexpr int Lanes = CcaBoundBlock::Lanes;
  double rho[Lanes];
  double wy[5][Lanes];         // spatial weights (non-negative where restricted)
  unsigned char subset[Lanes]; // bit a set: filter a used
  /// 1: not solved here, use RestrictedCca::SolveWhitened: a subset's top eigenvalue is
  /// (nearly) multiple (the scalar path has Jacobi rotations for that), or, unrestricted,
  /// the filters are linearly dependent.
  unsigned char fallback[Lanes];
};

/// The restricted (or plain) CCA of the lanes of `block` (p = 5 filters, block.cyy and
/// block.z filled) in the quarters set in `quarters` (bit 0: lanes 0-3, bit 1: lanes 4-7).
/// Lanes without variance (CcaBoundBlock::NoVariance) are the caller's to skip.
void SolveCcaBlock(const CcaBoundBlock& block, bool restricted, unsigned quarters, CcaBlockSolution& out);

} // namespace neuroglow
