#pragma once
// A grid a whole number of times coarser than another, and moving fields between the two.
// Used for the ambient emission: the glow comes from fMRI voxels of a few millimetres, so it
// can be integrated on a coarser grid than the T1's and interpolated back.

#include "IndexBox.h"
#include "Volume.h"

namespace neuroglow
{

/// The grid whose voxel (I, J, K) covers the block of `factor`^3 voxels of `fine` starting at
/// factor * (I, J, K): spacing times factor, centred on its block (a partial block at the far
/// edges is covered too).
Geometry CoarserGrid(const Geometry& fine, int factor);

/// The mean of each block of `fine` (components kept); the blocks cut by the far edges
/// average the voxels they have.
Volume BlockMean(const Volume& fine, const Geometry& coarse, int factor);

/// Writes into `fine` (same components), over `fineBox`, the trilinear interpolation of
/// `coarse` at each fine voxel centre, clamped to the coarse grid's outermost centres.
void InterpolateToFiner(const Volume& coarse, int factor, const IndexBox& fineBox, Volume& fine);

} // namespace neuroglow
