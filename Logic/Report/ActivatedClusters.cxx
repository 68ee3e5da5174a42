#include "ActivatedClusters.h"

#include "InputError.h"
#include "Significance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace neuroglow
{

std::vector<std::vector<std::size_t>> ConnectedComponents(const Geometry& grid, const std::vector<char>& in)
{
  const auto& d = grid.dims;
  const std::size_t nx = d[0], nxy = static_cast<std::size_t>(d[0]) * d[1];
  std::vector<char> seen(in.size(), 0);
  std::vector<std::vector<std::size_t>> components;
  for (std::size_t seed = 0; seed < in.size(); ++seed)
  {
    if (!in[seed] || seen[seed])
    {
      continue;
    }
    std::vector<std::size_t> component{ seed };
    seen[seed] = 1;
    for (std::size_t next = 0; next < component.size(); ++next) // breadth first over face neighbours
    {
      const std::size_t v = component[next];
      const int i = static_cast<int>(v % nx), j = static_cast<int>((v / nx) % d[1]), k = static_cast<int>(v / nxy);
      const int step[6][3] = { { -1, 0, 0 }, { 1, 0, 0 }, { 0, -1, 0 }, { 0, 1, 0 }, { 0, 0, -1 }, { 0, 0, 1 } };
      for (const auto& s : step)
      {
        const int a = i + s[0], b = j + s[1], c = k + s[2];
        if (a < 0 || b < 0 || c < 0 || a >= d[0] || b >= d[1] || c >= d[2])
        {
          continue;
        }
        const std::size_t w = static_cast<std::size_t>(a) + nx * b + nxy * c;
        if (in[w] && !seen[w])
        {
          seen[w] = 1;
          component.push_back(w);
        }
      }
    }
    components.push_back(std::move(component));
  }
  return components;
}

std::vector<ActivatedCluster> FindActivatedClusters(
  const Volume& value, const Volume& pvalue, const PassingVoxels& passing, const Eigen::Matrix4d& fmriToT1)
{
  const Geometry& grid = value.GetGeometry();
  const double voxelMm3 = grid.spacing[0] * grid.spacing[1] * grid.spacing[2];
  const std::size_t nx = grid.dims[0], nxy = nx * grid.dims[1];
  std::vector<ActivatedCluster> clusters;
  for (const auto& component : ConnectedComponents(grid, passing.passes))
  {
    const auto peak = *std::max_element(component.begin(), component.end(),
      [&](std::size_t a, std::size_t b) { return value.Data()[a] < value.Data()[b]; });
    ActivatedCluster c;
    c.voxels = static_cast<long>(component.size());
    c.volumeMm3 = c.voxels * voxelMm3;
    c.peakStatistic = value.Data()[peak];
    c.peakP = pvalue.Data()[peak];
    c.peakIndex = { static_cast<int>(peak % nx), static_cast<int>((peak / nx) % grid.dims[1]),
      static_cast<int>(peak / nxy) };
    c.peakFmriMm = grid.IndexToWorld(Eigen::Vector3d(c.peakIndex[0], c.peakIndex[1], c.peakIndex[2]));
    c.peakT1Mm = (fmriToT1 * c.peakFmriMm.homogeneous()).head<3>();
    clusters.push_back(c);
  }
  std::sort(clusters.begin(), clusters.end(), [](const ActivatedCluster& a, const ActivatedCluster& b) {
    return a.voxels != b.voxels ? a.voxels > b.voxels : a.peakStatistic > b.peakStatistic;
  });
  return clusters;
}

} // namespace neuroglow
