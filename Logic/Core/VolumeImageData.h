#pragma once
// Conversion between Volume and vtkImageData. VTK's image data carries the same geometry
// (origin, spacing and a direction matrix), so a converted volume sits at the same RAS
// world position in a VTK/ParaView scene as `neuroglow info` reports.

#include "Volume.h"

#include <vtkSmartPointer.h>

class vtkImageData;

namespace neuroglow
{

/// A vtkImageData with the volume's geometry and its voxels as float point data `arrayName`.
vtkSmartPointer<vtkImageData> ToImageData(const Volume& volume, const char* arrayName);

/// Copies the image into `target` (shallow structure, deep copy of the voxels).
void ToImageData(const Volume& volume, const char* arrayName, vtkImageData* target);

/// A Volume from the image's active point scalars (any numeric type, converted to float),
/// with the image's geometry. Throws InputError when the image has no point scalars.
Volume FromImageData(vtkImageData* image);

} // namespace neuroglow
