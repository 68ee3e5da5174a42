#include "vtkNeuroGlowVolumeMapper.h"

#include "GlowShaderSource.h"
#include "TextureFrames.h"
#include "VolumeImageData.h"

#include <vtkColorTransferFunction.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkObjectFactory.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkOpenGLShaderProperty.h>
#include <vtkPiecewiseFunction.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUniforms.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <algorithm>
#include <stdexcept>

vtkStandardNewMacro(vtkNeuroGlowVolumeMapper);

// VTK renders the volume as one block unless told to partition it (SetPartitions); the glow
// textures rely on that: they share the T1 texture's coordinates (g_dataPos), which VTK
// makes block-local in partitioned rendering. Partitions are therefore never set here.
vtkNeuroGlowVolumeMapper::vtkNeuroGlowVolumeMapper() = default;

vtkNeuroGlowVolumeMapper::~vtkNeuroGlowVolumeMapper() = default;

void vtkNeuroGlowVolumeMapper::AddGlowClipPlane(double nx, double ny, double nz, double d)
{
  if (this->ClipPlanes.size() >= 6)
  {
    vtkErrorMacro(<< "at most 6 clip planes; plane ignored");
    return;
  }
  this->ClipPlanes.push_back(
    { static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz), static_cast<float>(d) });
  this->Modified();
}

void vtkNeuroGlowVolumeMapper::RemoveAllGlowClipPlanes()
{
  if (!this->ClipPlanes.empty())
  {
    this->ClipPlanes.clear();
    this->Modified();
  }
}

void vtkNeuroGlowVolumeMapper::ReleaseGraphicsResources(vtkWindow* window)
{
  this->Textures.ReleaseGraphicsResources(window);
  this->Superclass::ReleaseGraphicsResources(window);
}

bool vtkNeuroGlowVolumeMapper::UpdateIllumination(vtkRenderer*, vtkVolume* vol)
{
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInput());
  int cellFlag = 0;
  vtkDataArray* scalars = input ? vtkAbstractMapper::GetScalars(input, this->ScalarMode, this->ArrayAccessMode,
                                    this->ArrayId, this->ArrayName, cellFlag)
                                : nullptr;
  if (!scalars || cellFlag != 0)
  {
    const std::string problem = "the T1 must be point scalars";
    if (this->LastProblem != problem)
    {
      this->LastProblem = problem;
      vtkErrorMacro(<< "NeuroGlow: " << problem << "; drawing without LAO and glow");
    }
    return false;
  }
  neuroglow::GlowIllumination::Inputs in;
  in.t1 = input;
  in.t1Scalars = scalars;
  in.property = vol->GetProperty();
  in.activity = this->Activity;
  in.fmriToT1 = this->FmriToT1;
  in.emissionColor = this->EmissionColor;
  in.emissionOpacity = this->EmissionOpacity;
  in.settings.rays = this->LaoRays;
  in.settings.radiusMm = this->LaoRadiusMm;
  in.settings.offsetMm = this->LaoOffsetMm;
  in.settings.steps = this->LaoSteps;
  in.settings.emissionGridFactor = this->LaoEmissionGrid;
  in.ambientOcclusion = this->AmbientOcclusion;
  in.ambientEmission = this->AmbientEmission;
  try
  {
    auto changes = this->Illumination.Update(in);
    if (this->UploadAll)
    {
      changes.lightEmission = changes.emission = true;
      this->UploadAll = false;
    }
    if (changes.lightEmission)
    {
      if (this->AmbientOcclusion)
      {
        this->Textures.UploadLightEmission(this->Illumination.AmbientLight(), this->Illumination.AmbientEmission());
      }
      else
      {
        this->Textures.ClearLightEmission();
      }
    }
    if (changes.emission)
    {
      this->Textures.UploadEmission(this->Illumination.EmissionOnT1Box());
    }
  }
  catch (const std::exception& e)
  {
    // Once per distinct problem, not on every frame; the next good frame uploads everything
    // (this one may have stopped half way).
    if (this->LastProblem != e.what())
    {
      this->LastProblem = e.what();
      vtkErrorMacro(<< "NeuroGlow: " << e.what() << "; drawing without LAO and glow");
    }
    this->UploadAll = true;
    return false;
  }
  this->LastProblem.clear();
  return true;
}

