// neuroglow render: the glowing brain rendered offscreen with the glow mapper (or, for
// comparisons, with VTK's own GPU ray caster, the one ParaView's volume representation uses).
#include "Commands.h"
#include "GlowLightingWorker.h"

#include "AnatomyReader.h"
#include "BrainExtraction.h"
#include "InputError.h"
#include "JsonText.h"
#include "LaoSettings.h"
#include "NiftiIO.h"
#include "TransferFunction.h"
#include "TransformFiles.h"
#include "VolumeImageData.h"
#include "vtkNeuroGlowVolumeMapper.h"

#include <nlohmann/json.hpp>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOpenGLGPUVolumeRayCastMapper.h>
#include <vtkPNGWriter.h>
#include <vtkPiecewiseFunction.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

namespace neuroglow::cli
{
namespace
{
// What `neuroglow render` was asked for; the defaults are the command's.
struct RenderOptions
{
  // Inputs: the T1 and its transfer function (ParaView preset JSON); optionally an activity
  // map on the fMRI grid, the fMRI->T1 world matrix file (empty: identity) and the emission
  // transfer function.
  std::string t1, tf = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json";
  std::string activity, xfm, emissionTf = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
  // The PNG of the last frame, its size (WIDTHxHEIGHT, pixels) and the mapper: glow or vtk.
  std::string out, size = "800x600", mapper = "glow";
  // Camera: degrees from looking down from superior with anterior up; zoom factor.
  double azimuth = 0.0, elevation = 0.0, zoom = 1.0;
  bool noLao = false, noAe = false, noShade = false, visibility = false, clipSignal = false;
  // Visibility enhancement: alpha_min (0..1) and e_thr (emission per mm).
  double alphaMin = 0.02, emissionThreshold = 0.2;
  // Clip planes nx,ny,nz,d in RAS mm, at most 6.
  std::vector<std::string> clips;
  // Orbit frames to time (0: none); LAO rays K, steps S and the AE grid factor.
  int frames = 0, rays = 32, steps = 31, emissionGrid = 1;
  // LAO radius R and offset a, mm.
  double radiusMm = 16.0, offsetMm = 0.4;
  // vtk mapper only: GlobalIlluminationReach 0..1 and VolumetricScatteringBlending 0..2.
  double shadowReach = 0.0, scatteringBlending = 1.0;
  // Phong coefficients of the T1's shading.
  double ambient = 0.3, diffuse = 0.5, specular = 0.2, specularPower = 10.0;
  // Ray step, mm (0: the smallest voxel spacing).
  double sampleMm = 0.0;
  // The brain alone (auto: extracted with the template in brainTemplate, "" its default) or
  // the whole T1 (off), as a session shows it.
  std::string brain = "auto", brainTemplate;
};

std::array<int, 2> ParseSize(const std::string& text)
{
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || w < 16 || h < 16 || w > 8192 || h > 8192)
  {
    throw InputError("render: --size must be WIDTHxHEIGHT, 16..8192 pixels each (got \"" + text + "\")");
  }
  return { w, h };
}

std::array<double, 4> ParsePlane(const std::string& text)
{
  std::array<double, 4> p{};
  std::istringstream in(text);
  for (int i = 0; i < 4; ++i)
  {
    if (!(in >> p[i]) || !std::isfinite(p[i]))
    {
      throw InputError("render: --clip must be nx,ny,nz,d (four numbers; got \"" + text + "\")");
    }
    if (i < 3 && in.peek() == ',')
    {
      in.get();
    }
  }
  const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  if (!(n > 0.0))
  {
    throw InputError("render: a --clip normal must not be zero");
  }
  for (double& v : p)
  {
    v /= n; // unit normal; d in mm along it
  }
  return p;
}

double SecondsSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The options that parse but do not make sense together, in the order they are told.
void CheckOptions(const RenderOptions& o)
{
  if (o.clips.size() > 6)
  {
    throw InputError("render: at most 6 --clip planes");
  }
  if (o.mapper != "glow" && (!o.activity.empty() || !o.clips.empty() || o.visibility))
  {
    throw InputError("render: --activity, --clip and --visibility need --mapper glow");
  }
  if (o.frames < 0 || o.frames > 100000)
  {
    throw InputError("render: --frames must be 0..100000");
  }
  LaoSettings lao; // the mapper clamps silently; the command says what is wrong
  lao.rays = o.rays;
  lao.radiusMm = o.radiusMm;
  lao.offsetMm = o.offsetMm;
  lao.steps = o.steps;
  lao.emissionGridFactor = o.emissionGrid;
  lao.Validate();
  if (!(o.sampleMm >= 0.0 && o.sampleMm <= 100.0))
  {
    throw InputError("render: --sample-mm must be 0 (automatic) .. 100 mm");
  }
  if (!(o.alphaMin >= 0.0 && o.alphaMin <= 1.0) || !(o.emissionThreshold > 0.0))
  {
    throw InputError("render: --alpha-min must be in [0, 1] and --emission-threshold above 0");
  }
}

vtkSmartPointer<vtkVolumeProperty> MakeVolumeProperty(const TransferFunction& tf, const RenderOptions& o)
{
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(tf.GetColorFunction());
  property->SetScalarOpacity(tf.GetOpacityFunction());
  property->SetScalarOpacityUnitDistance(tf.GetUnitDistanceMm());
  property->SetInterpolationTypeToLinear();
  property->SetShade(o.noShade ? 0 : 1);
  property->SetAmbient(o.ambient);
  property->SetDiffuse(o.diffuse);
  property->SetSpecular(o.specular);
  property->SetSpecularPower(o.specularPower);
  return property;
}

// The mapper asked for and, for the glow, the worker that lights it (as a live session does).
struct ChosenMapper
{
  vtkSmartPointer<vtkOpenGLGPUVolumeRayCastMapper> mapper;
  vtkSmartPointer<vtkNeuroGlowVolumeMapper> glow; // null for --mapper vtk
  std::shared_ptr<GlowLightingWorker> lighting;   // null for --mapper vtk
};

void ConfigureGlowMapper(vtkNeuroGlowVolumeMapper& mapper, const RenderOptions& o)
{
  mapper.InteractiveAdjustSampleDistancesOff(); // the fixed step set after
  mapper.SetAmbientOcclusion(!o.noLao);
  mapper.SetAmbientEmission(!o.noAe);
  mapper.SetVisibilityEnhancement(o.visibility);
  mapper.SetAlphaMin(o.alphaMin);
  mapper.SetEmissionThreshold(o.emissionThreshold);
  mapper.SetLaoRays(o.rays);
  mapper.SetLaoRadiusMm(o.radiusMm);
  mapper.SetLaoOffsetMm(o.offsetMm);
  mapper.SetLaoSteps(o.steps);
  mapper.SetLaoEmissionGrid(o.emissionGrid);
  for (const auto& c : o.clips)
  {
    const auto p = ParsePlane(c);
    mapper.AddGlowClipPlane(p[0], p[1], p[2], p[3]);
  }
  mapper.SetClipSignal(o.clipSignal);
}

// The lighting of the T1 and, given --activity, of its glow; the mapper gets the emission
// transfer function the worker lights with.
std::shared_ptr<GlowLightingWorker> StartLighting(
  const Volume& t1, const RenderOptions& o, vtkNeuroGlowVolumeMapper& mapper)
{
  // Every input is read before the lighting's thread starts: a bad file fails here, with
  // nothing running yet (tearing down a worker in the middle of its first AL could abort).
  std::shared_ptr<const Volume> activity;
  Eigen::Matrix4d xfm = Eigen::Matrix4d::Identity();
  if (!o.activity.empty())
  {
    const TransferFunction etf = TransferFunction::ReadPreset(o.emissionTf);
    mapper.SetEmissionColor(etf.GetColorFunction());
    mapper.SetEmissionOpacity(etf.GetOpacityFunction());
    xfm = o.xfm.empty() ? Eigen::Matrix4d::Identity() : ReadMatrixFile(o.xfm);
    activity = std::make_shared<const Volume>(ReadNiftiVolume(o.activity));
  }
  std::shared_ptr<GlowLightingWorker> lighting = GlowLightingWorker::Start();
  lighting->SetAnatomy(std::make_shared<const Volume>(t1));
  if (activity)
  {
    lighting->SetActivity(activity, xfm, 0);
  }
  return lighting;
}

ChosenMapper MakeGlowMapper(const Volume& t1, const RenderOptions& o)
{
  ChosenMapper chosen;
  chosen.glow = vtkSmartPointer<vtkNeuroGlowVolumeMapper>::New();
  ConfigureGlowMapper(*chosen.glow, o);
  chosen.lighting = StartLighting(t1, o, *chosen.glow);
  chosen.glow->SetLight(chosen.lighting->Current());
  chosen.mapper = chosen.glow;
  return chosen;
}

ChosenMapper MakeVtkMapper(const RenderOptions& o)
{
  ChosenMapper chosen;
  chosen.mapper = vtkSmartPointer<vtkOpenGLGPUVolumeRayCastMapper>::New();
  chosen.mapper->SetGlobalIlluminationReach(static_cast<float>(o.shadowReach));
  chosen.mapper->SetVolumetricScatteringBlending(o.shadowReach > 0.0 ? static_cast<float>(o.scatteringBlending) : 0.0f);
  return chosen;
}

// A fixed step along the ray (default: the smallest voxel spacing), never adjusted to the
// frame time: frames are comparable and the picture is what was asked for.
void SetInputWithFixedStep(vtkOpenGLGPUVolumeRayCastMapper& mapper, vtkImageData* image, double sampleMm)
{
  mapper.SetInputData(image);
  mapper.SetAutoAdjustSampleDistances(0);
  const double* spacing = image->GetSpacing();
  mapper.SetSampleDistance(sampleMm > 0.0 ? sampleMm : std::min({ spacing[0], spacing[1], spacing[2] }));
}

// One volume in an offscreen window on black, the camera placed as asked.
struct OffscreenScene
{
  OffscreenScene(vtkOpenGLGPUVolumeRayCastMapper* mapper, vtkVolumeProperty* property, const std::array<int, 2>& size)
  {
    this->ShownVolume->SetMapper(mapper);
    this->ShownVolume->SetProperty(property);
    this->Renderer->AddVolume(this->ShownVolume);
    this->Renderer->SetBackground(0.0, 0.0, 0.0);
    this->Window->SetOffScreenRendering(1);
    this->Window->SetSize(size[0], size[1]);
    this->Window->AddRenderer(this->Renderer);
  }

