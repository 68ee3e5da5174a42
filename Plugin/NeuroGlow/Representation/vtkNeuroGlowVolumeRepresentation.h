#pragma once
// ParaView's "NeuroGlow Volume" representation: ParaView's image volume representation
// with the glow mapper (Logic/Rendering) in place of the stock one. Glue only: each
// setter forwards to the mapper; the T1's colour and opacity come from ParaView's usual
// editor (the volume property), the activity map from the second input, the emission
// transfer function from a ParaView lookup table (edited in the colour-map editor).
// The activity is taken in this process: builtin sessions (the GUI, pvbatch, pvpython).

#include "NeuroGlowRepresentationModule.h" // for export macro

#include <vtkImageVolumeRepresentation.h>
#include <vtkSmartPointer.h>

class vtkImageData;
class vtkMatrix4x4;
class vtkNeuroGlowVolumeMapper;
class vtkScalarsToColors;

class NEUROGLOWREPRESENTATION_EXPORT vtkNeuroGlowVolumeRepresentation : public vtkImageVolumeRepresentation
{
public:
  static vtkNeuroGlowVolumeRepresentation* New();
  vtkTypeMacro(vtkNeuroGlowVolumeRepresentation, vtkImageVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// fMRI world -> T1 world (RAS mm), 16 numbers row by row.
  void SetFmriToT1Matrix(const double elements[16]);
  /// The emission transfer function: the colours of `lut` and, if it has one, its
  /// scalar opacity function (a ParaView lookup table has both).
  void SetEmissionLookupTable(vtkScalarsToColors* lut);

  void SetAmbientOcclusion(int on);
  void SetAmbientEmission(int on);
  void SetVisibilityEnhancement(int on);
  void SetAlphaMin(double alphaMin);
  void SetEmissionThreshold(double perMm);
  void SetLaoRays(int rays);
  void SetLaoRadiusMm(double mm);
  void SetLaoOffsetMm(double mm);
  void SetLaoSteps(int steps);
  void SetLaoEmissionGrid(int factor);
  /// One clip plane (n, d in RAS mm: keeps n.x >= d) when enabled; ClipSignal cuts the glow too.
  void SetGlowClip(int on);
  void SetGlowClipPlane(double nx, double ny, double nz, double d);
  void SetClipSignal(int on);

  /// How many times AL has been computed (tests: an opacity edit recomputes it, a colour edit not).
  int GetAmbientLightComputations();

protected:
  vtkNeuroGlowVolumeRepresentation();
  ~vtkNeuroGlowVolumeRepresentation() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector) override;

private:
  vtkNeuroGlowVolumeRepresentation(const vtkNeuroGlowVolumeRepresentation&) = delete;
  void operator=(const vtkNeuroGlowVolumeRepresentation&) = delete;

  vtkNeuroGlowVolumeMapper* GlowMapper();
  void UpdateClipPlane();

  vtkSmartPointer<vtkImageData> Activity;
  vtkMTimeType ActivitySeen = 0;
  vtkSmartPointer<vtkMatrix4x4> FmriToT1;
  bool ClipOn = false;
  double ClipPlane[4] = { 0.0, 0.0, -1.0, 0.0 };
};
