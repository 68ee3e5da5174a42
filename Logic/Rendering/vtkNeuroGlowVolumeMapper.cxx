#include "vtkNeuroGlowVolumeMapper.h"

#include "GlowShaderSource.h"
#include "InputError.h"
#include "TextureFrames.h"
#include "VolumeImageData.h"

#include <vtkCallbackCommand.h>
#include <vtkColorTransferFunction.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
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
#include <cmath>
#include <stdexcept>

vtkStandardNewMacro(vtkNeuroGlowVolumeMapper);

// VTK renders the volume as one block unless told to partition it (SetPartitions); the glow
// textures rely on that: they share the T1 texture's coordinates (g_dataPos), which VTK
// makes block-local in partitioned rendering. Partitions are therefore never set here.
vtkNeuroGlowVolumeMapper::vtkNeuroGlowVolumeMapper() = default;

vtkNeuroGlowVolumeMapper::~vtkNeuroGlowVolumeMapper()
{
  if (this->ObservedWindow)
  {
    this->ObservedWindow->RemoveObserver(this->FrameObserverTag);
  }
}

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

void vtkNeuroGlowVolumeMapper::SetLight(std::shared_ptr<const neuroglow::GlowLight> light)
{
  if (light != this->Light)
  {
    this->Light = std::move(light);
    this->Modified();
  }
}

void vtkNeuroGlowVolumeMapper::Report(const std::string& problem)
{
  // Once per distinct problem, not on every frame.
  if (this->LastProblem != problem)
  {
    this->LastProblem = problem;
    vtkErrorMacro(<< "NeuroGlow: " << problem << "; drawing without LAO and glow");
  }
}

void vtkNeuroGlowVolumeMapper::SendRequest(vtkVolume* vol)
{
  auto owner = this->Light ? this->Light->feedback.lock() : nullptr;
  if (!owner)
  {
    return;
  }
  if (owner != this->RequestedFrom.lock())
  {
    this->ViewRequest.Reset(); // a new owner hears everything
    this->RequestedFrom = owner;
  }
  neuroglow::GlowViewRequest::Inputs in;
  in.property = vol->GetProperty();
  in.emissionColor = this->EmissionColor;
  in.emissionOpacity = this->EmissionOpacity;
  in.lao.rays = this->LaoRays;
  in.lao.radiusMm = this->LaoRadiusMm;
  in.lao.offsetMm = this->LaoOffsetMm;
  in.lao.steps = this->LaoSteps;
  in.lao.emissionGridFactor = this->LaoEmissionGrid;
  in.ambientLight = this->AmbientOcclusion;
  in.ambientEmission = this->AmbientEmission;
  in.glowOnlyInTissue = this->GlowOnlyInTissue;
  if (const auto request = this->ViewRequest.Changed(in))
  {
    owner->Request(*request);
  }
}

bool vtkNeuroGlowVolumeMapper::UpdateTextures(vtkVolume* vol)
{
  using neuroglow::GlowTextures;
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInput());
  int cellFlag = 0;
  vtkDataArray* scalars = input ? vtkAbstractMapper::GetScalars(input, this->ScalarMode, this->ArrayAccessMode,
                                    this->ArrayId, this->ArrayName, cellFlag)
                                : nullptr;
  try
  {
    if (!scalars || cellFlag != 0 || scalars->GetNumberOfComponents() != 1)
    {
      throw neuroglow::InputError("the T1 must be one-component point scalars");
    }
    this->SendRequest(vol);
    const neuroglow::GlowLight none;
    const neuroglow::GlowLight& light = this->Light ? *this->Light : none;
    const neuroglow::Geometry t1 = neuroglow::GeometryOf(input);
    if (light.ambientLight && !light.ambientLight->GetGeometry().SameGrid(t1, 1e-3))
    {
      throw neuroglow::InputError("the lighting was computed for another T1 grid than the one shown");
    }
    const std::shared_ptr<const neuroglow::Volume> wanted[GlowTextures::Kinds] = { light.ambientLight,
      light.ambientEmission, light.emission };
    bool glowUploaded = false;
    for (int k = 0; k < GlowTextures::Kinds; ++k)
    {
      if (wanted[k] != this->Uploaded[k] || this->UploadAll)
      {
        this->Textures.Upload(static_cast<GlowTextures::Kind>(k), wanted[k].get());
        this->Uploaded[k] = wanted[k];
        glowUploaded = glowUploaded || k != GlowTextures::AmbientLight;
      }
    }
    this->UploadAll = false;
    if (glowUploaded && light.mapId >= 0 && light.mapId != this->ShownMap)
    {
      // This frame is the first to draw the map: its owner hears of it when the frame is done.
      this->PendingMap = light.mapId;
      this->PendingUploaded = neuroglow::GlowFeedback::Clock::now();
      this->PendingOwner = light.feedback;
    }
  }
  catch (const std::exception& e)
  {
    // The next good frame uploads everything (this one may have stopped half way).
    this->Report(e.what());
    this->UploadAll = true;
    return false;
  }
  this->LastProblem.clear();
  return true;
}

