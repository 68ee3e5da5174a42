#pragma once
// Brute-force local ambient occlusion, exactly as docs/method.md discretises it:
// for each direction d_k and step i = 0..S-1 at s_i = a + i D (D = (R - a) / S, mm), the
// extinction is sampled trilinearly at x + s_i d_k and
//   AL_k(x) = (1/S) sum_i exp(-D sum_{j<i} tau(x + s_j d_k))
//   AE_k(x) = sum_i D cE(x + s_i d_k) exp(-D sum_{j<i} tau(x + s_j d_k))
// averaged over the directions with their weights. Outside the grid tau = cE = 0.
// Slow (K S trilinear samples per voxel) and obviously right: the truth for tests and
// benchmarks.

#include "LaoSettings.h"
#include "RayDirections.h"
#include "Volume.h"

#include <Eigen/Core>

namespace neuroglow
{

/// AL at voxel (i, j, k) of tau's grid.
double AmbientLightAt(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, const Eigen::Vector3i& voxel);

/// AE (RGB) at voxel (i, j, k); `emission` is cE, 3 components on tau's grid.
Eigen::Vector3d AmbientEmissionAt(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions, const Eigen::Vector3i& voxel);

/// AL for the whole grid, or only every `sliceStep`-th slice along k (the others are NaN:
/// not computed), multi-threaded over slices.
Volume AmbientLightReference(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, int sliceStep = 1);

/// AE (3 components) likewise.
Volume AmbientEmissionReference(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions, int sliceStep = 1);

} // namespace neuroglow
