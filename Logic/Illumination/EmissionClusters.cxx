#include "EmissionClusters.h"

#include "InputError.h"

#include <algorithm>
#include <numeric>

namespace neuroglow
{
namespace
{

/// Emitting voxels i0..i1 of the row (j, k).
struct Run
{
  int i0, i1, j, k;
};

/// Union-find over the runs.
class DisjointSets
{
public:
  explicit DisjointSets(std::size_t n)
    : Parent(n)
  {
    std::iota(this->Parent.begin(), this->Parent.end(), 0);
  }
  int Find(int a)
  {
    while (this->Parent[a] != a)
    {
      this->Parent[a] = this->Parent[this->Parent[a]]; // path halving
      a = this->Parent[a];
    }
    return a;
  }
  void Unite(int a, int b) { this->Parent[this->Find(a)] = this->Find(b); }

private:
  std::vector<int> Parent;
};

/// The runs of emitting voxels of each row of `box`, rows in order (row r = (k - lo) * ny +
/// (j - lo) starts at runs[rowStart[r]]).
void CollectRuns(const Volume& rgb, const IndexBox& box, std::vector<Run>& runs, std::vector<std::size_t>& rowStart)
{
  const int ny = box.hi[1] - box.lo[1] + 1;
  rowStart.assign(static_cast<std::size_t>(ny) * (box.hi[2] - box.lo[2] + 1) + 1, 0);
  for (int k = box.lo[2]; k <= box.hi[2]; ++k)
  {
    for (int j = box.lo[1]; j <= box.hi[1]; ++j)
    {
      rowStart[static_cast<std::size_t>(k - box.lo[2]) * ny + (j - box.lo[1])] = runs.size();
      const float* v = rgb.Data().data() + rgb.Offset(box.lo[0], j, k);
      for (int i = box.lo[0]; i <= box.hi[0]; ++i, v += 3)
      {
        if (v[0] == 0.0f && v[1] == 0.0f && v[2] == 0.0f)
        {
          continue;
        }
        if (!runs.empty() && runs.back().j == j && runs.back().k == k && runs.back().i1 == i - 1)
        {
          runs.back().i1 = i;
        }
        else
        {
          runs.push_back({ i, i, j, k });
        }
      }
    }
  }
  rowStart.back() = runs.size();
}

/// Unites each run with the overlapping runs of the row before it (j - 1) and of the slice
/// before it (k - 1): face neighbours.
void UniteNeighbours(const std::vector<Run>& runs, const std::vector<std::size_t>& rowStart, int ny, DisjointSets& sets)
{
  const std::size_t rows = rowStart.size() - 1;
  for (std::size_t r = 0; r < rows; ++r)
  {
    for (const std::size_t before : { r % ny > 0 ? r - 1 : rows, r >= static_cast<std::size_t>(ny) ? r - ny : rows })
    {
      if (before == rows)
      {
        continue;
      }
      std::size_t b = rowStart[before];
      for (std::size_t a = rowStart[r]; a < rowStart[r + 1]; ++a)
      {
        while (b < rowStart[before + 1] && runs[b].i1 < runs[a].i0)
        {
          ++b;
        }
        for (std::size_t c = b; c < rowStart[before + 1] && runs[c].i0 <= runs[a].i1; ++c)
        {
          sets.Unite(static_cast<int>(a), static_cast<int>(c));
        }
      }
    }
  }
}

/// Merges boxes that overlap, or whose joint reach is no bigger than their reaches apart,
/// until no pair is left to merge.
void MergeClusters(std::vector<IndexBox>& boxes, const EmissionReach& reach, const std::array<int, 3>& dims)
{
  auto cost = [&](const IndexBox& box) { return reach.Around(box, dims).VoxelCount(); };
  for (bool merged = true; merged;)
  {
    merged = false;
    for (std::size_t a = 0; a < boxes.size(); ++a)
    {
      for (std::size_t b = a + 1; b < boxes.size();)
      {
        const IndexBox joint = boxes[a].United(boxes[b]);
        if (boxes[a].Overlaps(boxes[b]) || cost(joint) <= cost(boxes[a]) + cost(boxes[b]))
        {
          boxes[a] = joint;
          boxes.erase(boxes.begin() + b);
          merged = true;
          b = a + 1; // the grown box may now meet boxes already passed
        }
        else
        {
          ++b;
        }
      }
    }
  }
}

} // namespace

IndexBox BoundingBox(const std::vector<IndexBox>& boxes)
{
  IndexBox all;
  for (const IndexBox& b : boxes)
  {
    all = all.United(b);
  }
  return all;
}

namespace
{

/// The connected clusters of emission within one box, as bounding boxes.
void ClustersWithin(const Volume& rgb, const IndexBox& box, std::vector<IndexBox>& clusters)
{
  std::vector<Run> runs;
  std::vector<std::size_t> rowStart;
  CollectRuns(rgb, box, runs, rowStart);
  DisjointSets sets(runs.size());
  UniteNeighbours(runs, rowStart, box.hi[1] - box.lo[1] + 1, sets);
  std::vector<int> clusterOf(runs.size(), -1);
  for (std::size_t r = 0; r < runs.size(); ++r)
  {
    int& c = clusterOf[sets.Find(static_cast<int>(r))];
    if (c < 0)
    {
      c = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    const Run& run = runs[r];
    clusters[c] = clusters[c].United({ { run.i0, run.j, run.k }, { run.i1, run.j, run.k } });
  }
}

} // namespace

std::vector<IndexBox> EmittingClusters(const Volume& rgb, const IndexBox& within, const EmissionReach& reach)
{
  return EmittingClusters(rgb, std::vector<IndexBox>{ within }, reach);
}

std::vector<IndexBox> EmittingClusters(
  const Volume& rgb, const std::vector<IndexBox>& within, const EmissionReach& reach)
{
  if (rgb.GetComponents() != 3)
  {
    throw InputError("emission clusters: the emission must have 3 components (RGB)");
  }
  const auto& dims = rgb.GetGeometry().dims;
  std::vector<IndexBox> clusters;
  for (const IndexBox& box : DisjointBoxes(within))
  {
    if (!box.Clipped(dims).Empty())
    {
      ClustersWithin(rgb, box.Clipped(dims), clusters);
    }
  }
  // Scattered voxels of a noisy map would make very many tiny clusters, each with the fixed
  // cost of a sweep: beyond a few hundred, one box around all (what a single box costs).
  if (clusters.size() > 256)
  {
    return { BoundingBox(clusters) };
  }
  // Clusters of neighbouring boxes may touch or overlap: merged here like any others.
  MergeClusters(clusters, reach, dims);
  return clusters;
}

} // namespace neuroglow
