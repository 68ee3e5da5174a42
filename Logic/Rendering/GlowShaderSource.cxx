#include "GlowShaderSource.h"

#include "GlowDeclarations.h"
#include "GlowShading.h"
#include "GlowUniformsInUse.h"

#include <vtkOpenGLShaderProperty.h>

namespace neuroglow
{

namespace
{
std::string Define(const char* name, bool on)
{
  return std::string("#define ") + name + (on ? " 1\n" : " 0\n");
}

std::string IntDeclaration(const char* name)
{
  return std::string("uniform int ") + name + ";";
}
} // namespace

std::string GlowVariant::Defines() const
{
  return Define("NG_ACTIVITY", this->activity) + Define("NG_LAO", this->lao) + Define("NG_SHADE", this->shade) +
    Define("NG_VISIBILITY", this->visibility) + Define("NG_CLIP", this->clip) +
    Define("NG_CLIP_SIGNAL", this->clipSignal);
}

void GlowShaderSource::Install(vtkOpenGLShaderProperty* property, const GlowVariant& variant)
{
  if (!property)
  {
    return;
  }
  // Before VTK's replacements; our text keeps VTK's tags first so VTK still fills them.
  property->AddFragmentShaderReplacement("//VTK::Shading::Dec", true, variant.Defines() + GlowDeclarations, false);
  property->AddFragmentShaderReplacement("//VTK::Shading::Impl", true, GlowShading, false);
  property->AddFragmentShaderReplacement("//VTK::Shading::Init", true,
    "//VTK::Shading::Init\n  ngStepMm = length(g_dirStep * ng_textureExtentMm);\n"
    "  ngViewDirection = normalize(g_dirStep * ng_textureExtentMm);\n",
    false);
  property->AddFragmentShaderReplacement(
    "//VTK::Shading::Exit", true, std::string("//VTK::Shading::Exit\n") + GlowUniformsInUse, false);
  // After VTK's: the int declarations of the texture units become samplers.
  for (const char* sampler : { AmbientLightSampler, AmbientEmissionSampler, EmissionSampler })
  {
    property->AddFragmentShaderReplacement(
      IntDeclaration(sampler), false, std::string("uniform sampler3D ") + sampler + ";", false);
  }
}

} // namespace neuroglow
