#include "GlowIllumination.h"

#include "InputError.h"
#include "OpticalFields.h"
#include "VolumeImageData.h"

#include <vtkColorTransferFunction.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkVolumeProperty.h>

#include <algorithm>

namespace neuroglow
{

namespace
{
bool SameSettings(const LaoSettings& a, const LaoSettings& b)
{
  return a.rays == b.rays && a.radiusMm == b.radiusMm && a.offsetMm == b.offsetMm && a.steps == b.steps &&
    a.sweepStepMm == b.sweepStepMm && a.emissionGridFactor == b.emissionGridFactor;
}

vtkMTimeType ImageTime(vtkImageData* image, vtkDataArray* scalars)
{
  return std::max(image->GetMTime(), scalars ? scalars->GetMTime() : vtkMTimeType(0));
}
} // namespace

const Volume* GlowIllumination::AmbientEmission()
{
  if (!this->Lao || !this->AeWanted || !this->LaoHasActivity)
  {
    return nullptr;
  }
  return &this->Lao->AmbientEmission();
}

GlowIllumination::Changes GlowIllumination::Update(const Inputs& in)
{
  if (!in.t1 || !in.t1Scalars || !in.property)
  {
    throw InputError("glow mapper: no T1 image, array or volume property to render");
  }
  if (in.t1Scalars->GetNumberOfComponents() != 1)
  {
    throw InputError("glow mapper: the T1 array must have one component");
  }
  Changes changes;
  bool activityChanged = false, emissionTfChanged = false;

  // The anatomy.
  const vtkMTimeType t1Time = ImageTime(in.t1, in.t1Scalars);
  const bool anatomyChanged = t1Time != this->T1Time || this->T1.Empty();
  if (anatomyChanged)
  {
    this->T1 = FromImageData(in.t1, in.t1Scalars);
    this->T1Time = t1Time;
  }

  // The LAO cache: rebuilt for a new anatomy or new settings, only when LAO is on.
  bool lightChanged = false;
  if (in.ambientOcclusion)
  {
    if (!this->Lao || anatomyChanged || !SameSettings(in.settings, this->LaoConfig))
    {
      this->Lao = std::make_unique<AmbientOcclusionVolume>(in.settings);
      this->LaoConfig = in.settings;
      this->Lao->SetAnatomy(this->T1);
      this->OpacityTime = 0;
      this->LaoHasActivity = false;
      lightChanged = true;
    }
    vtkPiecewiseFunction* opacity = in.property->GetScalarOpacity(0);
    const double unit = in.property->GetScalarOpacityUnitDistance(0);
    if (opacity->GetMTime() != this->OpacityTime || unit != this->UnitDistance)
    {
      const TransferFunction tf = TransferFunction::FromFunctions(in.property->GetRGBTransferFunction(0), opacity, unit);
      lightChanged = this->Lao->SetTransferFunction(tf) || lightChanged;
      this->OpacityTime = opacity->GetMTime();
      this->UnitDistance = unit;
    }
  }

  // The activity, its matrix and its emission TF.
  const vtkMTimeType activityTime =
    in.activity ? ImageTime(in.activity, in.activity->GetPointData()->GetScalars()) : vtkMTimeType(0);
  if (activityTime != this->ActivityTime)
  {
    // Taken as seen once, good or bad: a bad map is reported once, not on every frame.
    this->ActivityTime = activityTime;
    activityChanged = true;
    // An empty image is no map yet (a live session before its first map): no glow, no error.
    const bool present = in.activity && in.activity->GetNumberOfPoints() > 0 && in.activity->GetPointData()->GetScalars();
    this->Activity = present ? FromImageData(in.activity) : Volume();
    if (present && this->Activity.GetComponents() != 1)
    {
      this->Activity = Volume();
      throw InputError("glow mapper: the activity map must have one component (it has " +
        std::to_string(in.activity->GetPointData()->GetScalars()->GetNumberOfComponents()) + "); no glow shown");
    }
  }
  const vtkMTimeType matrixTime = in.fmriToT1 ? in.fmriToT1->GetMTime() : vtkMTimeType(0);
  if (matrixTime != this->MatrixTime)
  {
    this->Matrix = in.fmriToT1 ? ToEigen(in.fmriToT1) : Eigen::Matrix4d::Identity();
    this->MatrixTime = matrixTime;
    activityChanged = true;
  }
  const vtkMTimeType emissionTime = in.emissionColor
    ? std::max(in.emissionColor->GetMTime(), in.emissionOpacity ? in.emissionOpacity->GetMTime() : vtkMTimeType(0))
    : vtkMTimeType(0);
  if (emissionTime != this->EmissionTime)
  {
    this->HaveEmissionTf = in.emissionColor != nullptr;
    if (this->HaveEmissionTf)
    {
      this->EmissionTf = TransferFunction::FromFunctions(in.emissionColor, in.emissionOpacity, 1.0);
    }
    this->EmissionTime = emissionTime;
    emissionTfChanged = true;
  }

  if (activityChanged || emissionTfChanged || anatomyChanged)
  {
    // cE on the T1 voxels that may glow, on a sub-grid of the T1's (same spacing and axes).
    this->Emitting = this->HasActivity() ? EmittingBox(this->Activity, this->EmissionTf, this->Matrix, this->T1.GetGeometry())
                                         : IndexBox();
    this->EmissionBox = Volume();
    if (!this->Emitting.Empty())
    {
      const Geometry& t1 = this->T1.GetGeometry();
      Geometry box = t1;
      const Eigen::Vector3d corner = t1.IndexToWorld(
        Eigen::Vector3d(this->Emitting.lo[0], this->Emitting.lo[1], this->Emitting.lo[2]));
      for (int a = 0; a < 3; ++a)
      {
        box.dims[a] = this->Emitting.hi[a] - this->Emitting.lo[a] + 1;
        box.origin[a] = corner[a];
      }
      this->EmissionBox = Volume(box, 3);
      EvaluateEmission(this->Activity, this->EmissionTf, this->Matrix, IndexBox::Whole(box.dims), this->EmissionBox);
    }
    changes.emission = true;
  }

  // AE: follows the emission whenever it changes (or the LAO cache was rebuilt).
  const bool aeWanted = in.ambientOcclusion && in.ambientEmission && this->HasActivity();
  bool glowChanged = aeWanted != this->AeWanted;
  this->AeWanted = aeWanted;
  if (aeWanted && (activityChanged || emissionTfChanged || !this->LaoHasActivity))
  {
    this->Lao->SetActivity(this->Activity, this->Matrix, this->EmissionTf);
    this->LaoHasActivity = true;
    glowChanged = true;
  }
  glowChanged = glowChanged || (aeWanted && lightChanged); // AE follows the opacity too

  changes.lightEmission = lightChanged || glowChanged || in.ambientOcclusion != this->LightShown;
  this->LightShown = in.ambientOcclusion;
  return changes;
}

} // namespace neuroglow
