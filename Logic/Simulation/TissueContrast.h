#pragma once
// EPI-like (T2*-weighted) contrast from a T1: CSF bright, grey matter above white matter,
// air and bone dark. Air and bone are what lies below 8% of the bright end of the T1's
// histogram; CSF, grey and white matter are found by k-means on the rest. The EPI value is
// a piecewise-linear function of the T1 intensity through the class centres, so
// partial-volume edges stay smooth.

#include "Volume.h"

#include <array>

namespace neuroglow
{

struct TissueClasses
{
  double backgroundThreshold = 0.0; // T1 intensity below which a voxel is air/bone
  std::array<double, 3> centres{};  // T1 intensity of CSF, grey, white matter
};

/// Finds the T1's tissue classes from its histogram (deterministic).
TissueClasses ClassifyT1(const Volume& t1);

/// EPI contrast in [0, 1] on the T1 grid: 1.0 at CSF, 0.75 grey, 0.55 white, 0 background.
Volume EpiContrastFromT1(const Volume& t1, const TissueClasses& classes);

} // namespace neuroglow
