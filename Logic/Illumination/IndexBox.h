#pragma once
// An axis-aligned box of voxel indices, bounds inclusive; empty when any lo > hi.

#include <algorithm>
#include <array>
#include <vector>

namespace neuroglow
{

struct IndexBox
{
  std::array<int, 3> lo{ 0, 0, 0 };
  std::array<int, 3> hi{ -1, -1, -1 };

  static IndexBox Whole(const std::array<int, 3>& dims)
  {
    return { { 0, 0, 0 }, { dims[0] - 1, dims[1] - 1, dims[2] - 1 } };
  }
  bool Empty() const { return this->lo[0] > this->hi[0] || this->lo[1] > this->hi[1] || this->lo[2] > this->hi[2]; }
  long long VoxelCount() const
  {
    return this->Empty()
      ? 0
      : 1LL * (this->hi[0] - this->lo[0] + 1) * (this->hi[1] - this->lo[1] + 1) * (this->hi[2] - this->lo[2] + 1);
  }
  bool Contains(int i, int j, int k) const
  {
    return i >= this->lo[0] && i <= this->hi[0] && j >= this->lo[1] && j <= this->hi[1] && k >= this->lo[2] &&
      k <= this->hi[2];
  }
  /// Smallest box holding both (an empty box adds nothing).
  IndexBox United(const IndexBox& other) const
  {
    if (this->Empty())
    {
      return other;
    }
    if (other.Empty())
    {
      return *this;
    }
    IndexBox u;
    for (int c = 0; c < 3; ++c)
    {
      u.lo[c] = std::min(this->lo[c], other.lo[c]);
      u.hi[c] = std::max(this->hi[c], other.hi[c]);
    }
    return u;
  }
  /// Whether the two share a voxel.
  bool Overlaps(const IndexBox& other) const
  {
    for (int c = 0; c < 3; ++c)
    {
      if (this->lo[c] > other.hi[c] || other.lo[c] > this->hi[c])
      {
        return false;
      }
    }
    return !this->Empty() && !other.Empty();
  }
  IndexBox Clipped(const std::array<int, 3>& dims) const
  {
    IndexBox c = *this;
    for (int a = 0; a < 3; ++a)
    {
      c.lo[a] = std::max(c.lo[a], 0);
      c.hi[a] = std::min(c.hi[a], dims[a] - 1);
    }
    return c;
  }
};

/// The boxes with those that overlap merged (repeatedly, until none do); empty ones dropped.
inline std::vector<IndexBox> DisjointBoxes(std::vector<IndexBox> boxes)
{
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(), [](const IndexBox& b) { return b.Empty(); }), boxes.end());
  for (bool merged = true; merged;)
  {
    merged = false;
    for (std::size_t a = 0; a < boxes.size(); ++a)
    {
      for (std::size_t b = a + 1; b < boxes.size();)
      {
        if (boxes[a].Overlaps(boxes[b]))
        {
          boxes[a] = boxes[a].United(boxes[b]);
          boxes.erase(boxes.begin() + b);
          merged = true;
          b = a + 1;
        }
        else
        {
          ++b;
        }
      }
    }
  }
  return boxes;
}

} // namespace neuroglow
