#pragma once
// The processing of one live run, volume by volume, with no threads of its own (LiveSession
// runs it on its worker): before the live phase, the T1 is read and the first volume is
// co-registered to it (Mattes MI); then each volume is motion-corrected to the first (rigid,
// warm start), realigned, added to the sliding window, and, when asked, the activity map is
// computed with the map as shown (from the display threshold up). The shown map's lighting
// (AL, cE, AE) is not computed here: LiveSession hands it to its GlowLightingWorker.
// Times are seconds from the run's start (index x TR); stage times in milliseconds.

#include "AcquiredVolume.h"
#include "Coregistration.h"
#include "LaoSettings.h"
#include "MotionCorrector.h"
#include "RunQuality.h"
#include "SlidingWindowActivity.h"
#include "TransferFunction.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace neuroglow
{

struct SessionSettings
{
  SessionSettings() { this->lao.emissionGridFactor = 2; } // AE on 2 mm: 8x less work, little lost
  ActivitySettings activity;            // period, window, method (trS from the source)
  MotionCorrectionSettings motion;
  CoregistrationSettings coregistration;
  LaoSettings lao;
  std::string t1Path;                   // the subject's T1 (NIfTI)
  std::string t1TransferFunction;       // ParaView preset for the T1 (AL)
  std::string emissionTransferFunction; // ParaView preset for the activity's emission (AE)
  bool illumination = true;             // light the shown map: AL, and cE and AE per map (GlowLightingWorker)
  /// The glow shows the map once the window is full, where it reaches `showAbove` (rho for CCA, t for GLM; <= 0 takes
  /// the method's default: rho 0.9, t 5). Noise voxels of a windowed CCA map are far from 0
  /// (the 90th percentile of rho in the brain is about 0.7 on the simulated runs, the 99th
  /// 0.87; active voxels' median 0.92), so without a threshold the whole brain glows
  /// faintly and AE must be recomputed everywhere on every volume. The default is set for
  /// the default 80 s window at TR 2 s (40 volumes): noise rho grows as the window shrinks
  /// (at 20 volumes most of the brain passes 0.9), so a shorter window needs a higher value.
  double showAbove = 0.0;
  /// Also require significance: Benjamini-Hochberg FDR at this q over the brain (0: off, the
  /// default). The window's p-values are conservative when residual motion makes the noise
  /// look autocorrelated (its AR(1) correction shrinks the effective samples), so on real
  /// runs with motion this can leave nothing to show.
  double fdrQ = 0.0;
  double defaultTrS = 2.0;              // when the source does not know the TR
  /// The run's clock: an acquisition's time is (index - runStartIndex) x TR + triggerOffsetS,
  /// whichever volume came first, so that a late start or a gap keeps the paradigm's phase.
  /// -1: the source's own numbering of the run's first acquisition (DICOM 1, otherwise 0).
  long runStartIndex = -1;
  double triggerOffsetS = 0.0;          // the first acquisition's time after the paradigm's start (s)
  // What LiveSession makes of each map besides the glow:
  bool sliceMosaic = true;              // the map in the slice mosaic (the GUI's 2D view, frames)
  std::string framesFolder;             // when set: that mosaic as frame_NNNNNN.png per map
  bool exportEachMap = false;           // OUT/maps/activity_NNNNNN.nii.gz per map
  /// Volumes waiting for processing whose voxels LiveSession keeps in memory; the others wait
  /// as their recorded files. 8 fMRI volumes are a few MB; a scanner paced at its TR leaves
  /// only the pre-live steps' backlog (a few volumes).
  std::size_t queuedInMemory = 8;
};

/// The run's TR (s): the first volume's when it carries one, else the settings', else their default.
double RunTrS(double firstVolumeTrS, const SessionSettings& settings);

/// What processing one volume did, stage by stage (ms).
struct VolumeProcessing
{
  long index = 0;
  double acquisitionS = 0.0;  // index x TR from the first volume
  MotionEstimate motion;
  VolumeQuality quality;      // FD, DVARS, global signal, spike
  bool processed = false;     // motion-corrected and in the window
  bool mapComputed = false;
  std::string problem;        // why it was not processed, one line
  double fdrThreshold = 0.0;  // p at or below which the map is shown (0: none passed)
  bool windowFull = false;
  double showThreshold = 0.0; // the map is shown from this value up (infinite before the window is full)
  long shownVoxels = 0;       // voxels at or above it
  double motionMs = 0, realignMs = 0, windowMs = 0, mapMs = 0;
};

class SessionPipeline
{
public:
  /// Progress of the pre-live step: its name ("co-registration") and 0..1.
  using Progress = std::function<void(const std::string&, double)>;

  /// Reads the T1; throws InputError when it is unusable.
  explicit SessionPipeline(const SessionSettings& settings);

  /// The pre-live step on the run's first usable volume: co-registration. Times
  /// count from acquisition `runStartIndex` (the run's first acquisition, which may not
  /// have come; -1: this one). Throws InputError when it cannot serve as the reference.
  void Prepare(const AcquiredVolume& first, const Progress& progress = {}, long runStartIndex = -1);
  bool Prepared() const { return this->Corrector != nullptr; }

  /// Motion correction and the window; with `computeMap` also the map and the map as shown.
  VolumeProcessing Process(const AcquiredVolume& volume, bool computeMap);
  /// The map from the current window, exact everywhere (p-values when asked; the exports');
  /// empty before the window is ready. The live map (LatestMap) is exact only where it can be shown.
  std::optional<ActivityMap> Map(bool pvalues) const;

  /// Voxel (i, j, k) of the fMRI grid through the window: acquisition times (s), motion-corrected values.
  std::vector<std::pair<double, float>> TimeCourse(const std::array<int, 3>& voxel) const;
  /// The fMRI voxel holding a T1 world point (RAS mm); empty before Prepare or off the grid.
  std::optional<std::array<int, 3>> FmriVoxelAt(const Eigen::Vector3d& t1WorldMm) const;

  /// The latest live map: exact where it reaches the display threshold, 0 where a bound
  /// shows it cannot (ActivityMap::exactFrom).
  const std::shared_ptr<const ActivityMap>& LatestMap() const { return this->Latest; }
  /// The activity's brain mask (fMRI grid; empty before Prepare).
  const std::vector<unsigned char>& BrainMask() const;
  /// The latest map as shown and glowing: the map from the threshold up, 0 elsewhere.
  const std::shared_ptr<const Volume>& LatestShown() const { return this->Shown; }
  const Eigen::Matrix4d& FmriToT1() const { return this->Coregistered.fmriToT1; }
  const CoregistrationResult& Coregistration() const { return this->Coregistered; }
  const std::vector<MotionEstimate>& Motion() const;
  /// The run's quality so far (per volume; tSNR; the summary for the exports).
  const RunQuality& Quality() const { return this->QualityOfRun; }
  const Eigen::Vector3d& MotionCentre() const;
  const Geometry& FmriGrid() const { return this->Grid; }
  double TrS() const { return this->Settings.activity.trS; }
  /// The run's clock (s) at acquisition `index` (after Prepare).
  double AcquisitionS(long index) const;
  const Volume& T1() const { return *this->Anatomy; }
  const std::shared_ptr<const Volume>& SharedT1() const { return this->Anatomy; }

private:
  SessionSettings Settings;
  std::shared_ptr<const Volume> Anatomy;
  CoregistrationResult Coregistered;
  Geometry Grid;
  long FirstIndex = 0;
  std::unique_ptr<MotionCorrector> Corrector;
  std::unique_ptr<SlidingWindowActivity> Window;
  RunQuality QualityOfRun;
  std::shared_ptr<const ActivityMap> Latest;
  std::shared_ptr<const Volume> Shown;
};

} // namespace neuroglow
