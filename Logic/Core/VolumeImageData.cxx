#include "VolumeImageData.h"

#include "InputError.h"

#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>

#include <algorithm>

namespace neuroglow
{

void ToImageData(const Volume& volume, const char* arrayName, vtkImageData* target)
{
  const Geometry& g = volume.GetGeometry();
  target->Initialize();
  target->SetDimensions(g.dims[0], g.dims[1], g.dims[2]);
  target->SetSpacing(g.spacing[0], g.spacing[1], g.spacing[2]);
  target->SetOrigin(g.origin[0], g.origin[1], g.origin[2]);
  double direction[9];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      direction[3 * r + c] = g.direction(r, c);
    }
  }
  target->SetDirectionMatrix(direction);

  vtkNew<vtkFloatArray> voxels;
  voxels->SetName(arrayName);
  voxels->SetNumberOfComponents(volume.GetComponents());
  voxels->SetNumberOfTuples(static_cast<vtkIdType>(g.VoxelCount()));
  std::copy(volume.Data().begin(), volume.Data().end(), voxels->GetPointer(0));
  target->GetPointData()->SetScalars(voxels);
}

vtkSmartPointer<vtkImageData> ToImageData(const Volume& volume, const char* arrayName)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  ToImageData(volume, arrayName, image);
  return image;
}

Eigen::Matrix4d ToEigen(const vtkMatrix4x4* m)
{
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      e(r, c) = m->GetElement(r, c);
    }
  }
  return e;
}

void ToVtkMatrix(const Eigen::Matrix4d& m, vtkMatrix4x4* out)
{
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      out->SetElement(r, c, m(r, c));
    }
  }
}

Geometry GeometryOf(vtkImageData* image)
{
  Geometry g;
  int dims[3];
  image->GetDimensions(dims);
  const double* spacing = image->GetSpacing();
  const double* origin = image->GetOrigin();
  const double* direction = image->GetDirectionMatrix()->GetData();
  for (int a = 0; a < 3; ++a)
  {
    g.dims[a] = dims[a];
    g.spacing[a] = spacing[a];
    g.origin[a] = origin[a];
    for (int b = 0; b < 3; ++b)
    {
      g.direction(a, b) = direction[3 * a + b];
    }
  }
  return g;
}

Volume FromImageData(vtkImageData* image)
{
  vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
  if (!scalars)
  {
    throw InputError("image has no point scalars");
  }
  return FromImageData(image, scalars);
}

Volume FromImageData(vtkImageData* image, vtkDataArray* scalars)
{
  if (!image || !scalars || scalars->GetNumberOfTuples() != image->GetNumberOfPoints())
  {
    throw InputError("image: the array to read needs one value per point");
  }
  const Geometry g = GeometryOf(image);
  const int components = scalars->GetNumberOfComponents();
  Volume volume(g, components);
  auto& out = volume.Data();
  const vtkIdType tuples = scalars->GetNumberOfTuples();
  for (vtkIdType t = 0; t < tuples; ++t)
  {
    for (int c = 0; c < components; ++c)
    {
      out[static_cast<std::size_t>(t) * components + c] = static_cast<float>(scalars->GetComponent(t, c));
    }
  }
  return volume;
}

} // namespace neuroglow
