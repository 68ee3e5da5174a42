#include "vtkNeuroGlowVolumeRepresentation.h"

#include "vtkNeuroGlowVolumeMapper.h"

#include <vtkColorTransferFunction.h>
#include <vtkDiscretizableColorTransferFunction.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkMatrix4x4.h>
#include <vtkObjectFactory.h>
#include <vtkPiecewiseFunction.h>

#include <cmath>

vtkStandardNewMacro(vtkNeuroGlowVolumeRepresentation);

vtkNeuroGlowVolumeRepresentation::vtkNeuroGlowVolumeRepresentation()
  : FmriToT1(vtkSmartPointer<vtkMatrix4x4>::New())
{
  this->SetNumberOfInputPorts(2);
  this->VolumeMapper = vtkSmartPointer<vtkNeuroGlowVolumeMapper>::New();
  this->GlowMapper()->SetFmriToT1(this->FmriToT1);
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
  if (activity)
  {
    // A copy (the pipeline may reuse its output), taken only when the map is new: the
    // mapper updates AE whenever the copy changes.
    if (!this->Activity || activity->GetMTime() != this->ActivitySeen)
    {
      this->Activity = vtkSmartPointer<vtkImageData>::New();
      this->Activity->ShallowCopy(activity);
      this->ActivitySeen = activity->GetMTime();
      this->GlowMapper()->SetActivity(this->Activity);
    }
  }
  else if (this->Activity)
  {
    this->Activity = nullptr;
    this->GlowMapper()->SetActivity(nullptr);
  }
  return this->Superclass::RequestData(request, inputVector, outputVector);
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
  const double n = std::sqrt(
    this->ClipPlane[0] * this->ClipPlane[0] + this->ClipPlane[1] * this->ClipPlane[1] + this->ClipPlane[2] * this->ClipPlane[2]);
  if (this->ClipOn && n > 0.0)
  {
    this->GlowMapper()->AddGlowClipPlane(
      this->ClipPlane[0] / n, this->ClipPlane[1] / n, this->ClipPlane[2] / n, this->ClipPlane[3] / n);
  }
}

int vtkNeuroGlowVolumeRepresentation::GetAmbientLightComputations()
{
  return this->GlowMapper()->GetAmbientLightComputations();
}

void vtkNeuroGlowVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  this->GlowMapper()->PrintSelf(os, indent.GetNextIndent());
}
