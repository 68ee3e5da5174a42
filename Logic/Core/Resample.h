#pragma once
// Resampling a volume onto another grid through a world transform (trilinear).

#include "Volume.h"

#include <Eigen/Core>

namespace neuroglow
{

/// The volume on `target`: each target voxel (world point p) takes the source's trilinear
/// value at world point `targetToSource * p`; `outside` where that falls off the source.
Volume ResampleToGrid(const Volume& source, const Geometry& target,
  const Eigen::Matrix4d& targetToSource = Eigen::Matrix4d::Identity(), float outside = 0.0f);

} // namespace neuroglow
