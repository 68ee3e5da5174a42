#pragma once
// The glow's lighting as one immutable result, handed by its one owner (the live session's
// lighting worker, or the representation's own when there is no session) to every view that
// draws it: AL on the T1 grid and, for the newest activity map, its emission cE and ambient
// emission AE, each on the box of its grid where it is not zero. Versions say what changed,
// so a view uploads only that. The views answer through GlowFeedback: what they draw with
// (transfer functions, LAO settings), and when a map was shown.

#include "LaoSettings.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <Eigen/Core>

#include <chrono>
#include <memory>

namespace neuroglow
{

/// What a view draws with: the owner lights for it. The T1's opacity (AL, AE), the emission
/// transfer function (cE, AE) and the LAO settings decide the lighting; the T1's colours do not.
struct GlowRequest
{
  TransferFunction t1;       // the T1's, as its volume property has it (opacity per its unit distance)
  TransferFunction emission; // the activity's emission: cE = colour x opacity per mm
  bool haveEmission = false; // false: nothing glows
  LaoSettings lao;
  bool ambientLight = true;    // LAO on: AL (and AE) wanted
  bool ambientEmission = true; // the glow lights the tissue: AE wanted
  /// The glow (cE, and the AE it casts) only where the T1's transfer function shows tissue
  /// (opacity > 0): the paper's guarantee that activity is shown only where there is brain
  /// as the operator's transfer function defines it. False: wherever the map glows, e.g. to
  /// see an activation the T1's mask has cut off.
  bool glowOnlyInTissue = true;
};

/// Whether two LAO settings give the same lighting.
bool SameLaoSettings(const LaoSettings& a, const LaoSettings& b);

/// The way back from a view to the lighting's owner (any thread; cheap, never blocks on lighting).
class GlowFeedback
{
public:
  using Clock = std::chrono::steady_clock;
  virtual ~GlowFeedback() = default;
  /// What the view draws with; the owner relights in the background when that changes the
  /// lighting, and the view keeps drawing the previous lighting meanwhile.
  virtual void Request(const GlowRequest& request) = 0;
  /// The view holds map `mapId`'s glow textures since `uploaded` and has been asked to draw
  /// them; `frameDone` is when that frame finished.
  virtual void Displayed(long mapId, Clock::time_point uploaded, Clock::time_point frameDone) = 0;
};

struct GlowLight
{
  /// AL in [0, 1] on the T1 grid; null until computed (or when LAO is off): draw without LAO.
  std::shared_ptr<const Volume> ambientLight;
  long lightVersion = 0;            // changes with ambientLight
  int ambientLightComputations = 0; // by its owner so far (a colour edit must not recompute AL)
  /// cE (RGB per mm) on a box of the T1 grid (same spacing and axes; its origin says where);
  /// null: nothing glows.
  std::shared_ptr<const Volume> emission;
  /// AE (RGB) on a box of the emission grid (the T1's, or one LaoSettings::emissionGridFactor
  /// times coarser); zero outside it; null: none.
  std::shared_ptr<const Volume> ambientEmission;
  long glowVersion = 0; // changes with emission, ambientEmission and the field of view
  long mapId = -1;      // the map they show (the live session's acquisition index); -1: none
  /// The activity map's grid and fMRI world -> T1 world (RAS mm): the fMRI field of view.
  Geometry activityGrid;
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  std::weak_ptr<GlowFeedback> feedback; // the owner
};

} // namespace neuroglow
