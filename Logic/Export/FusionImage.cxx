#include "FusionImage.h"

#include "InputError.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace neuroglow
{

Volume ResampleNearest(
  const Volume& source, const Geometry& target, const Eigen::Matrix4d& targetToSource, float outside)
{
  Volume out(target, source.GetComponents());
  const Eigen::Matrix4d toSourceIndex = source.GetGeometry().WorldToIndex() * targetToSource * target.IndexToWorld();
  const auto& d = target.dims;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        const Eigen::Vector3d ijk = (toSourceIndex * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
        for (int c = 0; c < source.GetComponents(); ++c)
        {
          out.At(i, j, k, c) = source.NearestIndex(ijk, c, outside);
        }
      }
    }
  }
  return out;
}

Volume FuseOnT1(const Volume& t1, const Volume& mapOnT1)
{
  if (!t1.GetGeometry().SameGrid(mapOnT1.GetGeometry()))
  {
    throw InputError("fusion: the map is not on the T1 grid");
  }
  const float robust = RobustMaximum(t1.Data()); // the grey scale's white, as the slice mosaic's
  const float white = robust > 0.0f ? robust : 1.0f;
  float lowest = std::numeric_limits<float>::max(), highest = 0.0f;
  for (float v : mapOnT1.Data())
  {
    if (v != 0.0f && std::isfinite(v))
    {
      lowest = std::min(lowest, std::abs(v));
      highest = std::max(highest, std::abs(v));
    }
  }
  const float span = highest > lowest ? highest - lowest : 1.0f;
  Volume rgb(t1.GetGeometry(), 3);
  auto& out = rgb.Data();
  for (std::size_t v = 0; v < t1.Data().size(); ++v)
  {
    const float m = mapOnT1.Data()[v];
    if (m != 0.0f && std::isfinite(m))
    {
      const float f = std::round(255.0f * std::clamp((std::abs(m) - lowest) / span, 0.0f, 1.0f));
      out[3 * v] = m > 0.0f ? 255.0f : 0.0f;
      out[3 * v + 1] = f;
      out[3 * v + 2] = m > 0.0f ? 0.0f : 255.0f;
    }
    else
    {
      const float grey = std::round(255.0f * std::clamp(t1.Data()[v] / white, 0.0f, 1.0f));
      std::fill_n(out.begin() + 3 * static_cast<std::ptrdiff_t>(v), 3, grey);
    }
  }
  return rgb;
}

} // namespace neuroglow
