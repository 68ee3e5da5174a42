#pragma once
// The glow shader's own textures, beside the T1 texture VTK uploads:
//  - light/emission (T1 grid, RGBA float): AE in rgb, AL in a, one fetch per sample;
//  - the emission cE (RGB float) on the box of T1 voxels that may glow: the activity map
//    sampled through the fMRI->T1 matrix and the emission TF once per activity map (on the
//    CPU, the cE that AE integrates), instead of once per ray sample.
// Until something is uploaded each holds one neutral texel (AL = 1, no emission), so every
// sampler always has a texture of its own type bound.

#include "Volume.h"

#include <vtkSmartPointer.h>
#include <vtkWeakPointer.h>

class vtkOpenGLRenderWindow;
class vtkTextureObject;
class vtkWindow;

namespace neuroglow
{

class GlowTextures
{
public:
  GlowTextures();
  ~GlowTextures();
  GlowTextures(const GlowTextures&) = delete;
  GlowTextures& operator=(const GlowTextures&) = delete;

  /// Creates the neutral textures in this context (again after a context change); true
  /// when it did, so everything must be uploaded again.
  bool SetContext(vtkOpenGLRenderWindow* window);

  /// AL (scalar) and AE (RGB, or null for none) on the same grid.
  void UploadLightEmission(const Volume& light, const Volume* glow);
  /// Back to AL = 1 and no AE (LAO off).
  void ClearLightEmission();
  /// cE (RGB) on its box grid; an empty volume uploads "no emission".
  void UploadEmission(const Volume& emission);

  /// Binds the textures to free units (for one render) and releases them.
  void Activate();
  void Deactivate();
  int LightEmissionUnit() const;
  int EmissionUnit() const;

  void ReleaseGraphicsResources(vtkWindow* window);

private:
  vtkWeakPointer<vtkOpenGLRenderWindow> Context;
  vtkSmartPointer<vtkTextureObject> LightEmission, Emission;
};

} // namespace neuroglow
