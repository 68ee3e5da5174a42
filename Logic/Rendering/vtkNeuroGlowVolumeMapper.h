#pragma once
// The glow mapper: VTK's GPU ray caster with NeuroGlow's shading (method.md):
//   A(s) = (AL(s) + AE(s)) c(s) + cE(s), plus Blinn-Phong diffuse/specular from the T1
// gradient (headlight), where c is the T1's classified colour (the volume property, as
// ParaView's editor sets it), AL/AE the local ambient occlusion of the T1 and of the glow
// (Logic/Illumination, recomputed only when their inputs change) and cE the activity map's
// emission (colour x opacity of the emission TF, per mm), taken in world space through the
// fMRI->T1 matrix at the T1 voxels that may glow, once per activity map (the cE that AE
// integrates), trilinear in between. Visibility enhancement inside the fMRI field of view;
// clip planes that cut the anatomy only (the glow stays whole) or both.
//
// Structure: GlowIllumination keeps AL/AE/cE in step with the inputs, GlowTextures uploads
// the extra textures, GlowShaderSource injects the GLSL (one shader per combination of
// switches); this class binds them around the superclass's render. The volume is rendered
// as one block (no SetPartitions): the extra textures share the T1 texture's coordinates.

#include "GlowIllumination.h"
#include "GlowShaderSource.h"
#include "GlowTextures.h"
#include "LaoSettings.h"

#include <vtkOpenGLGPUVolumeRayCastMapper.h>
#include <vtkSmartPointer.h>
#include <vtkWeakPointer.h>

#include <array>
#include <string>
#include <vector>

class vtkColorTransferFunction;
class vtkImageData;
class vtkMatrix4x4;
class vtkPiecewiseFunction;
class vtkShaderProperty;

class vtkNeuroGlowVolumeMapper : public vtkOpenGLGPUVolumeRayCastMapper
{
public:
  static vtkNeuroGlowVolumeMapper* New();
  vtkTypeMacro(vtkNeuroGlowVolumeMapper, vtkOpenGLGPUVolumeRayCastMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The activity map (fMRI grid, one point scalar per voxel, with its geometry), the matrix
  /// mapping fMRI world to T1 world (RAS mm; none = identity) and the emission transfer
  /// function (colour, and opacity; none = no glow).
  vtkSetSmartPointerMacro(Activity, vtkImageData);
  vtkGetSmartPointerMacro(Activity, vtkImageData);
  vtkSetSmartPointerMacro(FmriToT1, vtkMatrix4x4);
  vtkGetSmartPointerMacro(FmriToT1, vtkMatrix4x4);
  vtkSetSmartPointerMacro(EmissionColor, vtkColorTransferFunction);
  vtkGetSmartPointerMacro(EmissionColor, vtkColorTransferFunction);
  vtkSetSmartPointerMacro(EmissionOpacity, vtkPiecewiseFunction);
  vtkGetSmartPointerMacro(EmissionOpacity, vtkPiecewiseFunction);
  ///@}

  ///@{
  /// LAO: rays K, radius R (mm), offset a (mm), steps S, and the grid factor of AE (1..4).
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
  /// the paper's faster mode), and visibility enhancement.
  vtkSetMacro(AmbientOcclusion, bool);
  vtkGetMacro(AmbientOcclusion, bool);
  vtkBooleanMacro(AmbientOcclusion, bool);
  vtkSetMacro(AmbientEmission, bool);
  vtkGetMacro(AmbientEmission, bool);
  vtkBooleanMacro(AmbientEmission, bool);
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

  /// How many times AL has been computed (a T1 colour-only change must not recompute it).
  int GetAmbientLightComputations() const { return this->Illumination.AmbientLightComputations(); }

  void ReleaseGraphicsResources(vtkWindow* window) override;

protected:
  vtkNeuroGlowVolumeMapper();
  ~vtkNeuroGlowVolumeMapper() override;

  /// Updates AL/AE and the textures, binds them, sets the uniforms, then renders as VTK does.
  void GPURender(vtkRenderer* ren, vtkVolume* vol) override;

private:
  vtkNeuroGlowVolumeMapper(const vtkNeuroGlowVolumeMapper&) = delete;
  void operator=(const vtkNeuroGlowVolumeMapper&) = delete;

  /// False (with an error logged) when the inputs cannot be lit; the frame is then drawn
  /// without LAO and glow rather than not at all.
  bool UpdateIllumination(vtkRenderer* ren, vtkVolume* vol);
  void SetUniforms(vtkVolume* vol, bool lit);

  vtkSmartPointer<vtkImageData> Activity;
  vtkSmartPointer<vtkMatrix4x4> FmriToT1;
  vtkSmartPointer<vtkColorTransferFunction> EmissionColor;
  vtkSmartPointer<vtkPiecewiseFunction> EmissionOpacity;
  int LaoRays = 32;
  double LaoRadiusMm = 16.0;
  double LaoOffsetMm = 0.4;
  int LaoSteps = 31;
  int LaoEmissionGrid = 1;
  bool AmbientOcclusion = true;
  bool AmbientEmission = true;
  bool VisibilityEnhancement = false;
  double AlphaMin = 0.02;
  double EmissionThreshold = 0.2;
  std::vector<std::array<float, 4>> ClipPlanes;
  bool ClipSignal = false;
  bool InteractiveAdjustSampleDistances = true;

  neuroglow::GlowIllumination Illumination;
  neuroglow::GlowTextures Textures;
  bool UploadAll = false;
  std::string LastProblem; // the last input problem reported (each is reported once)
  vtkWeakPointer<vtkShaderProperty> InstalledOn; // the property carrying InstalledVariant
  neuroglow::GlowVariant InstalledVariant;
};
