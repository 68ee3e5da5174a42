#include "SpatialFilterBank.h"

#include <algorithm>

namespace neuroglow
{

std::array<double, SpatialFilterBank::Count> SpatialFilterBank::Apply(const Volume& v, int i, int j, int k)
{
  const auto& d = v.GetGeometry().dims;
  const double centre = v.At(i, j, k);
  // n(di, dj): the neighbour, or the centre where it falls off the slice.
  auto n = [&](int di, int dj) {
    const int a = i + di, b = j + dj;
    return (a < 0 || b < 0 || a >= d[0] || b >= d[1]) ? centre : static_cast<double>(v.At(a, b, k));
  };
  const double e = n(1, 0), w = n(-1, 0), nn = n(0, 1), s = n(0, -1);
  const double ne = n(1, 1), nw = n(-1, 1), se = n(1, -1), sw = n(-1, -1);
  constexpr double third = 1.0 / 3.0;
  return {
    (4.0 * centre + 2.0 * (e + w + nn + s) + (ne + nw + se + sw)) / 16.0, // isotropic
    (w + centre + e) * third,                                               // 0 degrees
    (sw + centre + ne) * third,                                             // 45 degrees
    (s + centre + nn) * third,                                              // 90 degrees
    (se + centre + nw) * third,                                             // 135 degrees
  };
}

} // namespace neuroglow