void vtkNeuroGlowVolumeMapper::SetUniforms(vtkVolume* vol, bool lit)
{
  vtkUniforms* u = vol->GetShaderProperty()->GetFragmentCustomUniforms();
  vtkVolumeProperty* property = vol->GetProperty();
  const neuroglow::Geometry t1 = neuroglow::GeometryOf(vtkImageData::SafeDownCast(this->GetInput()));

  u->SetUniformi(neuroglow::GlowShaderSource::LightEmissionSampler, this->Textures.LightEmissionUnit());
  u->SetUniformi(neuroglow::GlowShaderSource::EmissionSampler, this->Textures.EmissionUnit());

  const bool glow = lit && this->Illumination.HasActivity();
  // Without LAO: the constant ambient when shaded, the plain colour when not (as VTK draws).
  u->SetUniformf("ng_ambient", property->GetShade(0) ? static_cast<float>(property->GetAmbient(0)) : 1.0f);
  u->SetUniformf("ng_diffuse", static_cast<float>(property->GetDiffuse(0)));
  u->SetUniformf("ng_specular", static_cast<float>(property->GetSpecular(0)));
  u->SetUniformf("ng_specularPower", static_cast<float>(property->GetSpecularPower(0)));
  u->SetUniformf("ng_alphaMin", static_cast<float>(this->AlphaMin));
  u->SetUniformf("ng_emissionThreshold", static_cast<float>(this->EmissionThreshold));

  float extent[3], texel[3], voxel[3], texMin[3], texMax[3];
  for (int a = 0; a < 3; ++a)
  {
    extent[a] = static_cast<float>(t1.dims[a] * t1.spacing[a]);
    texel[a] = 1.0f / static_cast<float>(t1.dims[a]);
    voxel[a] = static_cast<float>(t1.spacing[a]);
  }
  u->SetUniform3f("ng_textureExtentMm", extent);
  u->SetUniform3f("ng_texelStep", texel);
  u->SetUniform3f("ng_voxelMm", voxel);

  // The T1 texture box that may glow, and T1 texture -> cE box texture coordinates
  // (voxel i of the T1 is voxel i - lo of the box: t_box = (t N - lo) / M).
  float emitMin[3] = { 1.0f, 1.0f, 1.0f }, emitMax[3] = { 0.0f, 0.0f, 0.0f };
  float boxScale[3] = { 1.0f, 1.0f, 1.0f }, boxOffset[3] = { 0.0f, 0.0f, 0.0f };
  const neuroglow::IndexBox& box = this->Illumination.EmittingVoxels();
  if (glow && !box.Empty())
  {
    for (int a = 0; a < 3; ++a)
    {
      const double m = box.hi[a] - box.lo[a] + 1;
      emitMin[a] = static_cast<float>((box.lo[a] - 0.5) / t1.dims[a]);
      emitMax[a] = static_cast<float>((box.hi[a] + 1.5) / t1.dims[a]);
      boxScale[a] = static_cast<float>(t1.dims[a] / m);
      boxOffset[a] = static_cast<float>(-box.lo[a] / m);
    }
  }
  u->SetUniform3f("ng_emittingMin", emitMin);
  u->SetUniform3f("ng_emittingMax", emitMax);
  u->SetUniform3f("ng_emissionScale", boxScale);
  u->SetUniform3f("ng_emissionOffset", boxOffset);

  float matrix[16];
  neuroglow::ToColumnMajor(neuroglow::TextureToWorld(t1), matrix);
  u->SetUniformMatrix4x4("ng_textureToWorld", matrix);
  Eigen::Matrix4d toActivity = Eigen::Matrix4d::Identity();
  for (int a = 0; a < 3; ++a)
  {
    texMin[a] = 0.0f;
    texMax[a] = 1.0f;
  }
  if (glow)
  {
    const neuroglow::Geometry& fmri = this->Illumination.ActivityMap().GetGeometry();
    toActivity = neuroglow::T1TextureToActivityTexture(t1, fmri, this->Illumination.FmriToT1());
    for (int a = 0; a < 3; ++a)
    {
      // The field of view is the box of the fMRI voxel centres (as Logic's emission).
      texMin[a] = 0.5f / static_cast<float>(fmri.dims[a]);
      texMax[a] = 1.0f - texMin[a];
    }
  }
  neuroglow::ToColumnMajor(toActivity, matrix);
  u->SetUniformMatrix4x4("ng_textureToActivity", matrix);
  u->SetUniform3f("ng_activityTexMin", texMin);
  u->SetUniform3f("ng_activityTexMax", texMax);

  float planes[6][4] = {};
  for (std::size_t p = 0; p < this->ClipPlanes.size(); ++p)
  {
    for (int c = 0; c < 4; ++c)
    {
      planes[p][c] = this->ClipPlanes[p][c];
    }
  }
  u->SetUniform4fv("ng_clipPlanes", 6, planes);
  u->SetUniformi("ng_clipPlaneCount", static_cast<int>(this->ClipPlanes.size()));
}

