#pragma once
// The glow shader's own textures, beside the T1 texture VTK uploads:
//  - light/emission (T1 grid, RGBA float): AE in rgb, AL in a, one fetch per sample;
//  - the activity map (fMRI grid, one float, trilinear), sampled through the fMRI->T1 matrix;
//  - the emission table (N x 1, RGB float): cE = colour x opacity of the emission TF.
// Until something is uploaded each holds one neutral texel (AL = 1, no emission), so every
// sampler always has a texture of its own type bound.

#include "TransferFunction.h"
#include "Volume.h"

#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkWeakPointer.h>

#include <array>
#include <vector>

class vtkOpenGLRenderWindow;
class vtkTextureObject;
class vtkWindow;

namespace neuroglow
{

/// cE = colour x opacity (per mm) of an emission TF at `nodes` values spanning its range;
/// a value x is looked up at texture coordinate x * scaleBias[0] + scaleBias[1] (texel centres).
struct EmissionLookup
{
  std::vector<float> rgb; // nodes x 3
  std::array<double, 2> scaleBias{ 0.0, 0.5 };
  double lo = 0.0, hi = 0.0;

  static EmissionLookup FromTransferFunction(const TransferFunction& tf, int nodes = 1024);
};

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
  /// The activity map; non-finite voxels become `belowRange` (a value that does not glow).
  void UploadActivity(const Volume& activity, float belowRange);
  void UploadEmissionTable(const EmissionLookup& lookup);

  /// Binds the three textures to free units (for one render) and releases them.
  void Activate();
  void Deactivate();
  int LightEmissionUnit() const;
  int ActivityUnit() const;
  int EmissionTableUnit() const;

  void ReleaseGraphicsResources(vtkWindow* window);

private:
  vtkWeakPointer<vtkOpenGLRenderWindow> Context;
  vtkSmartPointer<vtkTextureObject> LightEmission, Activity, EmissionTable;
};

} // namespace neuroglow
