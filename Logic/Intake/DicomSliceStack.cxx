#include "DicomSliceStack.h"

#include "InputError.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace neuroglow
{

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
        throw InputError(what +
          ": slices are not evenly spaced along the slice normal "
          "(two at one position, a missing slice, or a tilted stack)");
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
