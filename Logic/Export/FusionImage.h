#pragma once
// The pictures of a result for viewers that cannot overlay: the T1 in grey with the
// thresholded map coloured over it, as the slice mosaic colours it (SliceMosaic.h: red to
// yellow from the threshold's value to the largest, blue to cyan where negative), voxel for
// voxel on the T1 grid.

#include "Volume.h"

#include <Eigen/Core>

namespace neuroglow
{

/// The source's nearest voxel at each target voxel's world point mapped by `targetToSource`
/// (RAS mm); `outside` where it falls off the source. A thresholded map keeps exactly the
/// voxels that passed (no interpolated rim below the threshold).
Volume ResampleNearest(const Volume& source, const Geometry& target,
  const Eigen::Matrix4d& targetToSource = Eigen::Matrix4d::Identity(), float outside = 0.0f);

/// RGB (3 components, 0..255) on the T1 grid: the T1 in grey (0 to its 98th percentile of
/// positive voxels), and where `mapOnT1` (same grid) is not 0, its colour instead.
Volume FuseOnT1(const Volume& t1, const Volume& mapOnT1);

} // namespace neuroglow
