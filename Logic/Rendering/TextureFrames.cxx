#include "TextureFrames.h"

#include <Eigen/LU>

namespace neuroglow
{

Eigen::Matrix4d TextureToIndex(const Geometry& grid)
{
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int a = 0; a < 3; ++a)
  {
    m(a, a) = grid.dims[a];
    m(a, 3) = -0.5;
  }
  return m;
}

Eigen::Matrix4d TextureToWorld(const Geometry& grid)
{
  return grid.IndexToWorld() * TextureToIndex(grid);
}

Eigen::Matrix4d T1TextureToActivityTexture(const Geometry& t1, const Geometry& fmri, const Eigen::Matrix4d& fmriToT1)
{
  return TextureToIndex(fmri).inverse() * fmri.WorldToIndex() * fmriToT1.inverse() * TextureToWorld(t1);
}

void ToColumnMajor(const Eigen::Matrix4d& m, float out[16])
{
  for (int c = 0; c < 4; ++c)
  {
    for (int r = 0; r < 4; ++r)
    {
      out[4 * c + r] = static_cast<float>(m(r, c));
    }
  }
}

} // namespace neuroglow
