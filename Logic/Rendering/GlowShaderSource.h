#pragma once
// Puts the glow shading into VTK's GPU ray caster through the shader replacement tags of
// a volume's shader property (GLSL in Shaders/*.glsl, compiled in with vtk_encode_string).
// Each combination of switches is its own shader (GlowVariant, written as NG_* defines):
// Mesa's software rasteriser pays for code in untaken branches, so a mode must not carry
// the code of the others. VTK declares custom uniforms by their value type, so the two
// texture units are set as ints and their declarations are turned into samplers after
// VTK's own replacements.

#include <string>

class vtkOpenGLShaderProperty;

namespace neuroglow
{

/// Which parts of the glow shading a shader contains.
struct GlowVariant
{
  bool activity = false;   // emission from the activity map (cE)
  bool lao = false;        // ambient from AL + AE (else the constant ambient)
  bool shade = false;      // Blinn-Phong diffuse and specular from the T1 gradient
  bool visibility = false; // visibility enhancement (needs activity)
  bool clip = false;       // clip planes
  bool clipSignal = false; // ... cutting the glow too

  bool operator==(const GlowVariant& o) const
  {
    return activity == o.activity && lao == o.lao && shade == o.shade && visibility == o.visibility && clip == o.clip &&
      clipSignal == o.clipSignal;
  }
  bool operator!=(const GlowVariant& o) const { return !(*this == o); }
  /// The NG_* preprocessor lines of this variant.
  std::string Defines() const;
};

class GlowShaderSource
{
public:
  /// The custom uniforms holding texture units (redeclared as samplers).
  static constexpr const char* AmbientLightSampler = "ng_ambientLight";       // sampler3D: AL (r), T1 grid
  static constexpr const char* AmbientEmissionSampler = "ng_ambientEmission"; // sampler3D: AE (rgb), its box
  static constexpr const char* EmissionSampler = "ng_emission";               // sampler3D: cE (rgb), its box

  /// Sets the replacements of `variant` on `property` (replacing those of another variant;
  /// the property's shader is then rebuilt once).
  static void Install(vtkOpenGLShaderProperty* property, const GlowVariant& variant);
};

} // namespace neuroglow
