#pragma once
// Applying a motion or an fMRI->T1 transform to a volume (trilinear, or windowed sinc).

#include "Volume.h"

#include <Eigen/Core>

#include <string>

namespace neuroglow
{

enum class Interpolation
{
  Linear,      // trilinear (Core's ResampleToGrid)
  WindowedSinc // Lanczos, radius 3 voxels (ITK): sharper, for exported corrected runs
};

/// Parses "linear" or "sinc"; InputError otherwise.
Interpolation ParseInterpolation(const std::string& name);

/// The volume on `target`: each target voxel at world p takes source(targetToSource p);
/// `outside` where that falls off the source.
Volume TransformVolume(const Volume& source, const Geometry& target, const Eigen::Matrix4d& targetToSource,
  Interpolation interpolation = Interpolation::Linear, float outside = 0.0f);

/// Volume t realigned onto the reference: on its own grid, at reference world point p it
/// takes its value at motion * p (motion: reference world -> volume t world).
Volume Realign(
  const Volume& volume, const Eigen::Matrix4d& motion, Interpolation interpolation = Interpolation::Linear);

} // namespace neuroglow
