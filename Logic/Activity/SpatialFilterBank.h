#pragma once
// The five in-plane spatial filters of the CCA (Friman et al. 2003), on the 3x3
// neighbourhood of a voxel within its slice: one isotropic low-pass (binomial, centre
// weighted) and four oriented 3-voxel lines through the centre at 0, 45, 90 and 135
// degrees (in the i-j plane of the grid). Neighbours beyond the slice edge repeat the centre.

#include "Volume.h"

#include <array>
#include <cstddef>

namespace neuroglow
{

class SpatialFilterBank
{
public:
  static constexpr int Count = 5;

  /// The five filtered values at voxel (i, j, k) of `v`, in double precision.
  static std::array<double, Count> Apply(const Volume& v, int i, int j, int k);
  /// The same for a voxel off the slice edge (0 < i < dims[0] - 1, 0 < j < dims[1] - 1),
  /// from a pointer to it in a one-component volume whose rows hold `row` (= dims[0]) values.
  static std::array<double, Count> ApplyInside(const float* c, std::ptrdiff_t row)
  {
    return Combine(c[0], c[1], c[-1], c[row], c[-row], c[row + 1], c[row - 1], c[1 - row], c[-1 - row]);
  }

private:
  /// The five filters from the centre and its eight in-plane neighbours.
  static std::array<double, Count> Combine(
    double centre, double e, double w, double n, double s, double ne, double nw, double se, double sw)
  {
    constexpr double third = 1.0 / 3.0;
    return {
      (4.0 * centre + 2.0 * (e + w + n + s) + (ne + nw + se + sw)) / 16.0, // isotropic
      (w + centre + e) * third,                                            // 0 degrees
      (sw + centre + ne) * third,                                          // 45 degrees
      (s + centre + n) * third,                                            // 90 degrees
      (se + centre + nw) * third,                                          // 135 degrees
    };
  }
};

} // namespace neuroglow