  /// Azimuth and elevation in degrees, from looking down from superior with anterior up.
  void PlaceCamera(double azimuth, double elevation, double zoom)
  {
    this->Renderer->ResetCamera();
    vtkCamera* camera = this->Renderer->GetActiveCamera();
    camera->Azimuth(azimuth);
    camera->Elevation(elevation);
    camera->OrthogonalizeViewUp();
    camera->Zoom(zoom);
    this->Renderer->ResetCameraClippingRange();
  }

  vtkNew<vtkVolume> ShownVolume;
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkRenderWindow> Window;
};

// VTK reports GPU failures (a shader that does not compile, a texture too large) as error
// events, not exceptions: the first one becomes one clear failure instead of a black image.
class RenderFailureWatch
{
public:
  explicit RenderFailureWatch(vtkObject* observed)
    : Observed(observed)
  {
    this->OnError->SetClientData(&this->Failure);
    this->OnError->SetCallback([](vtkObject*, unsigned long, void* clientData, void* callData) {
      auto* message = static_cast<std::string*>(clientData);
      if (message->empty())
      {
        *message = callData ? static_cast<const char*>(callData) : "unknown VTK error";
      }
    });
    this->Tag = observed->AddObserver(vtkCommand::ErrorEvent, this->OnError);
  }
  ~RenderFailureWatch() { this->Observed->RemoveObserver(this->Tag); }
  RenderFailureWatch(const RenderFailureWatch&) = delete;
  RenderFailureWatch& operator=(const RenderFailureWatch&) = delete;

