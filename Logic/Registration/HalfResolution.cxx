#include "HalfResolution.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <vtkSMPTools.h>

namespace neuroglow
{
namespace
{
std::vector<float> GaussianWeights(double sigma)
{
  // Taps to 3 sigma, rounded (the first tap left out is below 2% of the centre's).
  const int radius = std::max(1, static_cast<int>(std::lround(3.0 * sigma)));
  std::vector<float> weight(static_cast<std::size_t>(radius) + 1);
  for (int o = 0; o <= radius; ++o)
  {
    weight[o] = static_cast<float>(std::exp(-0.5 * o * o / (sigma * sigma)));
  }
  return weight;
}

// One output row along i of the pass along i: taps along the row, renormalised at its ends.
void SmoothRow(const float* row, int n, float* target, int outN, const std::vector<float>& weight, int step)
{
  const int radius = static_cast<int>(weight.size()) - 1;
  float full = weight[0];
  for (int o = 1; o <= radius; ++o)
  {
    full += 2.0f * weight[o];
  }
  for (int i = 0; i < outN; ++i)
  {
    const int c = step * i;
    float sum = weight[0] * row[c];
    if (c - radius >= 0 && c + radius < n)
    {
      for (int o = 1; o <= radius; ++o)
      {
        sum += weight[o] * (row[c - o] + row[c + o]);
      }
      target[i] = sum / full;
      continue;
    }
    float weights = weight[0];
    for (int o = 1; o <= radius; ++o)
    {
      if (c - o >= 0)
      {
        sum += weight[o] * row[c - o];
        weights += weight[o];
      }
      if (c + o < n)
      {
        sum += weight[o] * row[c + o];
        weights += weight[o];
      }
    }
    target[i] = sum / weights;
  }
}

// Smooths `in` (dims d) along `axis` with the Gaussian `weight` (taps 0..radius) and keeps
// every `step`-th voxel along it; d[axis] becomes (d[axis] + step - 1) / step. Along j and
// k each output row is a weighted sum of whole input rows (contiguous, so the compiler
// vectorises it); weights are renormalised where the kernel leaves the grid. Output slices
// are shared among the cores (vtkSMPTools).
std::vector<float> SmoothAxis(
  const std::vector<float>& in, std::array<int, 3>& d, const std::vector<float>& weight, int axis, int step)
{
  const int radius = static_cast<int>(weight.size()) - 1;
  const int n = d[axis];
  std::array<int, 3> out = d;
  out[axis] = (n + step - 1) / step;
  std::vector<float> result(static_cast<std::size_t>(out[0]) * out[1] * out[2]);
  const std::size_t rowIn = static_cast<std::size_t>(d[0]), rowOut = static_cast<std::size_t>(out[0]);
  const auto inRow = [&](int j, int k) { return in.data() + rowIn * (j + static_cast<std::size_t>(d[1]) * k); };
  vtkSMPTools::For(0, out[2], [&](vtkIdType kBegin, vtkIdType kEnd) {
    for (int k = static_cast<int>(kBegin); k < static_cast<int>(kEnd); ++k)
    {
      for (int j = 0; j < out[1]; ++j)
      {
        float* target = result.data() + rowOut * (j + static_cast<std::size_t>(out[1]) * k);
        if (axis == 0)
        {
          SmoothRow(inRow(j, k), n, target, out[0], weight, step);
          continue;
        }
        const int centre = step * (axis == 1 ? j : k);
        std::fill(target, target + rowOut, 0.0f);
        float weights = 0.0f;
        for (int o = -radius; o <= radius; ++o)
        {
          const int q = centre + o;
          if (q < 0 || q >= n)
          {
            continue;
          }
          const float* row = axis == 1 ? inRow(q, k) : inRow(j, q);
          const float w = weight[std::abs(o)];
          weights += w;
          for (std::size_t i = 0; i < rowIn; ++i)
          {
            target[i] += w * row[i];
          }
        }
        const float scale = 1.0f / weights;
        for (std::size_t i = 0; i < rowIn; ++i)
        {
          target[i] *= scale;
        }
      }
    }
  });
  d = out;
  return result;
}
} // namespace

namespace
{
Volume Smooth(const Volume& volume, double sigma, int step)
{
  const Geometry& g = volume.GetGeometry();
  std::array<int, 3> dims = g.dims;
  std::vector<float> voxels;
  if (volume.GetComponents() == 1)
  {
    voxels = volume.Data();
  }
  else
  {
    voxels.resize(g.VoxelCount());
    for (std::size_t i = 0; i < voxels.size(); ++i)
    {
      voxels[i] = volume.Data()[i * static_cast<std::size_t>(volume.GetComponents())];
    }
  }
  const std::vector<float> weight = GaussianWeights(sigma);
  for (int axis = 0; axis < 3; ++axis)
  {
    voxels = SmoothAxis(voxels, dims, weight, axis, step);
  }
  Geometry out = g;
  out.dims = dims;
  for (int a = 0; a < 3; ++a)
  {
    out.spacing[a] = step * g.spacing[a];
  }
  Volume result(out);
  result.Data() = std::move(voxels);
  return result;
}
} // namespace

Volume HalfResolution(const Volume& volume)
{
  return Smooth(volume, 1.0, 2);
}

Volume GaussianSmoothed(const Volume& volume, double sigmaVoxels)
{
  return Smooth(volume, sigmaVoxels, 1);
}

} // namespace neuroglow
