#pragma once
// Puts the glow shading into VTK's GPU ray caster through the shader replacement tags of
// a volume's shader property (GLSL in Shaders/*.glsl, compiled in with vtk_encode_string),
// and declares the custom uniforms it reads. VTK declares custom uniforms by their value
// type, so the three texture units are set as ints and their declarations are turned into
// samplers after VTK's own replacements.

class vtkOpenGLShaderProperty;

namespace neuroglow
{

class GlowShaderSource
{
public:
  /// The custom uniforms holding texture units (redeclared as samplers).
  static constexpr const char* LightEmissionSampler = "ng_lightEmission"; // sampler3D: AE rgb, AL a
  static constexpr const char* ActivitySampler = "ng_activity";           // sampler3D: fMRI grid
  static constexpr const char* EmissionTableSampler = "ng_emissionTable"; // sampler2D: N x 1 cE

  /// Adds the replacements to `property` unless it already has them (a property's
  /// replacements are changed only here, so its shader is rebuilt once, not every frame).
  static void Install(vtkOpenGLShaderProperty* property);
  /// True when `property` carries the glow replacements.
  static bool IsInstalled(vtkOpenGLShaderProperty* property);
};

} // namespace neuroglow