  void ThrowIfFailed() const
  {
    if (!this->Failure.empty())
    {
      throw InputError("render: the renderer failed: " + this->Failure);
    }
  }

private:
  vtkSmartPointer<vtkObject> Observed;
  vtkNew<vtkCallbackCommand> OnError;
  unsigned long Tag = 0;
  std::string Failure;
};

struct RenderTimes
{
  double setupS = 0.0;        // reading, mapper and scene, s
  double firstFrameS = 0.0;   // the first frame, drawn while the lighting starts, s
  double lightingS = 0.0;     // AL, cE and AE after the first frame, s (glow only)
  std::vector<double> frameS; // each orbit frame, s
  std::string brain = "off";  // the T1 shown: "extracted" (brain only), "off" or "unavailable" (whole)
  double brainS = 0.0;        // brain extraction, s (within setupS)
  std::size_t brainVoxels = 0;
};

// The T1 to draw and light: the brain only with --brain auto (the whole T1, said loudly on
// stderr, when the template is missing or the T1 does not register to it).
std::shared_ptr<const Volume> ShownT1(const RenderOptions& o, RenderTimes& times)
{
  auto t1 = std::make_shared<const Volume>(ReadAnatomy(o.t1));
  const auto start = std::chrono::steady_clock::now();
  const T1ForDisplay shown = ChooseT1ForDisplay(std::move(t1), ParseBrainChoice(o.brain), o.brainTemplate);
  if (shown.brain)
  {
    times.brain = "extracted";
    times.brainS = SecondsSince(start);
    times.brainVoxels = shown.brain->voxels;
  }
  else if (!shown.note.empty())
  {
    times.brain = "unavailable";
    std::cerr << "render: WARNING: " << shown.note << std::endl;
  }
  return shown.t1;
}

double DrawFirstFrame(OffscreenScene& scene, const RenderFailureWatch& failure)
{
  const auto start = std::chrono::steady_clock::now();
  scene.Window->Render(); // the glow mapper says what it draws with: its lighting is computed now
  failure.ThrowIfFailed();
  return SecondsSince(start);
}

// The picture asked for is the finished one: wait for the lighting, then draw it; seconds waited.
double DrawFinishedLighting(ChosenMapper& chosen, OffscreenScene& scene, const RenderFailureWatch& failure)
{
  const auto start = std::chrono::steady_clock::now();
  if (!chosen.lighting->WaitUntilIdle(3600.0))
  {
    throw InputError("render: the lighting did not finish within an hour");
  }
  const double waited = SecondsSince(start);
  chosen.glow->SetLight(chosen.lighting->Current());
  scene.Window->Render();
  failure.ThrowIfFailed();
  return waited;
}

// A full turn of the camera in `frames` steps of azimuth; each frame's seconds.
std::vector<double> DrawOrbit(OffscreenScene& scene, int frames, const RenderFailureWatch& failure)
{
  std::vector<double> times;
  vtkCamera* camera = scene.Renderer->GetActiveCamera();
  for (int f = 0; f < frames; ++f)
  {
    camera->Azimuth(360.0 / frames);
    scene.Renderer->ResetCameraClippingRange();
    const auto start = std::chrono::steady_clock::now();
    scene.Window->Render();
    scene.Window->WaitForCompletion();
    times.push_back(SecondsSince(start));
    failure.ThrowIfFailed();
  }
  return times;
}

void WritePng(vtkRenderWindow* window, const std::string& path)
{
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0)
  {
    throw InputError("render: could not write " + path);
  }
}