void vtkNeuroGlowVolumeMapper::GPURender(vtkRenderer* ren, vtkVolume* vol)
{
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow());
  auto* shaderProperty = vtkOpenGLShaderProperty::SafeDownCast(vol->GetShaderProperty());
  if (!window || !shaderProperty || !vtkImageData::SafeDownCast(this->GetInput()))
  {
    this->Superclass::GPURender(ren, vol);
    return;
  }
  // New textures in a new context: everything must go up again (AL/AE stay computed).
  this->UploadAll = this->Textures.SetContext(window) || this->UploadAll;
  const bool lit = this->UpdateIllumination(ren, vol);
  neuroglow::GlowVariant variant;
  variant.activity = lit && this->Illumination.HasActivity();
  variant.lao = lit && this->AmbientOcclusion;
  variant.shade = vol->GetProperty()->GetShade(0) != 0;
  variant.visibility = variant.activity && this->VisibilityEnhancement;
  variant.clip = !this->ClipPlanes.empty();
  variant.clipSignal = variant.clip && this->ClipSignal;
  if (shaderProperty != this->InstalledOn || variant != this->InstalledVariant)
  {
    neuroglow::GlowShaderSource::Install(shaderProperty, variant);
    this->InstalledOn = shaderProperty;
    this->InstalledVariant = variant;
  }
  if (this->InteractiveAdjustSampleDistances)
  {
    // Members set directly: through the setters they would mark the mapper modified on
    // every switch between interactive and still frames.
    const bool interactive = ren->GetRenderWindow()->GetDesiredUpdateRate() >= 1.0;
    this->AutoAdjustSampleDistances = interactive ? 1 : 0;
    if (!interactive)
    {
      const double* spacing = vtkImageData::SafeDownCast(this->GetInput())->GetSpacing();
      this->SampleDistance = static_cast<float>(0.5 * std::min({ spacing[0], spacing[1], spacing[2] }));
    }
  }
  this->Textures.Activate();
  this->SetUniforms(vol, lit);
  this->Superclass::GPURender(ren, vol);
  this->Textures.Deactivate();
}

void vtkNeuroGlowVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "AmbientOcclusion: " << this->AmbientOcclusion << "\n"
     << indent << "AmbientEmission: " << this->AmbientEmission << "\n"
     << indent << "VisibilityEnhancement: " << this->VisibilityEnhancement << " (alpha_min " << this->AlphaMin
     << ", threshold " << this->EmissionThreshold << " per mm)\n"
     << indent << "LAO: K " << this->LaoRays << ", R " << this->LaoRadiusMm << " mm, a " << this->LaoOffsetMm
     << " mm, S " << this->LaoSteps << ", AE grid x" << this->LaoEmissionGrid << "\n"
     << indent << "Clip planes: " << this->ClipPlanes.size() << (this->ClipSignal ? " (anatomy and glow)\n" : " (anatomy only)\n");
}
