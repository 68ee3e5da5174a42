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

std::shared_ptr<GlowLightingWorker> Light(const GlowPictureRequest& r, vtkNeuroGlowVolumeMapper& mapper)
{
  std::shared_ptr<const Volume> glow;
  if (r.glow)
  {
    const TransferFunction emission = TransferFunction::ReadPreset(r.emissionTransferFunction);
    mapper.SetEmissionColor(emission.GetColorFunction());
    mapper.SetEmissionOpacity(emission.GetOpacityFunction());
    glow = std::make_shared<const Volume>(*r.glow);
  }
  auto lighting = GlowLightingWorker::Start();
  lighting->SetAnatomy(std::make_shared<const Volume>(*r.t1));
  if (glow)
  {
    lighting->SetActivity(glow, r.fmriToT1, 0);
  }
  return lighting;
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
  RequireDisplayForOpenGL();
  const TransferFunction tf = TransferFunction::ReadPreset(r.t1TransferFunction);
  vtkSmartPointer<vtkImageData> image = ToImageData(*r.t1, "T1");
  vtkNew<vtkNeuroGlowVolumeMapper> mapper;
  mapper->InteractiveAdjustSampleDistancesOff();
  mapper->SetAutoAdjustSampleDistances(0);
  const double* spacing = image->GetSpacing();
  mapper->SetSampleDistance(std::min({ spacing[0], spacing[1], spacing[2] }));
  const std::shared_ptr<GlowLightingWorker> lighting = Light(r, *mapper);
  mapper->SetLight(lighting->Current());
  mapper->SetInputData(image);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(T1Property(tf));
  vtkNew<vtkRenderer> renderer;
  renderer->AddVolume(volume);
  renderer->SetBackground(0.0, 0.0, 0.0);
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(r.width, r.height);
  window->AddRenderer(renderer);
  FirstError failure;
  vtkNew<vtkCallbackCommand> onError;
  onError->SetClientData(&failure);
  onError->SetCallback(&FirstError::Keep);
  mapper->AddObserver(vtkCommand::ErrorEvent, onError);
  window->AddObserver(vtkCommand::ErrorEvent, onError);
  renderer->ResetCamera();
  vtkNew<vtkCamera> start; // looking down from superior, anterior up, the head in view
  start->DeepCopy(renderer->GetActiveCamera());
  window->Render(); // the mapper tells the lighting what it draws with: the glow is lit now
  if (!lighting->WaitUntilIdle(600.0))
  {
    throw InputError("the lighting did not finish within 10 minutes");
  }
  mapper->SetLight(lighting->Current());
  std::vector<MosaicImage> pictures;
  for (const auto& angle : angles)
  {
    vtkCamera* camera = renderer->GetActiveCamera();
    camera->DeepCopy(start);
    camera->Azimuth(angle.azimuthDeg);
    camera->Elevation(angle.elevationDeg);
    camera->Roll(angle.rollDeg);
    camera->OrthogonalizeViewUp();
    renderer->ResetCamera(); // the head in view from this side too (the direction is kept)
    window->Render();
    if (!failure.message.empty())
    {
      throw InputError("the renderer failed: " + failure.message);
    }
    pictures.push_back(Grab(window));
  }
  return pictures;
}

} // namespace neuroglow
