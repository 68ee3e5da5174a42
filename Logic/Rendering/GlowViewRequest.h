#pragma once
// What a glow view draws with, as the GlowRequest its lighting's owner lights for: the T1's
// opacity and unit distance (the volume property, as ParaView's editor sets them), the
// emission transfer function, the LAO settings and switches. Built again only when one of
// them changed (VTK modification times for the functions, values for the rest), so the owner
// hears of a change once, not on every frame.

#include "GlowLight.h"

#include <vtkType.h>

#include <optional>

class vtkColorTransferFunction;
class vtkPiecewiseFunction;
class vtkVolumeProperty;

namespace neuroglow
{

class GlowViewRequest
{
public:
  struct Inputs
  {
    vtkVolumeProperty* property = nullptr;             // the T1's (component 0)
    vtkColorTransferFunction* emissionColor = nullptr; // none: nothing glows
    vtkPiecewiseFunction* emissionOpacity = nullptr;   // none: the emission is opaque
    LaoSettings lao;
    bool ambientLight = true;
    bool ambientEmission = true;
    bool glowOnlyInTissue = true; // GlowRequest::glowOnlyInTissue
  };

  /// The request when something in `inputs` changed since the last call (or Reset()), else
  /// nothing. Throws InputError on unusable inputs (e.g. a non-positive unit distance).
  std::optional<GlowRequest> Changed(const Inputs& inputs);
  /// The next Changed() builds the request whatever changed (a new owner must hear it all).
  void Reset() { this->Sent = false; }

private:
  bool Sent = false;
  vtkMTimeType OpacityTime = 0, ColorTime = 0, EmissionTime = 0;
  double UnitDistance = 0.0;
  bool HaveEmission = false;
  LaoSettings Lao;
  bool AmbientLight = true, AmbientEmission = true, GlowOnlyInTissue = true;
};

} // namespace neuroglow
