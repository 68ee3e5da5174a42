#include "vtkNeuroGlowVolumeRepresentation.h"

#include "ImageGlowLighting.h"
#include "ParallelBackend.h"
#include "vtkNeuroGlowMap.h"
#include "vtkNeuroGlowVolumeMapper.h"
#include "VolumeImageData.h"

#include <vtkColorTransferFunction.h>
#include <vtkDataArray.h>
#include <vtkDiscretizableColorTransferFunction.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkMatrix4x4.h>
#include <vtkMultiProcessController.h>
#include <vtkObjectFactory.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPVRenderView.h>
#include <vtkPVView.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkPointData.h>

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkNeuroGlowVolumeRepresentation);

vtkNeuroGlowVolumeRepresentation::vtkNeuroGlowVolumeRepresentation()
  : FmriToT1(vtkSmartPointer<vtkMatrix4x4>::New())
{
  this->SetNumberOfInputPorts(2);
  this->VolumeMapper = vtkSmartPointer<vtkNeuroGlowVolumeMapper>::New();
  neuroglow::EnableParallelBackend(); // its own lighting on both cores (ParaView's default is one)
}

vtkNeuroGlowVolumeRepresentation::~vtkNeuroGlowVolumeRepresentation() = default;

vtkNeuroGlowVolumeMapper* vtkNeuroGlowVolumeRepresentation::GlowMapper()
{
  return static_cast<vtkNeuroGlowVolumeMapper*>(this->VolumeMapper.Get());
}

int vtkNeuroGlowVolumeRepresentation::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
    return 1;
  }
  return this->Superclass::FillInputPortInformation(port, info);
}

int vtkNeuroGlowVolumeRepresentation::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* activity =
    inputVector[1]->GetNumberOfInformationObjects() > 0 ? vtkImageData::GetData(inputVector[1], 0) : nullptr;
  auto* map = vtkNeuroGlowMap::SafeDownCast(activity);
  this->SessionLight = map ? map->GetLight() : nullptr;
  this->SessionT1 = map ? map->GetShownT1() : nullptr;
  if (activity && !this->SessionLight)
  {
    // A copy (the pipeline may reuse its output), taken only when the map is new: the own
    // lighting relights whenever the copy changes.
    if (!this->Activity || activity->GetMTime() != this->ActivitySeen)
    {
      this->Activity = vtkSmartPointer<vtkImageData>::New();
      this->Activity->ShallowCopy(activity);
      this->ActivitySeen = activity->GetMTime();
    }
  }
  else
  {
    this->Activity = nullptr;
  }
  const int done = this->Superclass::RequestData(request, inputVector, outputVector);
  this->DrawSessionT1();
  if (this->RefuseSplitT1(inputVector[0]->GetInformationObject(0)))
  {
    this->Cache = vtkSmartPointer<vtkImageData>::New(); // nothing drawn rather than a wrong picture
  }
  return done;
}

bool vtkNeuroGlowVolumeRepresentation::RefuseSplitT1(vtkInformation* inInfo)
{
  // With an MPI pvserver each process draws its piece of the T1 and ParaView composites them.
  // The glow cannot be drawn from pieces: a voxel's ambient light (AL) and glow (AE) gather
  // from up to the LAO radius around it, across a piece's border, and the session lights the
  // whole T1 on the first process. So the T1 must be whole on one process and empty on the
  // others (the NeuroGlow Reader and the session's T1 are: ParaView cannot split them); a T1
  // that arrives split is refused, in one line, instead of drawn wrong at the seams.
  vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
  const int processes = controller ? controller->GetNumberOfProcesses() : 1;
  auto* input = vtkImageData::SafeDownCast(this->Cache);
  this->RenderingNote.clear();
  if (processes <= 1 || !input || input->GetNumberOfPoints() == 0 || !inInfo ||
    !inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return false;
  }
  int whole[6], extent[6];
  inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  input->GetExtent(extent);
  if (std::equal(whole, whole + 6, extent))
  {
    this->RenderingNote = "drawn whole by server process " + std::to_string(controller->GetLocalProcessId()) + " of " +
      std::to_string(processes) + " (the glow's lighting needs the whole T1 in one process)";
    return false;
  }
  this->RenderingNote = "not drawn: the T1 arrives split across the server's " + std::to_string(processes) +
    " processes, and the glow's lighting (AL, AE) needs the whole T1 in one process; read it with the NeuroGlow "
    "Reader, which keeps it whole on the first, or run pvserver without mpiexec";
  if (!this->SplitRefused)
  {
    this->SplitRefused = true;
    vtkErrorMacro(<< "NeuroGlow Volume " << this->RenderingNote);
  }
  return true;
}

