#pragma once
// The glow mapper: VTK's GPU ray caster with NeuroGlow's shading (docs/method.md):
//   A(s) = (AL(s) + AE(s)) c(s) + cE(s), plus Blinn-Phong diffuse/specular from the T1
// gradient (headlight), where c is the T1's classified colour (the volume property, as
// ParaView's editor sets it), AL/AE the local ambient occlusion of the T1 and of the glow and
// cE the activity map's emission (colour x opacity of the emission TF, per mm) at the T1
// voxels that may glow, trilinear in between. Visibility enhancement inside the fMRI field of
// view; clip planes that cut the anatomy only (the glow stays whole) or both.
//
// The mapper computes no lighting: AL, AE and cE come finished in a GlowLight from their one
// owner (the live session's lighting worker, or the representation's own), and the mapper
// uploads what changed and draws. It tells the owner back what it draws with (the T1's
// opacity, the emission TF, the LAO settings: GlowViewRequest), so the owner relights in the
// background, and when a map's glow was first drawn (its textures uploaded, and the frame done).
//
// Structure: GlowTextures uploads the extra textures, GlowShaderSource injects the GLSL (one
// shader per combination of switches), GlowViewRequest builds what is sent back; this class
// binds them around the superclass's render. The volume is rendered as one block (no
// SetPartitions): the extra textures share the T1 texture's coordinates.

#include "GlowLight.h"
#include "GlowShaderSource.h"
#include "GlowTextures.h"
#include "GlowViewRequest.h"
#include "LaoSettings.h"

#include <vtkNew.h>
#include <vtkOpenGLGPUVolumeRayCastMapper.h>
#include <vtkSmartPointer.h>
#include <vtkWeakPointer.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

class vtkCallbackCommand;
class vtkColorTransferFunction;
class vtkPiecewiseFunction;
class vtkRenderWindow;
class vtkShaderProperty;

