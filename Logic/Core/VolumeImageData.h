#pragma once
// Conversion between Volume and vtkImageData (and between Eigen and VTK 4x4 matrices). VTK's image data carries the
// same geometry (origin, spacing and a direction matrix), so a converted volume sits at the same RAS world position in
// a VTK/ParaView scene as `neuroglow info` reports.

#include "Volume.h"

#include <Eigen/Core>
#include <vtkSmartPointer.h>

class vtkDataArray;
class vtkImageData;
class vtkMatrix4x4;

namespace neuroglow
{

/// A vtkImageData with the volume's geometry and its voxels as float point data `arrayName`.
vtkSmartPointer<vtkImageData> ToImageData(const Volume& volume, const char* arrayName);

/// Copies the image into `target` (shallow structure, deep copy of the voxels).
void ToImageData(const Volume& volume, const char* arrayName, vtkImageData* target);

/// A 4x4 matrix (e.g. fMRI world -> T1 world, RAS mm) between VTK's and Eigen's types.
Eigen::Matrix4d ToEigen(const vtkMatrix4x4* m);
void ToVtkMatrix(const Eigen::Matrix4d& m, vtkMatrix4x4* out);

/// The image's geometry (dims, spacing, origin, direction) without its voxels.
Geometry GeometryOf(vtkImageData* image);

/// A Volume from the image's active point scalars (any numeric type, converted to float),
/// with the image's geometry. Throws InputError when the image has no point scalars.
Volume FromImageData(vtkImageData* image);

/// The same from a chosen point-data array of the image (e.g. the one a mapper renders);
/// throws InputError unless it has one value (tuple) per point.
Volume FromImageData(vtkImageData* image, vtkDataArray* scalars);

} // namespace neuroglow