void vtkNeuroGlowVolumeRepresentation::DrawSessionT1()
{
  auto* input = vtkImageData::SafeDownCast(this->Cache);
  vtkDataArray* scalars = input ? input->GetPointData()->GetScalars() : nullptr;
  if (!this->SessionT1 || !scalars || !scalars->GetName())
  {
    return;
  }
  const auto& g = this->SessionT1->GetGeometry();
  int dims[3];
  input->GetDimensions(dims);
  if (dims[0] != g.dims[0] || dims[1] != g.dims[1] || dims[2] != g.dims[2])
  {
    if (this->SessionT1 != this->SessionT1Refused) // said once per T1, not per map
    {
      this->SessionT1Refused = this->SessionT1;
      vtkWarningMacro(<< "NeuroGlow: the session's T1 is not on this T1's grid: the input's voxels are drawn");
    }
    return;
  }
  if (this->SessionT1 != this->SessionT1Converted) // once per T1: the view keeps its texture between maps
  {
    this->SessionT1Converted = this->SessionT1;
    this->SessionT1Voxels = neuroglow::ToImageData(*this->SessionT1, scalars->GetName())->GetPointData()->GetScalars();
  }
  auto shown = vtkSmartPointer<vtkImageData>::New();
  shown->ShallowCopy(input);
  shown->GetPointData()->RemoveArray(scalars->GetName());
  shown->GetPointData()->SetScalars(this->SessionT1Voxels);
  this->Cache = shown;
}

std::shared_ptr<const neuroglow::GlowLight> vtkNeuroGlowVolumeRepresentation::LightToDraw()
{
  if (this->SessionLight)
  {
    return this->SessionLight;
  }
  vtkNeuroGlowVolumeMapper* mapper = this->GlowMapper();
  auto* t1 = vtkImageData::SafeDownCast(mapper->GetInput());
  if (!t1)
  {
    return nullptr;
  }
  if (!this->OwnLighting)
  {
    this->OwnLighting = std::make_unique<neuroglow::ImageGlowLighting>();
  }
  int cellFlag = 0;
  vtkDataArray* scalars = vtkAbstractMapper::GetScalars(
    t1, mapper->GetScalarMode(), mapper->GetArrayAccessMode(), mapper->GetArrayId(), mapper->GetArrayName(), cellFlag);
  try
  {
    this->OwnLighting->Update(
      t1, cellFlag == 0 ? scalars : nullptr, this->Activity, neuroglow::ToEigen(this->FmriToT1));
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< "NeuroGlow: " << e.what());
  }
  return this->OwnLighting->Current();
}

vtkTypeBool vtkNeuroGlowVolumeRepresentation::ProcessViewRequest(
  vtkInformationRequestKey* request, vtkInformation* inInfo, vtkInformation* outInfo)
{
  const vtkTypeBool result = this->Superclass::ProcessViewRequest(request, inInfo, outInfo);
  if (request == vtkPVView::REQUEST_UPDATE())
  {
    // Connected to a pvserver the frame is drawn there, never from data delivered to the
    // client: the session's lighting lives in the server's process and is not data ParaView
    // can deliver (so the glow would be missing from a frame the client drew).
    vtkPVRenderView::SetRequiresDistributedRendering(inInfo, this, true);
  }
  if (request == vtkPVView::REQUEST_RENDER())
  {
    // The mapper's input and array are set for this frame now: light what it draws.
    this->GlowMapper()->SetLight(this->LightToDraw());
  }
  return result;
}

void vtkNeuroGlowVolumeRepresentation::WaitForLighting()
{
  constexpr double Seconds = 120.0;
  if (!this->SessionLight && this->OwnLighting && !this->OwnLighting->WaitUntilIdle(Seconds))
  {
    vtkWarningMacro(<< "NeuroGlow: the lighting is still being computed after " << Seconds << " s");
  }
}

int vtkNeuroGlowVolumeRepresentation::GetLightingToDraw()
{
  return !this->SessionLight && this->OwnLighting && this->OwnLighting->Current() != this->GlowMapper()->GetLight() ? 1
                                                                                                                    : 0;
}

