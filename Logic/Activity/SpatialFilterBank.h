#pragma once
// The five in-plane spatial filters of the CCA (Friman et al. 2003), on the 3x3
// neighbourhood of a voxel within its slice: one isotropic low-pass (binomial, centre
// weighted) and four oriented 3-voxel lines through the centre at 0, 45, 90 and 135
// degrees (in the i-j plane of the grid). Neighbours beyond the slice edge repeat the centre.

#include "Volume.h"

#include <array>

namespace neuroglow
{

class SpatialFilterBank
{
public:
  static constexpr int Count = 5;

  /// The five filtered values at voxel (i, j, k) of `v`, in double precision.
  static std::array<double, Count> Apply(const Volume& v, int i, int j, int k);
};

} // namespace neuroglow
