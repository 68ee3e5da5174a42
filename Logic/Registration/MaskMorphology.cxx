#include "MaskMorphology.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace neuroglow
{
namespace
{
std::size_t VoxelsOf(const std::array<int, 3>& dims)
{
  return static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) * static_cast<std::size_t>(dims[2]);
}

void RequireGrid(const VoxelMask& mask, const std::array<int, 3>& dims)
{
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1 || mask.size() != VoxelsOf(dims))
  {
    throw std::invalid_argument("a voxel mask's size is not its grid's");
  }
}

// Calls f(neighbour offset) for each face neighbour of voxel `at` inside the grid.
template <typename F>
void ForEachFaceNeighbour(std::size_t at, const std::array<int, 3>& dims, F&& f)
{
  const std::size_t nx = dims[0], nxy = nx * static_cast<std::size_t>(dims[1]);
  const std::size_t i = at % nx, j = (at / nx) % dims[1], k = at / nxy;
  if (i > 0)
  {
    f(at - 1);
  }
  if (i + 1 < nx)
  {
    f(at + 1);
  }
  if (j > 0)
  {
    f(at - nx);
  }
  if (j + 1 < static_cast<std::size_t>(dims[1]))
  {
    f(at + nx);
  }
  if (k > 0)
  {
    f(at - nxy);
  }
  if (k + 1 < static_cast<std::size_t>(dims[2]))
  {
    f(at + nxy);
  }
}

bool OnBorder(std::size_t at, const std::array<int, 3>& dims)
{
  const std::size_t nx = dims[0], nxy = nx * static_cast<std::size_t>(dims[1]);
  const std::size_t i = at % nx, j = (at / nx) % dims[1], k = at / nxy;
  return i == 0 || j == 0 || k == 0 || i + 1 == nx || j + 1 == static_cast<std::size_t>(dims[1]) ||
    k + 1 == static_cast<std::size_t>(dims[2]);
}

// Marks (in `reached`) every voxel whose mask value is `value` and that is face-connected to
// a seed through such voxels; returns how many.
std::size_t Flood(const VoxelMask& mask, unsigned char value, const std::array<int, 3>& dims,
  std::vector<std::size_t> seeds, VoxelMask& reached)
{
  std::size_t count = 0;
  for (std::size_t s : seeds)
  {
    reached[s] = 1;
  }
  while (!seeds.empty())
  {
    const std::size_t at = seeds.back();
    seeds.pop_back();
    ++count;
    ForEachFaceNeighbour(at, dims, [&](std::size_t n) {
      if (!reached[n] && (mask[n] != 0) == (value != 0))
      {
        reached[n] = 1;
        seeds.push_back(n);
      }
    });
  }
  return count;
}

// The reference's labels: each voxel of the chosen kind starts with its own offset, and
// sweeps give every voxel its neighbours' smallest label until no label changes.
std::vector<std::size_t> RelaxedLabels(const VoxelMask& mask, bool inside, const std::array<int, 3>& dims)
{
  constexpr std::size_t None = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> label(mask.size(), None);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    label[v] = (mask[v] != 0) == inside ? v : None;
  }
  for (bool changed = true; changed;)
  {
    changed = false;
    for (std::size_t v = 0; v < mask.size(); ++v)
    {
      if (label[v] == None)
      {
        continue;
      }
      ForEachFaceNeighbour(v, dims, [&](std::size_t n) {
        if (label[n] != None && label[n] < label[v])
        {
          label[v] = label[n];
          changed = true;
        }
      });
    }
  }
  return label;
}
} // namespace

VoxelMask LargestComponent(const VoxelMask& mask, const std::array<int, 3>& dims)
{
  RequireGrid(mask, dims);
  VoxelMask seen(mask.size(), 0);
  std::size_t bestSeed = 0, bestCount = 0;
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    if (mask[v] && !seen[v])
    {
      const std::size_t count = Flood(mask, 1, dims, { v }, seen);
      if (count > bestCount)
      {
        bestCount = count;
        bestSeed = v;
      }
    }
  }
  VoxelMask largest(mask.size(), 0);
  if (bestCount > 0)
  {
    Flood(mask, 1, dims, { bestSeed }, largest);
  }
  return largest;
}

VoxelMask LargestComponentReference(const VoxelMask& mask, const std::array<int, 3>& dims)
{
  RequireGrid(mask, dims);
  const std::vector<std::size_t> label = RelaxedLabels(mask, true, dims);
  std::vector<std::size_t> size(mask.size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    if (mask[v])
    {
      ++size[label[v]];
    }
  }
  // Labels are each piece's first voxel, so the first maximum is the first piece found.
  const std::size_t best = static_cast<std::size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  VoxelMask largest(mask.size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    largest[v] = mask[v] && size[best] > 0 && label[v] == best ? 1 : 0;
  }
  return largest;
}

VoxelMask FilledHoles(const VoxelMask& mask, const std::array<int, 3>& dims)
{
  RequireGrid(mask, dims);
  std::vector<std::size_t> border;
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    if (!mask[v] && OnBorder(v, dims))
    {
      border.push_back(v);
    }
  }
  VoxelMask outside(mask.size(), 0);
  Flood(mask, 0, dims, std::move(border), outside);
  VoxelMask filled(mask.size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    filled[v] = outside[v] ? 0 : 1;
  }
  return filled;
}

VoxelMask FilledHolesReference(const VoxelMask& mask, const std::array<int, 3>& dims)
{
  RequireGrid(mask, dims);
  const std::vector<std::size_t> label = RelaxedLabels(mask, false, dims);
  VoxelMask touchesBorder(mask.size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    if (!mask[v] && OnBorder(v, dims))
    {
      touchesBorder[label[v]] = 1;
    }
  }
  VoxelMask filled(mask.size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    filled[v] = mask[v] || !touchesBorder[label[v]] ? 1 : 0;
  }
  return filled;
}

double Dice(const VoxelMask& a, const VoxelMask& b)
{
  if (a.size() != b.size())
  {
    throw std::invalid_argument("Dice of masks of different sizes");
  }
  std::size_t both = 0, sum = 0;
  for (std::size_t v = 0; v < a.size(); ++v)
  {
    both += (a[v] && b[v]) ? 1 : 0;
    sum += (a[v] ? 1 : 0) + (b[v] ? 1 : 0);
  }
  return sum == 0 ? 1.0 : 2.0 * static_cast<double>(both) / static_cast<double>(sum);
}

std::size_t CountInside(const VoxelMask& mask)
{
  return static_cast<std::size_t>(std::count_if(mask.begin(), mask.end(), [](unsigned char m) { return m != 0; }));
}

} // namespace neuroglow
