// neuroglow render: the glowing brain rendered offscreen with the glow mapper (or, for
// comparisons, with VTK's own GPU ray caster, the one ParaView's volume representation uses).
#include "Commands.h"
#include "GlowLightingWorker.h"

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
struct RenderOptions
{
  std::string t1, tf = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json", out;
  std::string activity, xfm, emissionTf = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
  std::string size = "800x600", mapper = "glow";
  double azimuth = 0.0, elevation = 0.0, zoom = 1.0;
  bool noLao = false, noAe = false, noShade = false, visibility = false, clipSignal = false;
  double alphaMin = 0.02, emissionThreshold = 0.2;
  std::vector<std::string> clips;
  int frames = 0, rays = 32, steps = 31, emissionGrid = 1;
  double radiusMm = 16.0, offsetMm = 0.4;
  double shadowReach = 0.0, scatteringBlending = 1.0;
  double ambient = 0.3, diffuse = 0.5, specular = 0.2, specularPower = 10.0;
  double sampleMm = 0.0;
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
} // namespace

void AddRenderCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand("render", "Render the T1 with LAO and the activity's glow, offscreen, to a PNG");
  auto o = std::make_shared<RenderOptions>();
  cmd->add_option("--t1", o->t1, "T1 NIfTI")->required();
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
  cmd->callback([o]() {
    const auto size = ParseSize(o->size);
    const bool glow = o->mapper == "glow";
    if (o->clips.size() > 6)
    {
      throw InputError("render: at most 6 --clip planes");
    }
    if (!glow && (!o->activity.empty() || !o->clips.empty() || o->visibility))
    {
      throw InputError("render: --activity, --clip and --visibility need --mapper glow");
    }
    if (o->frames < 0 || o->frames > 100000)
    {
      throw InputError("render: --frames must be 0..100000");
    }
    LaoSettings lao; // the mapper clamps silently; the command says what is wrong
    lao.rays = o->rays;
    lao.radiusMm = o->radiusMm;
    lao.offsetMm = o->offsetMm;
    lao.steps = o->steps;
    lao.emissionGridFactor = o->emissionGrid;
    lao.Validate();
    if (!(o->sampleMm >= 0.0 && o->sampleMm <= 100.0))
    {
      throw InputError("render: --sample-mm must be 0 (automatic) .. 100 mm");
    }
    if (!(o->alphaMin >= 0.0 && o->alphaMin <= 1.0) || !(o->emissionThreshold > 0.0))
    {
      throw InputError("render: --alpha-min must be in [0, 1] and --emission-threshold above 0");
    }
    const auto start = std::chrono::steady_clock::now();
    const Volume t1 = ReadNiftiVolume(o->t1);
    const TransferFunction tf = TransferFunction::ReadPreset(o->tf);
    vtkSmartPointer<vtkImageData> image = ToImageData(t1, "T1");

    vtkNew<vtkVolumeProperty> property;
    property->SetColor(tf.GetColorFunction());
    property->SetScalarOpacity(tf.GetOpacityFunction());
    property->SetScalarOpacityUnitDistance(tf.GetUnitDistanceMm());
    property->SetInterpolationTypeToLinear();
    property->SetShade(o->noShade ? 0 : 1);
    property->SetAmbient(o->ambient);
    property->SetDiffuse(o->diffuse);
    property->SetSpecular(o->specular);
    property->SetSpecularPower(o->specularPower);

    vtkSmartPointer<vtkOpenGLGPUVolumeRayCastMapper> mapper;
    std::shared_ptr<GlowLightingWorker> lighting; // the glow's lighting, as a live session computes it
    if (glow)
    {
      auto glowMapper = vtkSmartPointer<vtkNeuroGlowVolumeMapper>::New();
      glowMapper->InteractiveAdjustSampleDistancesOff(); // the fixed step below
      glowMapper->SetAmbientOcclusion(!o->noLao);
      glowMapper->SetAmbientEmission(!o->noAe);
      glowMapper->SetVisibilityEnhancement(o->visibility);
      glowMapper->SetAlphaMin(o->alphaMin);
      glowMapper->SetEmissionThreshold(o->emissionThreshold);
      glowMapper->SetLaoRays(o->rays);
      glowMapper->SetLaoRadiusMm(o->radiusMm);
      glowMapper->SetLaoOffsetMm(o->offsetMm);
      glowMapper->SetLaoSteps(o->steps);
      glowMapper->SetLaoEmissionGrid(o->emissionGrid);
      for (const auto& c : o->clips)
      {
        const auto p = ParsePlane(c);
        glowMapper->AddGlowClipPlane(p[0], p[1], p[2], p[3]);
      }
      glowMapper->SetClipSignal(o->clipSignal);
      lighting = GlowLightingWorker::Start();
      lighting->SetAnatomy(std::make_shared<const Volume>(t1));
      if (!o->activity.empty())
      {
        const TransferFunction etf = TransferFunction::ReadPreset(o->emissionTf);
        glowMapper->SetEmissionColor(etf.GetColorFunction());
        glowMapper->SetEmissionOpacity(etf.GetOpacityFunction());
        const Eigen::Matrix4d xfm = o->xfm.empty() ? Eigen::Matrix4d::Identity() : ReadMatrixFile(o->xfm);
        lighting->SetActivity(std::make_shared<const Volume>(ReadNiftiVolume(o->activity)), xfm, 0);
      }
      glowMapper->SetLight(lighting->Current());
      mapper = glowMapper;
    }
    else
    {
      mapper = vtkSmartPointer<vtkOpenGLGPUVolumeRayCastMapper>::New();
      mapper->SetGlobalIlluminationReach(static_cast<float>(o->shadowReach));
      mapper->SetVolumetricScatteringBlending(o->shadowReach > 0.0 ? static_cast<float>(o->scatteringBlending) : 0.0f);
    }
    mapper->SetInputData(image);
    mapper->SetAutoAdjustSampleDistances(0);
    // A fixed step along the ray (default: the smallest voxel spacing), never adjusted to
    // the frame time: frames are comparable and the picture is what was asked for.
    const double* spacing = image->GetSpacing();
    mapper->SetSampleDistance(o->sampleMm > 0.0 ? o->sampleMm : std::min({ spacing[0], spacing[1], spacing[2] }));

    vtkNew<vtkVolume> volume;
    volume->SetMapper(mapper);
    volume->SetProperty(property);
    vtkNew<vtkRenderer> renderer;
    renderer->AddVolume(volume);
    renderer->SetBackground(0.0, 0.0, 0.0);
    vtkNew<vtkRenderWindow> window;
    window->SetOffScreenRendering(1);
    window->SetSize(size[0], size[1]);
    window->AddRenderer(renderer);
    renderer->ResetCamera();
    vtkCamera* camera = renderer->GetActiveCamera();
    camera->Azimuth(o->azimuth);
    camera->Elevation(o->elevation);
    camera->OrthogonalizeViewUp();
    camera->Zoom(o->zoom);
    renderer->ResetCameraClippingRange();
    const double setup = SecondsSince(start);

    // VTK reports GPU failures (a shader that does not compile, a texture too large) as error
    // events, not exceptions: turn the first into one clear failure instead of a black image.
    auto failure = std::make_shared<std::string>();
    vtkNew<vtkCallbackCommand> onError;
    onError->SetClientData(failure.get());
    onError->SetCallback([](vtkObject*, unsigned long, void* clientData, void* callData) {
      auto* message = static_cast<std::string*>(clientData);
      if (message->empty())
      {
        *message = callData ? static_cast<const char*>(callData) : "unknown VTK error";
      }
    });
    mapper->AddObserver(vtkCommand::ErrorEvent, onError);
    auto checkFailure = [&failure]() {
      if (!failure->empty())
      {
        throw InputError("render: the renderer failed: " + *failure);
      }
    };

    auto t0 = std::chrono::steady_clock::now();
    window->Render(); // the glow mapper says what it draws with: its lighting is computed now
    checkFailure();
    const double first = SecondsSince(t0);
    double lightingS = 0.0;
    if (lighting)
    {
      // The picture asked for is the finished one: wait for the lighting, then draw it.
      t0 = std::chrono::steady_clock::now();
      if (!lighting->WaitUntilIdle(3600.0))
      {
        throw InputError("render: the lighting did not finish within an hour");
      }
      lightingS = SecondsSince(t0);
      static_cast<vtkNeuroGlowVolumeMapper*>(mapper.Get())->SetLight(lighting->Current());
      window->Render();
      checkFailure();
    }
    std::vector<double> times;
    for (int f = 0; f < o->frames; ++f)
    {
      camera->Azimuth(360.0 / o->frames);
      renderer->ResetCameraClippingRange();
      t0 = std::chrono::steady_clock::now();
      window->Render();
      window->WaitForCompletion();
      times.push_back(SecondsSince(t0));
      checkFailure();
    }

    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(o->out.c_str());
    writer->SetInputConnection(grab->GetOutputPort());
    writer->Write();
    if (writer->GetErrorCode() != 0)
    {
      throw InputError("render: could not write " + o->out);
    }

    nlohmann::json report;
    report["out"] = o->out;
    report["mapper"] = o->mapper;
    report["size"] = { size[0], size[1] };
    report["setup_s"] = setup;
    report["first_frame_s"] = first;
    if (!times.empty())
    {
      std::vector<double> sorted = times;
      std::sort(sorted.begin(), sorted.end());
      double sum = 0.0;
      for (double t : times)
      {
        sum += t;
      }
      report["frames"] = times.size();
      report["mean_frame_s"] = sum / times.size();
      report["median_frame_s"] = sorted[sorted.size() / 2];
    }
    if (glow)
    {
      report["lighting_s"] = lightingS; // AL, cE and AE, after the first frame was drawn without them
      report["al_computations"] = lighting->Current()->ambientLightComputations;
    }
    std::cout << ToJsonText(report, 2) << std::endl;
  });
}

} // namespace neuroglow::cli
