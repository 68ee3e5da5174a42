#include "GlowPicture.h"

#include "GlowLightingWorker.h"
#include "InputError.h"
#include "TransferFunction.h"
#include "VolumeImageData.h"
#include "vtkNeuroGlowVolumeMapper.h"

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

namespace neuroglow
{
namespace
{
// The T1's look as `neuroglow render` draws it by default.
vtkSmartPointer<vtkVolumeProperty> T1Property(const TransferFunction& tf)
{
  auto property = vtkSmartPointer<vtkVolumeProperty>::New();
  property->SetColor(tf.GetColorFunction());
  property->SetScalarOpacity(tf.GetOpacityFunction());
  property->SetScalarOpacityUnitDistance(tf.GetUnitDistanceMm());
  property->SetInterpolationTypeToLinear();
  property->SetShade(1);
  property->SetAmbient(0.3);
  property->SetDiffuse(0.5);
  property->SetSpecular(0.2);
  property->SetSpecularPower(10.0);
  return property;
}

// The first VTK error event of the mapper or window (a shader that does not compile, a
// texture too large): VTK reports them as events, not exceptions.
struct FirstError
{
  std::string message;
  static void Keep(vtkObject*, unsigned long, void* clientData, void* callData)
  {
    auto* self = static_cast<FirstError*>(clientData);
    if (self->message.empty())
    {
      self->message = callData ? static_cast<const char*>(callData) : "unknown VTK error";
    }
  }
};

MosaicImage Grab(vtkRenderWindow* window)
{
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* frame = grab->GetOutput();
  const int* d = frame->GetDimensions();
  MosaicImage image;
  image.width = d[0];
  image.height = d[1];
  image.rgb.resize(3 * static_cast<std::size_t>(d[0]) * d[1]);
  const auto* rows = static_cast<const std::uint8_t*>(frame->GetScalarPointer());
  const std::size_t row = 3 * static_cast<std::size_t>(d[0]);
  for (int y = 0; y < d[1]; ++y) // VTK's rows run from the bottom
  {
    std::copy_n(rows + row * (d[1] - 1 - y), row, image.rgb.data() + row * y);
  }
  return image;
}

} // namespace

void RequireDisplayForOpenGL()
{
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) // VTK's X render window would abort the process
  {
    throw InputError("no X display for OpenGL (DISPLAY is not set; run under Xvfb)");
  }
}

std::vector<MosaicImage> RenderGlowViews(const GlowPictureRequest& r, const std::vector<GlowViewAngle>& angles)
{
  GlowPictureSeries series(r);
  return series.Render(r.glow, r.fmriToT1, angles);
}

// The scene kept between pictures: the mapper, its lighting worker (which keeps the T1's AL),
// the window and the camera every angle starts from.
struct GlowPictureSeries::Scene
{
  vtkNew<vtkNeuroGlowVolumeMapper> mapper;
  std::shared_ptr<GlowLightingWorker> lighting;
  vtkNew<vtkVolume> volume;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkCamera> start; // looking down from superior, anterior up, the head in view
  FirstError failure;
  vtkNew<vtkCallbackCommand> onError;
  long maps = 0;
  bool emission = false;  // an emission transfer function is set
  bool requested = false; // a frame was drawn: the lighting knows what the mapper draws with
  ~Scene()
  {
    if (lighting)
    {
      lighting->Stop();
    }
  }
};

GlowPictureSeries::GlowPictureSeries(const GlowPictureRequest& r, const GlowPictureLook& look)
  : S(std::make_unique<Scene>())
{
  RequireDisplayForOpenGL();
  const TransferFunction tf = TransferFunction::ReadPreset(r.t1TransferFunction);
  vtkSmartPointer<vtkImageData> image = ToImageData(*r.t1, "T1");
  vtkNeuroGlowVolumeMapper* mapper = this->S->mapper;
  mapper->InteractiveAdjustSampleDistancesOff();
  mapper->SetAutoAdjustSampleDistances(0);
  const double* spacing = image->GetSpacing();
  mapper->SetSampleDistance(std::min({ spacing[0], spacing[1], spacing[2] }));
  mapper->SetAmbientOcclusion(look.ambientOcclusion);
  mapper->SetAmbientEmission(look.ambientEmission);
  mapper->SetVisibilityEnhancement(look.visibilityEnhancement);
  if (r.glow || !r.emissionTransferFunction.empty()) // the T1 alone needs no emission preset
  {
    const TransferFunction emission = TransferFunction::ReadPreset(r.emissionTransferFunction);
    mapper->SetEmissionColor(emission.GetColorFunction());
    mapper->SetEmissionOpacity(emission.GetOpacityFunction());
    this->S->emission = true;
  }
  this->S->lighting = GlowLightingWorker::Start();
  this->S->lighting->SetAnatomy(std::make_shared<const Volume>(*r.t1));
  mapper->SetLight(this->S->lighting->Current());
  mapper->SetInputData(image);
  this->S->volume->SetMapper(mapper);
  this->S->volume->SetProperty(T1Property(tf));
  this->S->renderer->AddVolume(this->S->volume);
  this->S->renderer->SetBackground(0.0, 0.0, 0.0);
  this->S->window->SetOffScreenRendering(1);
  this->S->window->SetSize(r.width, r.height);
  this->S->window->AddRenderer(this->S->renderer);
  this->S->onError->SetClientData(&this->S->failure);
  this->S->onError->SetCallback(&FirstError::Keep);
  mapper->AddObserver(vtkCommand::ErrorEvent, this->S->onError);
  this->S->window->AddObserver(vtkCommand::ErrorEvent, this->S->onError);
  this->S->renderer->ResetCamera();
  this->S->start->DeepCopy(this->S->renderer->GetActiveCamera());
}

GlowPictureSeries::~GlowPictureSeries() = default;

std::vector<MosaicImage> GlowPictureSeries::Render(
  const Volume* glow, const Eigen::Matrix4d& fmriToT1, const std::vector<GlowViewAngle>& angles)
{
  Scene& s = *this->S;
  if (glow && !s.emission)
  {
    throw InputError("a glow picture needs an emission transfer function");
  }
  if (glow)
  {
    s.lighting->SetActivity(std::make_shared<const Volume>(*glow), fmriToT1, s.maps++);
  }
  if (!s.requested) // the first frame tells the lighting what the mapper draws with; it keeps it
  {
    s.renderer->GetActiveCamera()->DeepCopy(s.start);
    s.window->Render(); // the glow is lit now
    s.requested = true;
  }
  if (!s.lighting->WaitUntilIdle(600.0))
  {
    throw InputError("the lighting did not finish within 10 minutes");
  }
  s.mapper->SetLight(s.lighting->Current());
  std::vector<MosaicImage> pictures;
  for (const auto& angle : angles)
  {
    vtkCamera* camera = s.renderer->GetActiveCamera();
    camera->DeepCopy(s.start);
    camera->Azimuth(angle.azimuthDeg);
    camera->Elevation(angle.elevationDeg);
    camera->Roll(angle.rollDeg);
    camera->OrthogonalizeViewUp();
    s.renderer->ResetCamera(); // the head in view from this side too (the direction is kept)
    s.window->Render();
    if (!s.failure.message.empty())
    {
      throw InputError("the renderer failed: " + s.failure.message);
    }
    pictures.push_back(Grab(s.window));
  }
  return pictures;
}

} // namespace neuroglow
