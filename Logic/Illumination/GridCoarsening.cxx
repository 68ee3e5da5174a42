#include "GridCoarsening.h"

#include "InputError.h"

#include <vtkSMPTools.h>

#include <algorithm>

namespace neuroglow
{

Geometry CoarserGrid(const Geometry& fine, int factor)
{
  if (factor < 1)
  {
    throw InputError("LAO: a grid factor must be at least 1");
  }
  Geometry coarse = fine;
  for (int a = 0; a < 3; ++a)
  {
    coarse.dims[a] = (fine.dims[a] + factor - 1) / factor;
    coarse.spacing[a] = fine.spacing[a] * factor;
  }
  const double centre = 0.5 * (factor - 1); // fine index of coarse voxel 0's centre
  const Eigen::Vector3d origin = fine.IndexToWorld(Eigen::Vector3d::Constant(centre));
  coarse.origin = { origin[0], origin[1], origin[2] };
  return coarse;
}

Volume BlockMean(const Volume& fine, const Geometry& coarse, int factor)
{
  const int components = fine.GetComponents();
  Volume out(coarse, components);
  const auto& d = fine.GetGeometry().dims;
  vtkSMPTools::For(0, coarse.dims[2], [&](int k0, int k1) {
    std::vector<double> sum(components);
    for (int K = k0; K < k1; ++K)
    {
      for (int J = 0; J < coarse.dims[1]; ++J)
      {
        for (int I = 0; I < coarse.dims[0]; ++I)
        {
          std::fill(sum.begin(), sum.end(), 0.0);
          int count = 0;
          for (int k = K * factor; k < std::min(d[2], (K + 1) * factor); ++k)
          {
            for (int j = J * factor; j < std::min(d[1], (J + 1) * factor); ++j)
            {
              for (int i = I * factor; i < std::min(d[0], (I + 1) * factor); ++i)
              {
                for (int c = 0; c < components; ++c)
                {
                  sum[c] += fine.At(i, j, k, c);
                }
                ++count;
              }
            }
          }
          for (int c = 0; c < components; ++c)
          {
            out.At(I, J, K, c) = static_cast<float>(sum[c] / count);
          }
        }
      }
    }
  });
  return out;
}

void InterpolateToFiner(const Volume& coarse, int factor, const IndexBox& fineBox, Volume& fine)
{
  if (fineBox.Empty())
  {
    return;
  }
  const auto& dc = coarse.GetGeometry().dims;
  const double centre = 0.5 * (factor - 1);
  vtkSMPTools::For(fineBox.lo[2], fineBox.hi[2] + 1, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
    {
      for (int j = fineBox.lo[1]; j <= fineBox.hi[1]; ++j)
      {
        for (int i = fineBox.lo[0]; i <= fineBox.hi[0]; ++i)
        {
          Eigen::Vector3d p((i - centre) / factor, (j - centre) / factor, (k - centre) / factor);
          for (int a = 0; a < 3; ++a)
          {
            p[a] = std::clamp(p[a], 0.0, static_cast<double>(dc[a] - 1));
          }
          for (int c = 0; c < fine.GetComponents(); ++c)
          {
            fine.At(i, j, k, c) = coarse.SampleIndex(p, c);
          }
        }
      }
    }
  });
}

} // namespace neuroglow
