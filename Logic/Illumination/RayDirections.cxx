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
  // For an even K: the first half of the K-point spiral (the upper hemisphere) and its
  // opposites, so that every direction's opposite is in the set (the fast method sweeps a
  // line both ways at once). The heights are the spiral's own; only the azimuths of the
  // lower half differ.
  const int half = count % 2 == 0 ? count / 2 : count;
  for (int i = 0; i < half; ++i)
  {
    d.world.push_back(SpiralPoint(i, count));
  }
  for (int i = 0; half < count && i < half; ++i)
  {
    d.world.push_back(-d.world[i]);
  }
  d.weights.assign(count, 1.0 / count);
  return d;
}

} // namespace neuroglow
