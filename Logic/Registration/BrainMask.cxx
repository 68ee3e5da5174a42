#include "BrainMask.h"

#include "InputError.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace neuroglow
{

bool IsRegistrable(const Volume& volume, std::string* why)
{
  const auto& v = volume.Data();
  if (v.empty())
  {
    if (why)
    {
      *why = "the volume is empty";
    }
    return false;
  }
  std::size_t nonFinite = 0;
  float lo = INFINITY, hi = -INFINITY;
  for (float x : v)
  {
    if (!std::isfinite(x))
    {
      ++nonFinite;
      continue;
    }
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (nonFinite > 0)
  {
    if (why)
    {
      *why = std::to_string(nonFinite) + " of " + std::to_string(v.size()) + " voxels are NaN or infinite";
    }
    return false;
  }
  if (!(hi > lo))
  {
    if (why)
    {
      *why = "all voxels have the same value (" + std::to_string(lo) + ")";
    }
    return false;
  }
  return true;
}

namespace
{

// A quarter of the robust maximum (RobustMaximum: the 98th percentile of the positive voxels).
float TissueThreshold(const std::vector<float>& v)
{
  const float top = RobustMaximum(v);
  if (!(top > 0.0f))
  {
    throw InputError("cannot make a brain mask: no voxel is above zero");
  }
  return 0.25f * top;
}

// 1 where the voxel is above `threshold`; too few such voxels is an error.
std::vector<unsigned char> VoxelsAbove(const std::vector<float>& v, float threshold)
{
  std::vector<unsigned char> core(v.size(), 0);
  std::size_t coreCount = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    core[i] = v[i] > threshold ? 1 : 0;
    coreCount += core[i];
  }
  if (coreCount < std::max<std::size_t>(64, v.size() / 100))
  {
    throw InputError("cannot make a brain mask: only " + std::to_string(coreCount) +
      " voxels are above a quarter of the robust maximum");
  }
  return core;
}

// `core` dilated by one voxel along each axis (the six face neighbours).
std::vector<unsigned char> DilatedByOneVoxel(const Volume& volume, const std::vector<unsigned char>& core)
{
  const auto& d = volume.GetGeometry().dims;
  std::vector<unsigned char> inside = core;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        if (!core[volume.Offset(i, j, k)])
        {
          continue;
        }
        const int step[6][3] = { { -1, 0, 0 }, { 1, 0, 0 }, { 0, -1, 0 }, { 0, 1, 0 }, { 0, 0, -1 }, { 0, 0, 1 } };
        for (const auto& s : step)
        {
          const int a = i + s[0], b = j + s[1], c = k + s[2];
          if (a >= 0 && b >= 0 && c >= 0 && a < d[0] && b < d[1] && c < d[2])
          {
            inside[volume.Offset(a, b, c)] = 1;
          }
        }
      }
    }
  }
  return inside;
}

// Leaves out the grid's outermost voxels: there linear interpolation extrapolates, and a
// head moving through the edge of the slab would bias the estimate along that axis.
void ClearGridBorder(const Volume& volume, std::vector<unsigned char>& inside)
{
  const auto& d = volume.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        if (i == 0 || j == 0 || k == 0 || i == d[0] - 1 || j == d[1] - 1 || k == d[2] - 1)
        {
          inside[volume.Offset(i, j, k)] = 0;
        }
      }
    }
  }
}

} // namespace

BrainMask AutomaticBrainMask(const Volume& volume)
{
  std::string why;
  if (!IsRegistrable(volume, &why))
  {
    throw InputError("cannot make a brain mask: " + why);
  }
  BrainMask mask;
  mask.threshold = TissueThreshold(volume.Data());
  mask.inside = DilatedByOneVoxel(volume, VoxelsAbove(volume.Data(), mask.threshold));
  ClearGridBorder(volume, mask.inside);
  mask.count = static_cast<std::size_t>(std::count(mask.inside.begin(), mask.inside.end(), 1));
  return mask;
}

} // namespace neuroglow
