#include "TransformVolume.h"

#include "InputError.h"
#include "RegistrationViews.h"
#include "Resample.h"

#include <stdexcept>

namespace neuroglow
{

Interpolation ParseInterpolation(const std::string& name)
{
  if (name == "linear")
  {
    return Interpolation::Linear;
  }
  if (name == "sinc")
  {
    return Interpolation::WindowedSinc;
  }
  throw InputError("interpolation '" + name + "': expected linear or sinc");
}

Volume TransformVolume(const Volume& source, const Geometry& target, const Eigen::Matrix4d& targetToSource,
  Interpolation interpolation, float outside)
{
  if (interpolation == Interpolation::Linear)
  {
    return ResampleToGrid(source, target, targetToSource, outside);
  }
  Volume out(target, 1);
  itkbridge::ImageView targetView = ViewOf(out);
  try
  {
    out.Data() = itkbridge::ResampleWindowedSinc(ViewOf(source), targetView, ToAffine(targetToSource), outside);
  }
  catch (const std::runtime_error& failure)
  {
    throw InputError(std::string("windowed-sinc resampling failed: ") + failure.what());
  }
  return out;
}

Volume Realign(const Volume& volume, const Eigen::Matrix4d& motion, Interpolation interpolation)
{
  return TransformVolume(volume, volume.GetGeometry(), motion, interpolation);
}

} // namespace neuroglow
