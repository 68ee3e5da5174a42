#include "RegistrationViews.h"

#include "InputError.h"

namespace neuroglow
{

itkbridge::ImageView ViewOf(const Volume& volume)
{
  if (volume.GetComponents() != 1)
  {
    throw InputError(
      "registration needs a scalar volume, got " + std::to_string(volume.GetComponents()) + " components per voxel");
  }
  const Geometry& g = volume.GetGeometry();
  itkbridge::ImageView v;
  v.dims = g.dims;
  v.spacing = g.spacing;
  v.origin = g.origin;
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      v.direction[3 * a + b] = g.direction(a, b);
    }
  }
  v.voxels = volume.Data().data();
  return v;
}

Eigen::Matrix4d ToMatrix(const itkbridge::Affine3x4& affine)
{
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      m(r, c) = affine[4 * r + c];
    }
  }
  return m;
}

itkbridge::Affine3x4 ToAffine(const Eigen::Matrix4d& matrix)
{
  itkbridge::Affine3x4 a{};
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      a[4 * r + c] = matrix(r, c);
    }
  }
  return a;
}

} // namespace neuroglow
