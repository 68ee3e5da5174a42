#include "RayDirections.h"

#include "InputError.h"

#include <algorithm>
#include <cmath>

namespace neuroglow
{
namespace
{

Eigen::Vector3d SpiralPoint(int i, int count)
{
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - (2.0 * i + 1.0) / count;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return { r * std::cos(golden * i), r * std::sin(golden * i), z };
}

} // namespace

RayDirections FibonacciDirections(int count)
{
  if (count < 1)
  {
    throw InputError("LAO: at least one ray direction is needed");
  }
  RayDirections d;
  for (int i = 0; i < count; ++i)
  {
    d.world.push_back(SpiralPoint(i, count));
    d.weights.push_back(1.0 / count);
  }
  return d;
}

} // namespace neuroglow
