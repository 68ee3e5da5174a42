#include "MotionMeasures.h"

#include "InputError.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace neuroglow
{

RigidParameters ParametersFromMatrix(const Eigen::Matrix4d& m, const Eigen::Vector3d& c)
{
  // R = Rz(g) Ry(b) Rx(a): R(2,0) = -sin b, R(2,1) = cos b sin a, R(2,2) = cos b cos a,
  // R(1,0) = sin g cos b, R(0,0) = cos g cos b.
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  RigidParameters p;
  p.rotationRad.y() = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  p.rotationRad.x() = std::atan2(r(2, 1), r(2, 2));
  p.rotationRad.z() = std::atan2(r(1, 0), r(0, 0));
  // x' = R (x - c) + c + t  =>  t = x'(c) - c.
  p.translationMm = r * c + m.topRightCorner<3, 1>() - c;
  return p;
}

double FramewiseDisplacement(const RigidParameters& previous, const RigidParameters& current, double radiusMm)
{
  return (current.translationMm - previous.translationMm).cwiseAbs().sum() +
    radiusMm * (current.rotationRad - previous.rotationRad).cwiseAbs().sum();
}

double RmsDeviation(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, const Eigen::Vector3d& c, double radiusMm)
{
  const Eigen::Matrix4d m = a * b.inverse() - Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d A = m.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = A * c + m.topRightCorner<3, 1>();
  const double squared = radiusMm * radiusMm / 5.0 * (A.transpose() * A).trace() + t.squaredNorm();
  return std::sqrt(std::max(0.0, squared));
}

void WriteParFile(const std::string& path, const std::vector<RigidParameters>& parameters)
{
  std::ofstream out(path);
  if (!out)
  {
    throw InputError(path + ": cannot write");
  }
  char line[256];
  for (const auto& p : parameters)
  {
    std::snprintf(line, sizeof line, "%.6f  %.6f  %.6f  %.6f  %.6f  %.6f\n", p.rotationRad.x(), p.rotationRad.y(),
      p.rotationRad.z(), p.translationMm.x(), p.translationMm.y(), p.translationMm.z());
    out << line;
  }
  if (!out.flush())
  {
    throw InputError(path + ": write failed");
  }
}

void WriteColumnTsv(const std::string& path, const std::string& name, const std::vector<double>& values)
{
  std::ofstream out(path);
  if (!out)
  {
    throw InputError(path + ": cannot write");
  }
  out << "volume\t" << name << "\n";
  char line[64];
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    std::snprintf(line, sizeof line, "%zu\t%.6f\n", i, values[i]);
    out << line;
  }
  if (!out.flush())
  {
    throw InputError(path + ": write failed");
  }
}

} // namespace neuroglow
