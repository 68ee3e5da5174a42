#pragma once
// The LAO volumes of one anatomy, kept up to date with as little work as possible:
//  - AL is recomputed only when the T1's opacity changes (its colours do not matter to AL);
//  - AE is updated from each new activity map by linearity: for a fixed anatomy AE is linear
//    in the emission, so the update adds AE of (new - old emission), computed only on the
//    lines through the region where the emission changed and within reach R of it. When the
//    opacity changes, AE is recomputed from the current emission. With an emission grid
//    factor above 1 (LaoSettings) the emission and AE live on that coarser grid (extinction
//    averaged over its blocks) and AE is interpolated back to the T1 grid where it changed.
// Uses the fast method (ShearedRayLao); the brute-force reference is for tests.

#include "IndexBox.h"
#include "LaoSettings.h"
#include "ShearedRayLao.h"
#include "RayDirections.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <Eigen/Core>

#include <vector>

namespace neuroglow
{

class AmbientOcclusionVolume
{
public:
  /// What the last AE update did.
  struct EmissionUpdate
  {
    bool incremental = false; // by the difference (true) or from scratch
    IndexBox changed;         // voxels of the emission grid whose emission may have changed
    double seconds = 0.0;     // emission evaluation + AE
  };

  explicit AmbientOcclusionVolume(const LaoSettings& settings = {});

  /// The T1 (scalar, any grid). Invalidates AL and AE.
  void SetAnatomy(const Volume& t1);
  /// The T1's transfer function; `unitMm` <= 0 takes its own opacity unit distance.
  /// Returns true when the opacity changed, so AL (and AE) will be recomputed.
  bool SetTransferFunction(const TransferFunction& tf, double unitMm = 0.0);
  void SetProgress(const LaoProgress& progress) { this->Progress = progress; }

  /// A new activity map (fMRI grid) shown through `emissionTf`; `fmriToT1` maps fMRI world
  /// to T1 world (RAS mm). Updates AE now.
  void SetActivity(const Volume& activity, const Eigen::Matrix4d& fmriToT1, const TransferFunction& emissionTf);

  /// AL in [0, 1] on the T1 grid (computed here if stale; reports progress).
  const Volume& AmbientLight();
  /// AE (RGB) on the T1 grid; zero before any activity.
  const Volume& AmbientEmission();
  /// cE (RGB) on the emission grid, as last set.
  const Volume& Emission() const { return this->CurrentEmission; }
  /// Extinction (per mm) on the T1 grid, and on the emission grid (the same when the factor is 1).
  const Volume& Extinction() const { return this->Tau; }
  const Volume& EmissionExtinction() const { return this->Settings.emissionGridFactor > 1 ? this->CoarseTau : this->Tau; }
  /// AE on the emission grid (the same as AmbientEmission() when the factor is 1).
  const Volume& EmissionGridAmbientEmission();
  const RayDirections& Directions() const { return this->Rays; }
  const EmissionUpdate& LastEmissionUpdate() const { return this->LastUpdate; }
  /// How many times AL has been computed (tests check it is not recomputed needlessly).
  int AmbientLightComputations() const { return this->LightComputations; }

private:
  void RecomputeEmissionLight();
  Volume& EmissionGridGlow() { return this->Settings.emissionGridFactor > 1 ? this->CoarseGlow : this->Glow; }

  LaoSettings Settings;
  LaoProgress Progress;
  Volume Anatomy, Tau, Light, Glow;
  Geometry EmissionGrid;
  Volume CoarseTau, CurrentEmission, Scratch, CoarseGlow; // on EmissionGrid
  RayDirections Rays;
  std::vector<double> OpacityTable;
  IndexBox EmissionBox;
  bool LightValid = false, GlowValid = false, HaveTf = false;
  int LightComputations = 0;
  EmissionUpdate LastUpdate;
};

} // namespace neuroglow
