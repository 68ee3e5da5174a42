#pragma once
// The glow shader's own textures, beside the T1 texture VTK uploads, each from a volume of a
// GlowLight and uploaded only when that changed:
//  - AL (scalar float) on the T1 grid;
//  - AE (RGB float) on its box of the emission grid (the GPU interpolates it, coarser or not);
//  - cE (RGB float) on its box of the T1 grid.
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
  enum Kind
  {
    AmbientLight,    // AL
    AmbientEmission, // AE
    Emission,        // cE
    Kinds
  };

  GlowTextures();
  ~GlowTextures();
  GlowTextures(const GlowTextures&) = delete;
  GlowTextures& operator=(const GlowTextures&) = delete;

  /// Creates the neutral textures in this context (again after a context change); true
  /// when it did, so everything must be uploaded again.
  bool SetContext(vtkOpenGLRenderWindow* window);

  /// Uploads `volume` (AL: 1 component, AE and cE: 3), or the neutral texel for null.
  void Upload(Kind kind, const Volume* volume);

  /// Binds the textures to free units (for one render) and releases them.
  void Activate();
  void Deactivate();
  int Unit(Kind kind) const;

  void ReleaseGraphicsResources(vtkWindow* window);

private:
  vtkWeakPointer<vtkOpenGLRenderWindow> Context;
  vtkSmartPointer<vtkTextureObject> Textures[Kinds];
};

} // namespace neuroglow
