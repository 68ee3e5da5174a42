#pragma once
// One step of a resolution pyramid: a volume Gaussian-smoothed by one voxel and kept at
// every second voxel along each axis (ITK's shrink 2 with sigma 1 voxel, the coarse level
// of the motion registration).

#include "Volume.h"

namespace neuroglow
{

/// Component 0 of `volume` smoothed along each axis with a Gaussian of sigma 1 voxel
/// (taps to 3 voxels, renormalised where the grid ends, so a constant stays constant) and
/// sampled at every second voxel: voxel (I, J, K) of the result lies at the input's
/// (2I, 2J, 2K) in world mm; dims (d + 1) / 2, spacing doubled, origin and direction kept.
Volume HalfResolution(const Volume& volume);

/// Component 0 of `volume` smoothed along each axis with a Gaussian of `sigmaVoxels`
/// (taps to 3 sigma rounded, renormalised at the edges), on the same grid.
Volume GaussianSmoothed(const Volume& volume, double sigmaVoxels);

} // namespace neuroglow