void vtkNeuroGlowVolumeMapper::ObserveFrames(vtkRenderWindow* window)
{
  if (window == this->ObservedWindow)
  {
    return;
  }
  if (this->ObservedWindow)
  {
    this->ObservedWindow->RemoveObserver(this->FrameObserverTag);
  }
  this->FrameObserver->SetClientData(this);
  this->FrameObserver->SetCallback(
    [](vtkObject*, unsigned long, void* self, void*) { static_cast<vtkNeuroGlowVolumeMapper*>(self)->FrameDone(); });
  this->FrameObserverTag = window->AddObserver(vtkCommand::EndEvent, this->FrameObserver);
  this->ObservedWindow = window;
}

void vtkNeuroGlowVolumeMapper::FrameDone()
{
  if (this->PendingMap < 0)
  {
    return;
  }
  const long map = this->PendingMap;
  this->PendingMap = -1;
  this->ShownMap = map;
  if (auto owner = this->PendingOwner.lock())
  {
    owner->Displayed(map, this->PendingUploaded, neuroglow::GlowFeedback::Clock::now());
  }
}

namespace
{
// T1 texture coordinates -> those of a volume on a box of a grid with the T1's axes (its own
// spacing): t' = t * scale + offset per axis. A volume on other axes is refused.
void BoxTextureMap(const neuroglow::Geometry& t1, const neuroglow::Volume* box, float scale[3], float offset[3])
{
  if (!box)
  {
    for (int a = 0; a < 3; ++a)
    {
      scale[a] = 0.0f;
      offset[a] = -1.0f; // always outside: nothing there
    }
    return;
  }
  const Eigen::Matrix4d m = neuroglow::T1TextureToActivityTexture(t1, box->GetGeometry(), Eigen::Matrix4d::Identity());
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      if (r != c && std::abs(m(r, c)) > 1e-6 * std::abs(m(r, r)))
      {
        throw neuroglow::InputError("a glow volume is not on the T1 grid's axes");
      }
    }
    scale[r] = static_cast<float>(m(r, r));
    offset[r] = static_cast<float>(m(r, 3));
  }
}
} // namespace

void vtkNeuroGlowVolumeMapper::SetUniforms(vtkVolume* vol)
{
  using neuroglow::GlowShaderSource;
  using neuroglow::GlowTextures;
  vtkUniforms* u = vol->GetShaderProperty()->GetFragmentCustomUniforms();
  vtkVolumeProperty* property = vol->GetProperty();
  const neuroglow::Geometry t1 = neuroglow::GeometryOf(vtkImageData::SafeDownCast(this->GetInput()));

  u->SetUniformi(GlowShaderSource::AmbientLightSampler, this->Textures.Unit(GlowTextures::AmbientLight));
  u->SetUniformi(GlowShaderSource::AmbientEmissionSampler, this->Textures.Unit(GlowTextures::AmbientEmission));
  u->SetUniformi(GlowShaderSource::EmissionSampler, this->Textures.Unit(GlowTextures::Emission));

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

  // The glow's two boxes, in the T1's texture coordinates.
  float scale[3], offset[3];
  BoxTextureMap(t1, this->HasGlow ? this->Uploaded[GlowTextures::Emission].get() : nullptr, scale, offset);
  u->SetUniform3f("ng_emissionScale", scale);
  u->SetUniform3f("ng_emissionOffset", offset);
  BoxTextureMap(t1, this->HasGlow ? this->Uploaded[GlowTextures::AmbientEmission].get() : nullptr, scale, offset);
  u->SetUniform3f("ng_ambientEmissionScale", scale);
  u->SetUniform3f("ng_ambientEmissionOffset", offset);

  float matrix[16];
  neuroglow::ToColumnMajor(neuroglow::TextureToWorld(t1), matrix);
  u->SetUniformMatrix4x4("ng_textureToWorld", matrix);
  Eigen::Matrix4d toActivity = Eigen::Matrix4d::Identity();
  for (int a = 0; a < 3; ++a)
  {
    texMin[a] = 0.0f;
    texMax[a] = 1.0f;
  }
  if (this->HasGlow)
  {
    const neuroglow::Geometry& fmri = this->Light->activityGrid;
    toActivity = neuroglow::T1TextureToActivityTexture(t1, fmri, this->Light->fmriToT1);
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
  using neuroglow::GlowTextures;
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow());
  auto* shaderProperty = vtkOpenGLShaderProperty::SafeDownCast(vol->GetShaderProperty());
  if (!window || !shaderProperty || !vtkImageData::SafeDownCast(this->GetInput()))
  {
    this->Superclass::GPURender(ren, vol);
    return;
  }
  // New textures in a new context: everything must go up again.
  this->UploadAll = this->Textures.SetContext(window) || this->UploadAll;
  this->ObserveFrames(window);
  const bool lit = this->UpdateTextures(vol);
  this->HasLight = lit && this->Uploaded[GlowTextures::AmbientLight] != nullptr;
  this->HasGlow = lit && this->Uploaded[GlowTextures::Emission] != nullptr;
  neuroglow::GlowVariant variant;
  variant.activity = this->HasGlow;
  variant.lao = this->HasLight && this->AmbientOcclusion;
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
  try
  {
    this->SetUniforms(vol);
  }
  catch (const std::exception& e)
  {
    this->Report(e.what()); // drawn without the glow volume on foreign axes
  }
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
     << indent << "Clip planes: " << this->ClipPlanes.size()
     << (this->ClipSignal ? " (anatomy and glow)\n" : " (anatomy only)\n");
}
