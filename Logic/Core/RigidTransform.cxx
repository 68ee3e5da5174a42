#include "RigidTransform.h"

#include <Eigen/Geometry>

namespace neuroglow
{

Eigen::Matrix4d RigidMatrix(const RigidParameters& p, const Eigen::Vector3d& centre)
{
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(p.rotationRad.z(), Eigen::Vector3d::UnitZ()) *
    Eigen::AngleAxisd(p.rotationRad.y(), Eigen::Vector3d::UnitY()) *
    Eigen::AngleAxisd(p.rotationRad.x(), Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = centre - r * centre + p.translationMm;
  return m;
}

} // namespace neuroglow
