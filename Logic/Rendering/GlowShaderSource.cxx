#include "GlowShaderSource.h"

#include "GlowDeclarations.h"
#include "GlowShading.h"

#include <vtkOpenGLShaderProperty.h>

#include <string>

namespace neuroglow
{

namespace
{
constexpr const char* DeclarationsTag = "//VTK::Shading::Dec";
constexpr const char* ImplementationTag = "//VTK::Shading::Impl";

std::string IntDeclaration(const char* name)
{
  return std::string("uniform int ") + name + ";";
}
} // namespace

bool GlowShaderSource::IsInstalled(vtkOpenGLShaderProperty* property)
{
  const auto replacements = property->GetAllShaderReplacements();
  for (const auto& r : replacements)
  {
    if (r.first.ShaderType == vtkShader::Fragment && r.first.OriginalValue == ImplementationTag)
    {
      return true;
    }
  }
  return false;
}

void GlowShaderSource::Install(vtkOpenGLShaderProperty* property)
{
  if (!property || IsInstalled(property))
  {
    return;
  }
  // Before VTK's replacements: our declarations keep VTK's tag first so VTK still fills it.
  property->AddFragmentShaderReplacement(DeclarationsTag, true, GlowDeclarations, false);
  property->AddFragmentShaderReplacement(ImplementationTag, true, GlowShading, false);
  // After VTK's: the int declarations of the texture units become samplers.
  property->AddFragmentShaderReplacement(IntDeclaration(LightEmissionSampler), false,
    std::string("uniform sampler3D ") + LightEmissionSampler + ";", false);
  property->AddFragmentShaderReplacement(IntDeclaration(ActivitySampler), false,
    std::string("uniform sampler3D ") + ActivitySampler + ";", false);
  property->AddFragmentShaderReplacement(IntDeclaration(EmissionTableSampler), false,
    std::string("uniform sampler2D ") + EmissionTableSampler + ";", false);
}

} // namespace neuroglow
