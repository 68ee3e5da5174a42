#include "GlowViewRequest.h"

#include "InputError.h"

#include <vtkColorTransferFunction.h>
#include <vtkPiecewiseFunction.h>
#include <vtkVolumeProperty.h>

#include <algorithm>

namespace neuroglow
{
std::optional<GlowRequest> GlowViewRequest::Changed(const Inputs& in)
{
  if (!in.property)
  {
    throw InputError("glow view: no volume property");
  }
  vtkPiecewiseFunction* opacity = in.property->GetScalarOpacity(0);
  vtkColorTransferFunction* color = in.property->GetRGBTransferFunction(0);
  const double unit = in.property->GetScalarOpacityUnitDistance(0);
  const vtkMTimeType emissionTime = in.emissionColor
    ? std::max(in.emissionColor->GetMTime(), in.emissionOpacity ? in.emissionOpacity->GetMTime() : vtkMTimeType(0))
    : vtkMTimeType(0);
  const bool same = this->Sent && opacity->GetMTime() == this->OpacityTime && color->GetMTime() == this->ColorTime &&
    unit == this->UnitDistance && emissionTime == this->EmissionTime &&
    (in.emissionColor != nullptr) == this->HaveEmission && SameLaoSettings(in.lao, this->Lao) &&
    in.ambientLight == this->AmbientLight && in.ambientEmission == this->AmbientEmission &&
    in.glowOnlyInTissue == this->GlowOnlyInTissue;
  if (same)
  {
    return std::nullopt;
  }
  GlowRequest request;
  request.t1 = TransferFunction::FromFunctions(color, opacity, unit);
  request.haveEmission = in.emissionColor != nullptr;
  if (request.haveEmission)
  {
    request.emission = TransferFunction::FromFunctions(in.emissionColor, in.emissionOpacity, 1.0);
  }
  request.lao = in.lao;
  request.lao.Validate();
  request.ambientLight = in.ambientLight;
  request.ambientEmission = in.ambientEmission;
  request.glowOnlyInTissue = in.glowOnlyInTissue;
  this->Sent = true;
  this->OpacityTime = opacity->GetMTime();
  this->ColorTime = color->GetMTime();
  this->UnitDistance = unit;
  this->EmissionTime = emissionTime;
  this->HaveEmission = request.haveEmission;
  this->Lao = in.lao;
  this->AmbientLight = in.ambientLight;
  this->AmbientEmission = in.ambientEmission;
  this->GlowOnlyInTissue = in.glowOnlyInTissue;
  return request;
}

} // namespace neuroglow
