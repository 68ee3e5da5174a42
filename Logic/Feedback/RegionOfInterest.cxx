#include "RegionOfInterest.h"

#include "InputError.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <numeric>
#include <sstream>

namespace neuroglow
{
namespace
{
std::string Lower(std::string text)
{
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}
} // namespace

RegionOfInterest RegionFromMask(
  const std::string& name, const Volume& mask, const Geometry& fmri, const Eigen::Matrix4d& fmriWorldToMaskWorld)
{
  // fMRI index -> mask index, one matrix; the 27 sample points sit at -1/3, 0, +1/3 of a voxel.
  const Eigen::Matrix4d toMask = mask.GetGeometry().WorldToIndex() * fmriWorldToMaskWorld * fmri.IndexToWorld();
  RegionOfInterest region{ name, {} };
  const auto& d = fmri.dims;
  std::size_t offset = 0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i, ++offset)
      {
        int inside = 0;
        for (int c = 0; c < 27; ++c)
        {
          const Eigen::Vector4d point(i + (c % 3 - 1) / 3.0, j + (c / 3 % 3 - 1) / 3.0, k + (c / 9 - 1) / 3.0, 1.0);
          const Eigen::Vector4d m = toMask * point;
          inside += mask.NearestIndex(m.head<3>()) > 0.5f ? 1 : 0;
        }
        if (2 * inside >= 27)
        {
          region.voxels.push_back(offset);
        }
      }
    }
  }
  if (region.voxels.empty())
  {
    throw InputError("region " + name +
      ": no fMRI voxel is at least half inside its mask (is the mask within the "
      "fMRI field of view, and in the world it was given for?)");
  }
  return region;
}

Volume LabelMask(const Volume& atlas, int label)
{
  Volume mask(atlas.GetGeometry());
  const auto& a = atlas.Data();
  auto& m = mask.Data();
  bool any = false;
  for (std::size_t n = 0; n < a.size(); ++n)
  {
    // Labels are stored as whole numbers; a float file rounds them.
    if (static_cast<int>(a[n] + (a[n] < 0 ? -0.5f : 0.5f)) == label)
    {
      m[n] = 1.0f;
      any = true;
    }
  }
  if (!any)
  {
    throw InputError("atlas label " + std::to_string(label) + " does not occur in the atlas");
  }
  return mask;
}

int AtlasLabelNumber(const std::string& labelListPath, const std::string& name)
{
  std::ifstream in(labelListPath);
  if (!in)
  {
    throw InputError("atlas labels " + labelListPath + ": cannot be read");
  }
  const std::string wanted = Lower(name);
  std::vector<std::string> close;
  std::string line;
  while (std::getline(in, line))
  {
    std::istringstream fields(line);
    int number = 0;
    std::string label;
    if (!(fields >> number >> label))
    {
      continue;
    }
    if (Lower(label) == wanted)
    {
      return number;
    }
    if (Lower(label).find(wanted.substr(0, std::min<std::size_t>(wanted.size(), 5))) != std::string::npos)
    {
      close.push_back(label);
    }
  }
  std::string hint;
  for (std::size_t n = 0; n < close.size() && n < 6; ++n)
  {
    hint += (n ? ", " : "; close: ") + close[n];
  }
  throw InputError("atlas labels " + labelListPath + ": no region named " + name + hint);
}

RegionOfInterest ClusterAt(const std::string& name, const Volume& map, float threshold, const std::array<int, 3>& seed)
{
  const auto& d = map.GetGeometry().dims;
  const auto inGrid = [&](
                        int i, int j, int k) { return i >= 0 && j >= 0 && k >= 0 && i < d[0] && j < d[1] && k < d[2]; };
  if (!inGrid(seed[0], seed[1], seed[2]) || !(std::abs(map.At(seed[0], seed[1], seed[2])) >= threshold))
  {
    throw InputError("region " + name + ": the chosen voxel is not above the map's threshold");
  }
  std::vector<unsigned char> seen(map.Data().size(), 0);
  std::vector<std::array<int, 3>> front{ seed };
  seen[map.Offset(seed[0], seed[1], seed[2])] = 1;
  RegionOfInterest region{ name, {} };
  while (!front.empty())
  {
    const auto v = front.back();
    front.pop_back();
    region.voxels.push_back(map.Offset(v[0], v[1], v[2]));
    static constexpr int Steps[6][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 },
      { 0, 0, -1 } };
    for (const auto& s : Steps)
    {
      const int i = v[0] + s[0], j = v[1] + s[1], k = v[2] + s[2];
      if (inGrid(i, j, k) && !seen[map.Offset(i, j, k)] && std::abs(map.At(i, j, k)) >= threshold)
      {
        seen[map.Offset(i, j, k)] = 1;
        front.push_back({ i, j, k });
      }
    }
  }
  std::sort(region.voxels.begin(), region.voxels.end());
  return region;
}

RegionOfInterest TopFraction(const RegionOfInterest& region, const Volume& map, double fraction)
{
  if (!(fraction > 0.0 && fraction <= 1.0) || region.voxels.empty())
  {
    throw InputError("region " + region.name + ": the dynamic fraction must be in (0, 1] of a non-empty region");
  }
  std::vector<std::size_t> order(region.voxels.size());
  std::iota(order.begin(), order.end(), std::size_t{ 0 });
  const auto& m = map.Data();
  std::stable_sort(order.begin(), order.end(),
    [&](std::size_t a, std::size_t b) { return m[region.voxels[a]] > m[region.voxels[b]]; });
  const auto keep =
    std::max<std::size_t>(1, static_cast<std::size_t>(fraction * static_cast<double>(order.size()) + 0.5));
  RegionOfInterest top{ region.name, {} };
  for (std::size_t n = 0; n < keep; ++n)
  {
    top.voxels.push_back(region.voxels[order[n]]);
  }
  std::sort(top.voxels.begin(), top.voxels.end());
  return top;
}

} // namespace neuroglow
