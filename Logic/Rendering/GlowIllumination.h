#pragma once
// The lighting inputs of the glow mapper, taken from VTK objects and kept in step with them:
// the T1 (the mapper's input array), the T1's opacity (the volume property, as ParaView's
// editor sets it), the activity map with its fMRI->T1 matrix and emission transfer function.
// Each is converted only when its VTK modification time moves; AL is recomputed only when
// the opacity (or the anatomy, or the LAO settings) changes, AE only when the activity or
// the emission TF changes (AmbientOcclusionVolume does the incremental work), and cE on the
// box of T1 voxels that may glow whenever the activity, its matrix or the emission TF changes.

#include "AmbientOcclusionVolume.h"
#include "IndexBox.h"
#include "LaoSettings.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <vtkType.h>

#include <Eigen/Core>

#include <memory>

class vtkColorTransferFunction;
class vtkDataArray;
class vtkImageData;
class vtkMatrix4x4;
class vtkPiecewiseFunction;
class vtkVolumeProperty;

namespace neuroglow
{

class GlowIllumination
{
public:
  struct Inputs
  {
    vtkImageData* t1 = nullptr;
    vtkDataArray* t1Scalars = nullptr; // the array the mapper renders
    vtkVolumeProperty* property = nullptr;
    vtkImageData* activity = nullptr; // optional
    vtkMatrix4x4* fmriToT1 = nullptr; // optional: identity
    vtkColorTransferFunction* emissionColor = nullptr;
    vtkPiecewiseFunction* emissionOpacity = nullptr;
    LaoSettings settings;
    bool ambientOcclusion = true;  // AL needed
    bool ambientEmission = true;   // AE needed
  };

  /// What Update() changed (so the mapper re-uploads only that).
  struct Changes
  {
    bool lightEmission = false; // AL/AE texture
    bool emission = false;      // cE on its box (the activity, its matrix or the emission TF)
  };

  /// Brings everything up to date with `inputs`; throws InputError on unusable inputs.
  Changes Update(const Inputs& inputs);

  bool HasActivity() const { return !this->Activity.Empty() && this->HaveEmissionTf; }
  const Volume& ActivityMap() const { return this->Activity; }
  const Eigen::Matrix4d& FmriToT1() const { return this->Matrix; }
  /// The T1 voxels that may glow (OpticalFields' EmittingBox); empty without activity.
  const IndexBox& EmittingVoxels() const { return this->Emitting; }
  /// cE (RGB per mm) on the grid of those voxels (a sub-grid of the T1's); empty without activity.
  const Volume& EmissionOnT1Box() const { return this->EmissionBox; }
  /// AL (scalar) and AE (RGB, or null when AE is off or there is no activity) on the T1 grid.
  const Volume& AmbientLight() { return this->Lao->AmbientLight(); }
  const Volume* AmbientEmission();
  int AmbientLightComputations() const { return this->Lao ? this->Lao->AmbientLightComputations() : 0; }

private:
  Volume T1, Activity;
  Eigen::Matrix4d Matrix = Eigen::Matrix4d::Identity();
  TransferFunction EmissionTf;
  IndexBox Emitting;
  Volume EmissionBox;
  bool HaveEmissionTf = false, AeWanted = false;
  std::unique_ptr<AmbientOcclusionVolume> Lao;
  LaoSettings LaoConfig;
  bool LaoHasActivity = false;
  // Modification times of what was last converted.
  vtkMTimeType T1Time = 0, OpacityTime = 0, ActivityTime = 0, MatrixTime = 0, EmissionTime = 0;
  double UnitDistance = 0.0;
  bool LightShown = false;
};

} // namespace neuroglow
