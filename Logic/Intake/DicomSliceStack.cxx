#include "DicomSliceStack.h"

#include "InputError.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace neuroglow
{

namespace
{
// Why slices ordered along the normal `n` are not one evenly spaced stack, and where: the
// neighbours whose distance departs most from the median distance (the stack's own spacing),
// with the world position (RAS mm) of the first of them, so that a missing file can be found.
std::string UnevenSpacingReason(const std::vector<Eigen::Vector3d>& positions, const Eigen::Vector3d& n)
{
  std::vector<double> steps;
  for (std::size_t s = 1; s < positions.size(); ++s)
  {
    steps.push_back((positions[s] - positions[s - 1]).dot(n));
  }
  std::vector<double> sorted = steps;
  // The lower median: of two distances with one slice missing, the shorter is the spacing.
  const std::size_t middle = (sorted.size() - 1) / 2;
  std::nth_element(sorted.begin(), sorted.begin() + middle, sorted.end());
  const double usual = sorted[middle];
  std::size_t worst = 0;
  double worstOffset = -1.0;
  for (std::size_t s = 0; s < steps.size(); ++s)
  {
    const Eigen::Vector3d d = positions[s + 1] - positions[s];
    const double offset = std::abs(steps[s] - usual) + (d - steps[s] * n).norm();
    if (offset > worstOffset)
    {
      worst = s;
      worstOffset = offset;
    }
  }
  const Eigen::Vector3d d = positions[worst + 1] - positions[worst];
  const Eigen::Vector3d& at = positions[worst];
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "slices are not evenly spaced along the slice normal: " << steps[worst]
      << " mm between slices " << worst + 1 << " and " << worst + 2 << " of " << positions.size() << " (from RAS "
      << at[0] << ", " << at[1] << ", " << at[2] << " mm), the others " << usual << " mm apart";
  const char* why = steps[worst] < 1e-3    ? "two slices at one position"
    : steps[worst] > 1.5 * usual           ? "a missing slice"
    : (d - steps[worst] * n).norm() > 0.01 ? "a tilted stack"
                                           : "uneven spacing";
  out << " (" << why << ")";
  return out.str();
}
} // namespace

Volume StackSlices(std::vector<Volume> slices, const std::string& what)
{
  if (slices.empty())
  {
    throw InputError(what + ": no slices to stack");
  }
  const Geometry& g0 = slices.front().GetGeometry();
  const Eigen::Vector3d n = g0.direction.col(2);
  auto position = [](const Volume& s) {
    const auto& o = s.GetGeometry().origin;
    return Eigen::Vector3d(o[0], o[1], o[2]);
  };
  for (const Volume& s : slices)
  {
    const Geometry& g = s.GetGeometry();
    if (g.dims[0] != g0.dims[0] || g.dims[1] != g0.dims[1] || g.dims[2] != 1 ||
      std::abs(g.spacing[0] - g0.spacing[0]) > 1e-4 || std::abs(g.spacing[1] - g0.spacing[1]) > 1e-4 ||
      !g.direction.isApprox(g0.direction, 1e-4))
    {
      throw InputError(what + ": slices differ in size, pixel spacing or orientation (not one grid)");
    }
  }
  std::sort(slices.begin(), slices.end(),
    [&](const Volume& a, const Volume& b) { return position(a).dot(n) < position(b).dot(n); });
  Geometry g = g0;
  g.dims[2] = static_cast<int>(slices.size());
  const Eigen::Vector3d first = position(slices.front());
  g.origin = { first[0], first[1], first[2] };
  if (slices.size() > 1)
  {
    const double step = (position(slices.back()) - first).dot(n) / double(slices.size() - 1);
    for (std::size_t s = 1; s < slices.size(); ++s)
    {
      const Eigen::Vector3d d = position(slices[s]) - position(slices[s - 1]);
      const double along = d.dot(n);
      if (!(step > 1e-3) || std::abs(along - step) > 0.01 * step || (d - along * n).norm() > 0.01)
      {
        std::vector<Eigen::Vector3d> positions;
        for (const Volume& slice : slices)
        {
          positions.push_back(position(slice));
        }
        throw InputError(what + ": " + UnevenSpacingReason(positions, n));
      }
    }
    g.spacing[2] = step;
  }
  Volume v(g);
  const std::size_t perSlice = std::size_t(g.dims[0]) * g.dims[1];
  for (std::size_t s = 0; s < slices.size(); ++s)
  {
    std::copy(slices[s].Data().begin(), slices[s].Data().end(), v.Data().begin() + s * perSlice);
  }
  return v;
}

} // namespace neuroglow
