#include "SpatialFilterBank.h"

#include <algorithm>

namespace neuroglow
{
std::array<double, SpatialFilterBank::Count> SpatialFilterBank::Apply(const Volume& v, int i, int j, int k)
{
  const auto& d = v.GetGeometry().dims;
  if (i > 0 && j > 0 && i + 1 < d[0] && j + 1 < d[1] && v.GetComponents() == 1)
  {
    return ApplyInside(v.Data().data() + v.Offset(i, j, k), d[0]);
  }
  const double centre = v.At(i, j, k);
  // n(di, dj): the neighbour, or the centre where it falls off the slice.
  auto n = [&](int di, int dj) {
    const int a = i + di, b = j + dj;
    return (a < 0 || b < 0 || a >= d[0] || b >= d[1]) ? centre : static_cast<double>(v.At(a, b, k));
  };
  return Combine(centre, n(1, 0), n(-1, 0), n(0, 1), n(0, -1), n(1, 1), n(-1, 1), n(1, -1), n(-1, -1));
}

} // namespace neuroglow
