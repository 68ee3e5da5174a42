#pragma once
// ParaView's "NeuroGlow Volume" representation: ParaView's image volume representation
// with the glow mapper (Logic/Rendering) in place of the stock one. Glue only: each
// setter forwards to the mapper; the T1's colour and opacity come from ParaView's usual
// editor (the volume property), the activity map from the second input, the emission
// transfer function from a ParaView lookup table (edited in the colour-map editor).
// The lighting (AL, cE, AE) has one owner: a live session's map (vtkNeuroGlowMap) brings
// the session's; any other activity map (or none) is lit by this representation's own
// ImageGlowLighting, on a thread of its own. Either way the mapper only uploads and draws,
// and the previous lighting stays on screen while a new one is computed. A session's map also
// brings the T1 the session lit (the brain alone when it extracted the brain): on the same
// grid as the first input, that T1's voxels are drawn in place of the input's, so what is
// lit is what is shown and the scalp does not hide the glow.
// The activity and the lighting are taken in this process: the frame is drawn where the
// data is (the server, when connected to a pvserver; with MPI, the first process, which
// holds the whole T1: RefuseSplitT1).

#include "NeuroGlowRepresentationModule.h" // for export macro

#include <vtkImageVolumeRepresentation.h>
#include <vtkSmartPointer.h>

#include <memory>
#include <string>

class vtkDataArray;
class vtkImageData;
class vtkMatrix4x4;
class vtkNeuroGlowVolumeMapper;
class vtkScalarsToColors;
namespace neuroglow
{
struct GlowLight;
class ImageGlowLighting;
class Volume;
} // namespace neuroglow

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
  void SetGlowOnlyInTissue(int on);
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

  /// How many times the lighting drawn has had its AL computed (tests: an opacity edit
  /// recomputes it, a colour edit not).
  int GetAmbientLightComputations();
  /// Waits (at most 120 s, then warns) until this representation's own lighting has nothing
  /// left to compute (a session's lighting is the session's to wait for). Scripts call it
  /// (a command property) before a render that must show the finished lighting.
  void WaitForLighting();
  /// 1 when a newer lighting than the one drawn is ready (the view should render).
  int GetLightingToDraw();
  /// With several server processes (MPI), how this process draws: whole, or nothing and why.
  const char* GetRenderingNote() const { return this->RenderingNote.c_str(); }

  vtkTypeBool ProcessViewRequest(
    vtkInformationRequestKey* request, vtkInformation* inInfo, vtkInformation* outInfo) override;

protected:
  vtkNeuroGlowVolumeRepresentation();
  ~vtkNeuroGlowVolumeRepresentation() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(
    vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector) override;

private:
  vtkNeuroGlowVolumeRepresentation(const vtkNeuroGlowVolumeRepresentation&) = delete;
  void operator=(const vtkNeuroGlowVolumeRepresentation&) = delete;

  vtkNeuroGlowVolumeMapper* GlowMapper();
  void UpdateClipPlane();

  /// The lighting to draw now: the session's, or this representation's own.
  std::shared_ptr<const neuroglow::GlowLight> LightToDraw();

  vtkSmartPointer<vtkImageData> Activity;
  vtkMTimeType ActivitySeen = 0;
  std::shared_ptr<const neuroglow::GlowLight> SessionLight;  // brought by a vtkNeuroGlowMap
  std::unique_ptr<neuroglow::ImageGlowLighting> OwnLighting; // made when there is no session's
  vtkSmartPointer<vtkMatrix4x4> FmriToT1;
  /// The session's T1 (from its map) drawn in place of the input's voxels: converted once per T1.
  void DrawSessionT1();
  std::shared_ptr<const neuroglow::Volume> SessionT1;
  std::shared_ptr<const neuroglow::Volume> SessionT1Converted;
  std::shared_ptr<const neuroglow::Volume> SessionT1Refused; // not on the input's grid (warned)
  vtkSmartPointer<vtkDataArray> SessionT1Voxels;
  /// True (and the T1 not drawn) when it arrives split across MPI processes; RenderingNote says so.
  bool RefuseSplitT1(vtkInformation* inInfo);
  std::string RenderingNote;
  bool SplitRefused = false; // said once
  bool ClipOn = false;
  double ClipPlane[4] = { 0.0, 0.0, -1.0, 0.0 };
};