void vtkNeuroGlowVolumeRepresentation::SetFmriToT1Matrix(const double elements[16])
{
  this->FmriToT1->DeepCopy(elements);
  this->Modified();
}

void vtkNeuroGlowVolumeRepresentation::SetEmissionLookupTable(vtkScalarsToColors* lut)
{
  auto* color = vtkColorTransferFunction::SafeDownCast(lut);
  auto* discretizable = vtkDiscretizableColorTransferFunction::SafeDownCast(lut);
  this->GlowMapper()->SetEmissionColor(color);
  this->GlowMapper()->SetEmissionOpacity(discretizable ? discretizable->GetScalarOpacityFunction() : nullptr);
  this->Modified();
}

void vtkNeuroGlowVolumeRepresentation::SetAmbientOcclusion(int on)
{
  this->GlowMapper()->SetAmbientOcclusion(on != 0);
}
void vtkNeuroGlowVolumeRepresentation::SetAmbientEmission(int on)
{
  this->GlowMapper()->SetAmbientEmission(on != 0);
}
void vtkNeuroGlowVolumeRepresentation::SetGlowOnlyInTissue(int on)
{
  this->GlowMapper()->SetGlowOnlyInTissue(on != 0);
}
void vtkNeuroGlowVolumeRepresentation::SetVisibilityEnhancement(int on)
{
  this->GlowMapper()->SetVisibilityEnhancement(on != 0);
}
void vtkNeuroGlowVolumeRepresentation::SetAlphaMin(double alphaMin)
{
  this->GlowMapper()->SetAlphaMin(alphaMin);
}
void vtkNeuroGlowVolumeRepresentation::SetEmissionThreshold(double perMm)
{
  this->GlowMapper()->SetEmissionThreshold(perMm);
}
void vtkNeuroGlowVolumeRepresentation::SetLaoRays(int rays)
{
  this->GlowMapper()->SetLaoRays(rays);
}
void vtkNeuroGlowVolumeRepresentation::SetLaoRadiusMm(double mm)
{
  this->GlowMapper()->SetLaoRadiusMm(mm);
}
void vtkNeuroGlowVolumeRepresentation::SetLaoOffsetMm(double mm)
{
  this->GlowMapper()->SetLaoOffsetMm(mm);
}
void vtkNeuroGlowVolumeRepresentation::SetLaoSteps(int steps)
{
  this->GlowMapper()->SetLaoSteps(steps);
}
void vtkNeuroGlowVolumeRepresentation::SetLaoEmissionGrid(int factor)
{
  this->GlowMapper()->SetLaoEmissionGrid(factor);
}

void vtkNeuroGlowVolumeRepresentation::SetGlowClip(int on)
{
  this->ClipOn = on != 0;
  this->UpdateClipPlane();
}
void vtkNeuroGlowVolumeRepresentation::SetGlowClipPlane(double nx, double ny, double nz, double d)
{
  this->ClipPlane[0] = nx;
  this->ClipPlane[1] = ny;
  this->ClipPlane[2] = nz;
  this->ClipPlane[3] = d;
  this->UpdateClipPlane();
}
void vtkNeuroGlowVolumeRepresentation::SetClipSignal(int on)
{
  this->GlowMapper()->SetClipSignal(on != 0);
}

void vtkNeuroGlowVolumeRepresentation::UpdateClipPlane()
{
  this->GlowMapper()->RemoveAllGlowClipPlanes();
  const double n = std::sqrt(this->ClipPlane[0] * this->ClipPlane[0] + this->ClipPlane[1] * this->ClipPlane[1] +
    this->ClipPlane[2] * this->ClipPlane[2]);
  if (this->ClipOn && n > 0.0)
  {
    this->GlowMapper()->AddGlowClipPlane(
      this->ClipPlane[0] / n, this->ClipPlane[1] / n, this->ClipPlane[2] / n, this->ClipPlane[3] / n);
  }
}

int vtkNeuroGlowVolumeRepresentation::GetAmbientLightComputations()
{
  const auto light = this->GlowMapper()->GetLight();
  return light ? light->ambientLightComputations : 0;
}

void vtkNeuroGlowVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  this->GlowMapper()->PrintSelf(os, indent.GetNextIndent());
}