nlohmann::json RenderReport(
  const RenderOptions& o, const std::array<int, 2>& size, const RenderTimes& times, const GlowLightingWorker* lighting)
{
  nlohmann::json report;
  report["out"] = o.out;
  report["mapper"] = o.mapper;
  report["size"] = { size[0], size[1] };
  report["setup_s"] = times.setupS;
  report["first_frame_s"] = times.firstFrameS;
  if (!times.frameS.empty())
  {
    std::vector<double> sorted = times.frameS;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0.0;
    for (double t : times.frameS)
    {
      sum += t;
    }
    report["frames"] = times.frameS.size();
    report["mean_frame_s"] = sum / times.frameS.size();
    report["median_frame_s"] = sorted[sorted.size() / 2];
  }
  report["brain"] = times.brain;
  if (times.brain == "extracted")
  {
    report["brain_s"] = times.brainS;
    report["brain_voxels"] = times.brainVoxels;
  }
  if (lighting)
  {
    report["lighting_s"] = times.lightingS; // AL, cE and AE, after the first frame was drawn without them
    report["al_computations"] = lighting->Current()->ambientLightComputations;
  }
  return report;
}

void RunRender(const RenderOptions& o)
{
  const auto size = ParseSize(o.size);
  CheckOptions(o);
  const auto start = std::chrono::steady_clock::now();
  const TransferFunction tf = TransferFunction::ReadPreset(o.tf);
  RenderTimes times;
  const std::shared_ptr<const Volume> t1 = ShownT1(o, times);
  vtkSmartPointer<vtkImageData> image = ToImageData(*t1, "T1");
  const vtkSmartPointer<vtkVolumeProperty> property = MakeVolumeProperty(tf, o);
  ChosenMapper chosen = o.mapper == "glow" ? MakeGlowMapper(*t1, o) : MakeVtkMapper(o);
  SetInputWithFixedStep(*chosen.mapper, image, o.sampleMm);
  OffscreenScene scene(chosen.mapper, property, size);
  scene.PlaceCamera(o.azimuth, o.elevation, o.zoom);
  times.setupS = SecondsSince(start);

  const RenderFailureWatch failure(chosen.mapper);
  times.firstFrameS = DrawFirstFrame(scene, failure);
  if (chosen.lighting)
  {
    times.lightingS = DrawFinishedLighting(chosen, scene, failure);
  }
  times.frameS = DrawOrbit(scene, o.frames, failure);
  WritePng(scene.Window, o.out);
  std::cout << ToJsonText(RenderReport(o, size, times, chosen.lighting.get()), 2) << std::endl;
}
} // namespace

void AddRenderCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand("render", "Render the T1 with LAO and the activity's glow, offscreen, to a PNG");
  auto o = std::make_shared<RenderOptions>();
  cmd->add_option("--t1", o->t1, "the subject's T1: NIfTI, or a DICOM series folder")->required();
  cmd->add_option("--tf", o->tf, "T1 transfer function (ParaView preset JSON)")->capture_default_str();
  cmd->add_option("--activity", o->activity, "activity map NIfTI (fMRI grid)");
  cmd->add_option("--xfm", o->xfm, "fMRI-to-T1 world matrix file (4 lines of 4 numbers; default identity)");
  cmd->add_option("--emission-tf", o->emissionTf, "emission transfer function (preset JSON)")->capture_default_str();
  cmd->add_option("--out", o->out, "PNG to write (the last frame)")->required();
  cmd->add_option("--size", o->size, "image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--azimuth", o->azimuth, "camera azimuth, degrees (0: looking down from superior, anterior up)");
  cmd->add_option("--elevation", o->elevation, "camera elevation, degrees");
  cmd->add_option("--zoom", o->zoom, "camera zoom factor")->capture_default_str();
  cmd->add_flag("--no-lao", o->noLao, "no local ambient occlusion (constant ambient)");
  cmd->add_flag("--no-ae", o->noAe, "no LAO of the glow (AE; the paper's faster mode)");
  cmd->add_flag("--no-shade", o->noShade, "no diffuse/specular term from the T1 gradient");
  cmd->add_flag("--visibility", o->visibility, "visibility enhancement inside the fMRI field of view");
  cmd->add_option("--alpha-min", o->alphaMin, "visibility enhancement: alpha_min")->capture_default_str();
  cmd
    ->add_option("--emission-threshold", o->emissionThreshold,
      "visibility enhancement: e_thr, emission per mm (brightest channel)")
    ->capture_default_str();
  cmd->add_option("--clip", o->clips, "clip plane nx,ny,nz,d in RAS mm: keeps n.x >= d (repeatable, up to 6)");
  cmd->add_flag("--clip-signal", o->clipSignal, "clip planes cut the glow too (default: the anatomy only)");
  cmd->add_option("--rays", o->rays, "LAO rays K")->capture_default_str();
  cmd->add_option("--radius-mm", o->radiusMm, "LAO radius R, mm")->capture_default_str();
  cmd->add_option("--offset-mm", o->offsetMm, "LAO offset a, mm")->capture_default_str();
  cmd->add_option("--steps", o->steps, "LAO steps S")->capture_default_str();
  cmd->add_option("--emission-grid", o->emissionGrid, "AE grid factor 1-4")->capture_default_str();
  cmd->add_option("--ambient", o->ambient, "ambient coefficient (used without LAO)")->capture_default_str();
  cmd->add_option("--diffuse", o->diffuse, "diffuse coefficient kd")->capture_default_str();
  cmd->add_option("--specular", o->specular, "specular coefficient ks")->capture_default_str();
  cmd->add_option("--specular-power", o->specularPower, "specular exponent p")->capture_default_str();
  cmd->add_option("--sample-mm", o->sampleMm, "ray step, mm (default: the smallest voxel spacing)");
  cmd
    ->add_option("--brain", o->brain,
      "auto: the brain alone, extracted by registration to the Colin27 template (the scalp would hide the glow); "
      "off: the whole T1")
    ->check(CLI::IsMember({ "auto", "off" }))
    ->capture_default_str();
  cmd->add_option("--brain-template", o->brainTemplate,
    "folder with the template ch2.nii.gz and ch2bet.nii.gz (default $NEUROGLOW_BRAIN_TEMPLATE, else "
    "/usr/share/mricron/templates from Debian's mricron-data)");
  cmd->add_option("--frames", o->frames, "orbit this many frames (azimuth 360/N each) and time them");
  cmd->add_option("--mapper", o->mapper, "glow (NeuroGlow) or vtk (VTK's GPU ray caster, as ParaView uses it)")
    ->check(CLI::IsMember({ "glow", "vtk" }))
    ->capture_default_str();
  cmd
    ->add_option(
      "--shadow-reach", o->shadowReach, "vtk mapper only: volumetric shadows, GlobalIlluminationReach 0..1 (0: off)")
    ->capture_default_str();
  cmd
    ->add_option(
      "--scattering-blending", o->scatteringBlending, "vtk mapper only: VolumetricScatteringBlending 0..2 with shadows")
    ->capture_default_str();
  cmd->callback([o] { RunRender(*o); });
}

} // namespace neuroglow::cli
