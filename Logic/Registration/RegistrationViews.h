#pragma once
// Volume and Eigen matrices to and from the plain types of the ITK boundary
// (ItkRegistration.h). Views point into the Volume: keep it alive while they are used.

#include "ItkRegistration.h"
#include "Volume.h"

#include <Eigen/Core>

namespace neuroglow
{

/// A non-owning view of component 0 of a scalar volume, in RAS world mm.
itkbridge::ImageView ViewOf(const Volume& volume);

/// The 3x4 affine as a 4x4 homogeneous matrix, and back.
Eigen::Matrix4d ToMatrix(const itkbridge::Affine3x4& affine);
itkbridge::Affine3x4 ToAffine(const Eigen::Matrix4d& matrix);

} // namespace neuroglow
