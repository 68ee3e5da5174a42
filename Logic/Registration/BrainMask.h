#pragma once
// Automatic brain mask of an EPI volume: the voxels the registration metric looks at.
// Intensity above a quarter of the robust maximum (98th percentile of the positive voxels),
// then dilated by one voxel so the brain's edge, where the alignment information is, is in.

#include "Volume.h"

#include <cstddef>
#include <string>
#include <vector>

namespace neuroglow
{

struct BrainMask
{
  std::vector<unsigned char> inside; // 1 per voxel of the volume's grid, 0 outside
  std::size_t count = 0;             // voxels inside
  float threshold = 0.0f;            // the intensity cut before dilation
};

/// Throws InputError when the volume has non-finite voxels or too little signal
/// (fewer than 1% of its voxels, or 64, above the cut).
BrainMask AutomaticBrainMask(const Volume& volume);

/// True when every voxel is finite and the voxels are not all equal: a volume the
/// registration can use. `why` gets the reason otherwise.
bool IsRegistrable(const Volume& volume, std::string* why = nullptr);

} // namespace neuroglow