class vtkNeuroGlowVolumeMapper : public vtkOpenGLGPUVolumeRayCastMapper
{
public:
  static vtkNeuroGlowVolumeMapper* New();
  vtkTypeMacro(vtkNeuroGlowVolumeMapper, vtkOpenGLGPUVolumeRayCastMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The lighting to draw (AL, and the newest map's cE and AE with its field of view), from
  /// its owner; null: no LAO and no glow. The T1 it was computed for must be this input's grid.
  void SetLight(std::shared_ptr<const neuroglow::GlowLight> light);
  std::shared_ptr<const neuroglow::GlowLight> GetLight() const { return this->Light; }

  ///@{
  /// The emission transfer function the view draws the glow with (colour, and opacity; none =
  /// no glow), sent to the lighting's owner, which computes cE and AE through it.
  vtkSetSmartPointerMacro(EmissionColor, vtkColorTransferFunction);
  vtkGetSmartPointerMacro(EmissionColor, vtkColorTransferFunction);
  vtkSetSmartPointerMacro(EmissionOpacity, vtkPiecewiseFunction);
  vtkGetSmartPointerMacro(EmissionOpacity, vtkPiecewiseFunction);
  ///@}

  ///@{
  /// LAO: rays K, radius R (mm), offset a (mm), steps S, and the grid factor of AE (1..4),
  /// sent to the lighting's owner.
  vtkSetClampMacro(LaoRays, int, 1, 4096);
  vtkGetMacro(LaoRays, int);
  vtkSetClampMacro(LaoRadiusMm, double, 0.1, 1000.0);
  vtkGetMacro(LaoRadiusMm, double);
  vtkSetClampMacro(LaoOffsetMm, double, 0.0, 1000.0);
  vtkGetMacro(LaoOffsetMm, double);
  vtkSetClampMacro(LaoSteps, int, 1, 4096);
  vtkGetMacro(LaoSteps, int);
  vtkSetClampMacro(LaoEmissionGrid, int, 1, 4);
  vtkGetMacro(LaoEmissionGrid, int);
  ///@}

  ///@{
  /// Switches: LAO (off: the property's constant ambient), the glow's own LAO (AE; off is
  /// the paper's faster mode), the glow only where the T1's transfer function shows tissue
  /// (GlowRequest::glowOnlyInTissue, on by default), and visibility enhancement.
  vtkSetMacro(AmbientOcclusion, bool);
  vtkGetMacro(AmbientOcclusion, bool);
  vtkBooleanMacro(AmbientOcclusion, bool);
  vtkSetMacro(AmbientEmission, bool);
  vtkGetMacro(AmbientEmission, bool);
  vtkBooleanMacro(AmbientEmission, bool);
  vtkSetMacro(GlowOnlyInTissue, bool);
  vtkGetMacro(GlowOnlyInTissue, bool);
  vtkBooleanMacro(GlowOnlyInTissue, bool);
  vtkSetMacro(VisibilityEnhancement, bool);
  vtkGetMacro(VisibilityEnhancement, bool);
  vtkBooleanMacro(VisibilityEnhancement, bool);
  ///@}

  ///@{
  /// Visibility enhancement: alpha' = alpha * clamp(e / threshold, alpha_min, 1), e the
  /// brightest channel of cE (per mm). The paper used alpha_min = 0.02.
  vtkSetClampMacro(AlphaMin, double, 0.0, 1.0);
  vtkGetMacro(AlphaMin, double);
  vtkSetClampMacro(EmissionThreshold, double, 1e-6, 1e6);
  vtkGetMacro(EmissionThreshold, double);
  ///@}

  ///@{
  /// Clip planes in RAS world (mm), at most 6: each keeps the points x with n.x >= d and
  /// removes the anatomy on the other side; with ClipSignal on it removes the glow too.
  void AddGlowClipPlane(double nx, double ny, double nz, double d);
  void RemoveAllGlowClipPlanes();
  int GetNumberOfGlowClipPlanes() const { return static_cast<int>(this->ClipPlanes.size()); }
  vtkSetMacro(ClipSignal, bool);
  vtkGetMacro(ClipSignal, bool);
  vtkBooleanMacro(ClipSignal, bool);
  ///@}

  ///@{
  /// As ParaView's own volume rendering (vtkSmartVolumeMapper) does: when on (default), the
  /// sample distance adapts to the frame time only in interactive renders (desired update
  /// rate >= 1 per second), and still renders step by half the smallest voxel spacing; when
  /// off, SampleDistance and AutoAdjustSampleDistances apply as set.
  vtkSetMacro(InteractiveAdjustSampleDistances, bool);
  vtkGetMacro(InteractiveAdjustSampleDistances, bool);
  vtkBooleanMacro(InteractiveAdjustSampleDistances, bool);
  ///@}

  void ReleaseGraphicsResources(vtkWindow* window) override;

protected:
  vtkNeuroGlowVolumeMapper();
  ~vtkNeuroGlowVolumeMapper() override;

  /// Sends what the view draws with, uploads what changed, binds the textures, sets the
  /// uniforms, then renders as VTK does.
  void GPURender(vtkRenderer* ren, vtkVolume* vol) override;

private:
  vtkNeuroGlowVolumeMapper(const vtkNeuroGlowVolumeMapper&) = delete;
  void operator=(const vtkNeuroGlowVolumeMapper&) = delete;

  /// False (with an error logged once) when the lighting cannot be drawn with this input;
  /// the frame is then drawn without LAO and glow rather than not at all.
  bool UpdateTextures(vtkVolume* vol);
  /// Tells the lighting's owner what this view draws with, when that changed.
  void SendRequest(vtkVolume* vol);
  void SetUniforms(vtkVolume* vol);
  /// After a frame: tells the owner that the map uploaded for it has been drawn.
  void FrameDone();
  void ObserveFrames(vtkRenderWindow* window);
  void Report(const std::string& problem);

  std::shared_ptr<const neuroglow::GlowLight> Light;
  vtkSmartPointer<vtkColorTransferFunction> EmissionColor;
  vtkSmartPointer<vtkPiecewiseFunction> EmissionOpacity;
  int LaoRays = 32;
  double LaoRadiusMm = 16.0;
  double LaoOffsetMm = 0.4;
  int LaoSteps = 31;
  int LaoEmissionGrid = 2; // as a live session lights (SessionSettings): AE on 2 mm, GPU-interpolated
  bool AmbientOcclusion = true;
  bool AmbientEmission = true;
  bool GlowOnlyInTissue = neuroglow::GlowRequest().glowOnlyInTissue;
  bool VisibilityEnhancement = false;
  double AlphaMin = 0.02;
  double EmissionThreshold = 0.2;
  std::vector<std::array<float, 4>> ClipPlanes;
  bool ClipSignal = false;
  bool InteractiveAdjustSampleDistances = true;

  neuroglow::GlowViewRequest ViewRequest;
  std::weak_ptr<neuroglow::GlowFeedback> RequestedFrom; // the owner last sent the request
  neuroglow::GlowTextures Textures;
  std::shared_ptr<const neuroglow::Volume> Uploaded[neuroglow::GlowTextures::Kinds]; // what the textures hold
  bool UploadAll = false;
  bool HasLight = false, HasGlow = false; // AL / cE uploaded and drawable
  std::string LastProblem;                // the last input problem reported (each is reported once)
  // The map first drawn in this frame, told to its owner when the frame is done.
  long ShownMap = -1, PendingMap = -1;
  neuroglow::GlowFeedback::Clock::time_point PendingUploaded;
  std::weak_ptr<neuroglow::GlowFeedback> PendingOwner;
  vtkWeakPointer<vtkRenderWindow> ObservedWindow;
  vtkNew<vtkCallbackCommand> FrameObserver;
  unsigned long FrameObserverTag = 0;
  vtkWeakPointer<vtkShaderProperty> InstalledOn; // the property carrying InstalledVariant
  neuroglow::GlowVariant InstalledVariant;
};
