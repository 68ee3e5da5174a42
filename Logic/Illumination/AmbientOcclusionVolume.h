#pragma once
// The LAO volumes of one anatomy, kept up to date with as little work as possible:
//  - AL is recomputed only when the T1's opacity changes (its colours do not matter to AL);
//  - AE is updated from each new activity map by linearity: for a fixed anatomy AE is linear
//    in the emission, so the update adds AE of (new - old emission), swept per cluster of the
//    changed emission (EmissionClusters.h): each connected emitting region with its own box,
//    on the lines through it and within reach R of it, so two separate activations cost their
//    own neighbourhoods and not the box around both; the emission itself is evaluated in a
//    box per group of emitting fMRI cells (EmittingBoxes), its transfer function tabulated
//    once for as long as it does not change. When the opacity changes, AE is
//    recomputed from the current emission. With an emission grid factor above 1
//    (LaoSettings) the emission and AE live on that coarser grid (extinction averaged over its
//    blocks); AE on the T1 grid is interpolated from it only when asked for.
// AE is exactly zero outside AmbientEmissionBox() after every update: where emission was
// removed, the rounding residue of the difference is cleared, not left behind.
// Uses the fast method (ShearedRayLao); the brute-force reference is for tests. Not
// thread-safe: one thread at a time (the live session's worker) uses an object.

#include "IndexBox.h"
#include "LaoSettings.h"
#include "OpticalFields.h"
#include "ShearedRayLao.h"
#include "RayDirections.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace neuroglow
{

class AmbientOcclusionVolume
{
public:
  /// What the last AE update did.
  struct EmissionUpdate
  {
    bool incremental = false;    // by the difference (true) or from scratch
    IndexBox changed;            // the box around the emission grid's voxels whose emission may have changed
    long long changedVoxels = 0; // those voxels (in a box per emitting region of the old or new map)
    int clusters = 0;            // the emitting clusters swept, each in its own box
    long long sweptVoxels = 0;   // voxels of those clusters' reach boxes (emission grid)
    double seconds = 0.0;        // emission evaluation + AE (on the emission grid)
  };

  explicit AmbientOcclusionVolume(const LaoSettings& settings = {});

  /// The T1 (scalar, any grid). Invalidates AL and AE.
  void SetAnatomy(const Volume& t1);
  /// The T1's transfer function; `unitMm` <= 0 takes its own opacity unit distance.
  /// Returns true when the opacity changed, so AL (and AE) will be recomputed.
  bool SetTransferFunction(const TransferFunction& tf, double unitMm = 0.0);
  void SetProgress(const LaoProgress& progress) { this->Progress = progress; }

  /// A new activity map (fMRI grid) shown through `emissionTf`; `fmriToT1` maps fMRI world
  /// to T1 world (RAS mm). Updates AE on the emission grid now.
  void SetActivity(const Volume& activity, const Eigen::Matrix4d& fmriToT1, const TransferFunction& emissionTf);
  /// With `on`, the next activities emit only where the T1 shows tissue (extinction > 0 on
  /// the emission grid; on a coarser grid a block with any tissue counts as tissue), see
  /// KeepEmissionInTissue. Off by default here: this class computes the LAO of the fields
  /// it is given, and GlowRequest::glowOnlyInTissue is the product's policy. Switching needs
  /// no recomputation: the next update goes by the difference to the emission AE holds.
  void SetGlowOnlyInTissue(bool on) { this->GlowOnlyInTissue = on; }

  /// AL in [0, 1] on the T1 grid (computed here if stale; reports progress).
  const Volume& AmbientLight();
  /// AE (RGB) on the T1 grid; zero before any activity. With an emission grid factor above 1
  /// it is interpolated from the emission grid here, when asked for (the live update does
  /// not pay for it).
  const Volume& AmbientEmission();
  /// cE (RGB) on the emission grid, as last set.
  const Volume& Emission() const { return this->CurrentEmission; }
  /// Extinction (per mm) on the T1 grid, and on the emission grid (the same when the factor is 1).
  const Volume& Extinction() const { return this->Tau; }
  const Volume& EmissionExtinction() const
  {
    return this->Settings.emissionGridFactor > 1 ? this->CoarseTau : this->Tau;
  }
  /// AE on the emission grid (the same as AmbientEmission() when the factor is 1): what the
  /// renderer uploads, over AmbientEmissionBox() only.
  const Volume& EmissionGridAmbientEmission();
  /// The box of the emission grid outside of which AE is exactly zero: the current emitting
  /// clusters' reach (R and a step upstream of them along any ray, plus the interpolation's
  /// margin), clipped to the grid; empty when nothing emits.
  IndexBox AmbientEmissionBox() const { return this->GlowBox; }
  /// The current emitting clusters (emission grid), as swept.
  const std::vector<IndexBox>& EmittingClusterBoxes() const { return this->Clusters; }
  const RayDirections& Directions() const { return this->Rays; }
  const EmissionUpdate& LastEmissionUpdate() const { return this->LastUpdate; }
  /// How many times AL has been computed (tests check it is not recomputed needlessly).
  int AmbientLightComputations() const { return this->LightComputations; }

private:
  void RecomputeEmissionLight();
  void EnsureEmissionLight();
  Volume& EmissionGridGlow() { return this->Settings.emissionGridFactor > 1 ? this->CoarseGlow : this->Glow; }
  std::vector<IndexBox> ReachOf(const std::vector<IndexBox>& clusters) const;

  LaoSettings Settings;
  LaoProgress Progress;
  Volume Anatomy, Tau, Light, Glow; // Glow: AE on the T1 grid (with a factor above 1, when asked for)
  Geometry EmissionGrid;
  Volume CoarseTau, CurrentEmission, Scratch, CoarseGlow; // on EmissionGrid; Scratch is zero between updates
  RayDirections Rays;
  EmissionReach Reach;
  AmbientEmissionSweeper Sweeper;                // prepared for EmissionExtinction()
  std::optional<EmissionTransfer> EmissionTable; // the last emission transfer function, tabulated
  std::vector<double> OpacityTable;
  std::vector<IndexBox> EmissionBoxes; // where the current emission may be non-zero (disjoint)
  std::vector<IndexBox> Clusters;      // the current emission's clusters
  std::vector<IndexBox> GlowReach;     // their reach: AE is zero outside these boxes
  IndexBox GlowBox;                    // the box around GlowReach
  IndexBox FineGlowBox;                // where Glow was last interpolated (factor above 1)
  bool LightValid = false, GlowValid = false, FineGlowValid = false, HaveTf = false, GlowOnlyInTissue = false;
  int LightComputations = 0;
  EmissionUpdate LastUpdate;
};

} // namespace neuroglow
