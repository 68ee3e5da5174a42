#pragma once
// Ray directions for local ambient occlusion, as unit vectors in RAS world space with
// quadrature weights summing to 1 (the average over the sphere). Both the reference and the
// fast method take any set; the default is K directions spread evenly on a Fibonacci spiral.

#include <Eigen/Core>

#include <vector>

namespace neuroglow
{

struct RayDirections
{
  std::vector<Eigen::Vector3d> world; // unit vectors, RAS
  std::vector<double> weights;        // sum to 1

  int Count() const { return static_cast<int>(this->world.size()); }
};

/// K directions on a Fibonacci spiral, equal weights (K >= 1). For an even K, direction
/// i + K/2 is the opposite of direction i (the upper half of the spiral and its mirror).
RayDirections FibonacciDirections(int count);

} // namespace neuroglow
