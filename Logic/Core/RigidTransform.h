#pragma once
// Rigid transforms as 4x4 matrices in RAS world millimetres (docs/conventions.md).
// Parameters follow FSL's .par order: rotations rx, ry, rz in radians about the world
// x, y, z axes (applied x first, then y, then z), translations tx, ty, tz in mm.

#include <Eigen/Core>

namespace neuroglow
{

struct RigidParameters
{
  Eigen::Vector3d rotationRad = Eigen::Vector3d::Zero();
  Eigen::Vector3d translationMm = Eigen::Vector3d::Zero();
};

/// x' = R (x - centre) + centre + t with R = Rz * Ry * Rx.
Eigen::Matrix4d RigidMatrix(const RigidParameters& p, const Eigen::Vector3d& centreMm = Eigen::Vector3d::Zero());

} // namespace neuroglow
