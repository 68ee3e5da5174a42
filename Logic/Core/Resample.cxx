#include "Resample.h"

#include <vtkSMPTools.h>

namespace neuroglow
{

Volume ResampleToGrid(
  const Volume& source, const Geometry& target, const Eigen::Matrix4d& targetToSource, float outside)
{
  const int components = source.GetComponents();
  Volume out(target, components);
  // target index -> source index, one affine map.
  const Eigen::Matrix4d m = source.GetGeometry().WorldToIndex() * targetToSource * target.IndexToWorld();
  const auto& d = target.dims;
  vtkSMPTools::For(0, static_cast<vtkIdType>(d[1]) * d[2], [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType row = begin; row < end; ++row)
    {
      const int j = static_cast<int>(row % d[1]), k = static_cast<int>(row / d[1]);
      for (int i = 0; i < d[0]; ++i)
      {
        const Eigen::Vector3d ijk = (m * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
        for (int c = 0; c < components; ++c)
        {
          out.At(i, j, k, c) = source.SampleIndex(ijk, c, outside);
        }
      }
    }
  });
  return out;
}

} // namespace neuroglow
