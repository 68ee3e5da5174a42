#pragma once
// The one computation of the glow's lighting for a T1 and its activity maps, with no threads
// of its own (GlowLightingWorker runs it off the render thread). It follows what the views
// draw with (GlowRequest) and does only the work a change needs:
//  - AL when the anatomy, the T1's opacity or the LAO settings change (the T1's colours do
//    not matter to it), through AmbientOcclusionVolume;
//  - for each new map: cE on the T1 voxels that may glow (what the ray caster shows) and AE,
//    incrementally (AmbientOcclusionVolume); again from the current map when the emission
//    transfer function or the opacity changes.
// Results go out as an immutable GlowLight, AL and the glow versioned apart, each volume
// cropped to the box where it is not zero.

#include "AmbientOcclusionVolume.h"
#include "GlowLight.h"
#include "IndexBox.h"

#include <memory>
#include <optional>
#include <string>

namespace neuroglow
{

class GlowLighting
{
public:
  /// What a change leaves to be done.
  struct Work
  {
    bool light = false; // AL
    bool glow = false;  // cE and AE of the current map
    std::string why;    // what changed, for the log ("the T1's opacity", ...); empty: nothing
  };

  GlowLighting();

  /// The T1 (scalar, any grid): everything is to be redone. Throws InputError when unusable.
  Work SetAnatomy(std::shared_ptr<const Volume> t1);
  /// What the views now draw with. Throws InputError on unusable LAO settings.
  Work Apply(const GlowRequest& request);
  /// A new activity map (fMRI grid, scalar); `fmriToT1` maps fMRI world to T1 world (RAS mm).
  Work SetActivity(std::shared_ptr<const Volume> map, const Eigen::Matrix4d& fmriToT1, long mapId);

  /// Computes AL (nothing when it is not wanted or there is no anatomy or request yet);
  /// `progress` gets 0..1 and may throw to abandon the computation (the previous AL stays).
  void UpdateAmbientLight(const LaoProgress& progress = {});
  /// Computes cE and AE of the current map (none when nothing glows).
  void UpdateGlow();

  /// Gives up what is pending after a failure (the previous results stay as they are).
  void SkipPending() { this->Pending = Work(); }

  /// The lighting so far (the feedback pointer is the caller's to set).
  const GlowLight& Result() const { return this->Current; }
  /// Whether AL / the glow are up to date with the inputs.
  bool LightPending() const { return this->Pending.light; }
  bool GlowPending() const { return this->Pending.glow; }
  int AmbientLightComputations() const { return this->LightComputations; }
  /// Milliseconds the last UpdateGlow took (cE + AE).
  double LastGlowMs() const { return this->GlowMs; }

private:
  bool Ready() const; // anatomy and a request: something can be computed
  void ResetOcclusion();
  void ClearGlow();
  /// The T1's extinction for KeepEmissionInTissue: AO's when LAO is on, else one of its own,
  /// which Apply recomputes when the T1's opacity table changes (UpdateOwnTissue, true: it
  /// changed) and a new anatomy drops; not tabulated again for every map.
  const Volume& TissueExtinction();
  bool UpdateOwnTissue(const TransferFunction& t1);

  std::shared_ptr<const Volume> Anatomy;
  std::optional<GlowRequest> Wanted;
  std::unique_ptr<AmbientOcclusionVolume> Occlusion; // for the anatomy and Wanted->lao
  std::shared_ptr<const Volume> Map;
  Eigen::Matrix4d MapToT1 = Eigen::Matrix4d::Identity();
  long MapId = -1;
  std::vector<double> TissueTable; // the own tissue extinction's opacity table (LAO off)
  Volume TissueTau;
  GlowLight Current;
  Work Pending;
  int LightComputations = 0;
  double GlowMs = 0.0;
};

/// Whether two emission transfer functions give the same cE for every activity value (their
/// colour x opacity, sampled over both ranges).
bool SameEmission(const TransferFunction& a, const TransferFunction& b);

/// The box of `grid` as a grid of its own (same spacing and axes, origin at its first voxel).
Geometry SubGrid(const Geometry& grid, const IndexBox& box);

/// The part of `volume` in `box` (voxel indices of its grid) as a volume of its own on that
/// sub-grid (same spacing and axes, origin at the box's first voxel).
Volume Crop(const Volume& volume, const IndexBox& box);

} // namespace neuroglow
