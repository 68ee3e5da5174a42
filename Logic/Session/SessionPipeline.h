#pragma once
// The processing of one live run, volume by volume, with no threads of its own (LiveSession
// runs it on its worker): before the live phase, the T1 is read, its brain extracted for
// display (PrepareDisplay, no volume needed) and the first volume co-registered to the whole
// T1 (Mattes MI); then each volume is motion-corrected to the first (rigid,
// warm start), realigned, added to the sliding window, and, when asked, the activity map is
// computed with the map as shown (from the display threshold up). The shown map's lighting
// (AL, cE, AE) is not computed here: LiveSession hands it to its GlowLightingWorker.
// Times are seconds from the run's start (index x TR); stage times in milliseconds.

#include "AcquiredVolume.h"
#include "BrainExtraction.h"
#include "Coregistration.h"
#include "FeedbackOptions.h"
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

/// What decides where the live map glows.
enum class ThresholdKind
{
  Fdr,      // Benjamini-Hochberg over the brain at false-discovery rate q (value: q)
  P,        // uncorrected p (value: p)
  Statistic // the raw statistic (value: rho for CCA, t for GLM; <= 0: rho 0.9, t 5)
};

/// Default: Benjamini-Hochberg at q 0.05 over the brain, graded by the statistic: a statement
/// of error rate whose meaning does not change with the window, as a raw rho's does. The
/// p-values under it are measured calibrated (Testing/Benchmarks/calibration: within about 25%
/// of nominal at p 0.05 on the real resting runs and on simulated white, AR and 1/f noise).
/// Under strong head motion the noise's autocorrelation rises and q shows less: honestly, as
/// the data then support less (measured in Testing/Benchmarks/activity/motion_nuisance.md).
inline constexpr double DefaultFdrQ = 0.05;
struct GlowThreshold
{
  ThresholdKind kind = ThresholdKind::Fdr;
  double value = DefaultFdrQ;
};

/// The glow is graded: a shown voxel's glow level (the shown map's value, what the emission
/// transfer function takes) runs from GlowFloor at the threshold's statistic to 1 at the
/// scale's top (rho 1 for CCA, three times the threshold's t for GLM). The NeuroGlow Emission
/// preset is dark up to 0.3 and ramps from there to white at 1, so a voxel just over the
/// threshold glows dim red and a strong activation near white. Not shown: 0.
constexpr double GlowFloor = 0.4;

/// The threshold the operator's options give (CLI and plugin alike): a statistic when
/// showAbove > 0, else an uncorrected p when pBelow > 0, else FDR at fdrQ (by default
/// DefaultFdrQ); fdrQ 0 too: the method's default statistic (rho 0.9, t 5).
GlowThreshold ChooseGlowThreshold(double showAbove, double pBelow, double fdrQ);

struct SessionSettings
{
  SessionSettings() { this->lao.emissionGridFactor = 2; } // AE on 2 mm: 8x less work, little lost
  ActivitySettings activity;                              // period, window, method (trS from the source)
  MotionCorrectionSettings motion;
  CoregistrationSettings coregistration;
  LaoSettings lao;
  std::string t1Path;                   // the subject's T1: NIfTI, or a DICOM series folder (ReadAnatomy)
  std::string t1TransferFunction;       // ParaView preset for the T1 (AL)
  std::string emissionTransferFunction; // ParaView preset for the activity's emission (AE)
  bool illumination = true;             // light the shown map: AL, and cE and AE per map (GlowLightingWorker)
  /// The T1 shown and lit (AL): the brain alone (Auto; the scalp would hide the glow) or the
  /// whole T1; the template's folder ("": DefaultBrainTemplateFolder()). Co-registration and
  /// the slice mosaic keep the whole T1.
  BrainChoice brain = BrainChoice::Auto;
  std::string brainTemplate;
  /// The glow shows the map once the window is full, where it passes this threshold (task
  /// activation only: positive values), graded above it (GlowFloor). A raw statistic's
  /// meaning depends on the window: noise rho of a windowed CCA grows as the window shrinks
  /// (at 40 volumes the 90th percentile in the brain is about 0.7, at 20 most of it passes
  /// 0.9); FDR q does not (see GlowThreshold), hence the default.
  GlowThreshold glowThreshold;
  /// Censoring: a volume whose FD is above motion.fdThresholdMm is recorded, corrected and in
  /// the QA, but left out of the window and the whole-run map (spin history and interpolation
  /// residue of a sudden move would otherwise enter the statistic). Off by default.
  bool censorHighMotion = false;
  double defaultTrS = 2.0; // when the source does not know the TR
  /// The run's clock: an acquisition's time is (index - runStartIndex) x TR + triggerOffsetS,
  /// whichever volume came first, so that a late start or a gap keeps the paradigm's phase.
  /// -1: the source's own numbering of the run's first acquisition (DICOM 1, otherwise 0).
  long runStartIndex = -1;
  double triggerOffsetS = 0.0; // the first acquisition's time after the paradigm's start (s)
  // What LiveSession makes of each map besides the glow:
  bool sliceMosaic = true;    // the map in the slice mosaic (the GUI's 2D view, frames)
  std::string framesFolder;   // when set: that mosaic as frame_NNNNNN.png per map
  bool exportEachMap = false; // OUT/maps/activity_NNNNNN.nii.gz per map
  /// Volumes waiting for processing whose voxels LiveSession keeps in memory; the others wait
  /// as their recorded files. 8 fMRI volumes are a few MB; a scanner paced at its TR leaves
  /// only the pre-live steps' backlog (a few volumes).
  std::size_t queuedInMemory = 8;
  /// Neurofeedback (docs/feedback.md): the regions and the value's settings (none: off), the
  /// feedback.jsonl whose values a sham session shows, the serial trigger device ("": none).
  FeedbackOptions feedback;
  std::string feedbackSham;
  std::string triggerDevice;
};

/// The run's TR (s): the first volume's when it carries one, else the settings', else their default.
double RunTrS(double firstVolumeTrS, const SessionSettings& settings);

/// What processing one volume did, stage by stage (ms).
struct VolumeProcessing
{
  long index = 0;
  double acquisitionS = 0.0; // index x TR from the first volume
  MotionEstimate motion;
  VolumeQuality quality;  // FD, DVARS, global signal, spike
  bool processed = false; // motion-corrected (and in the window unless censored)
  bool censored = false;  // FD above the threshold with censoring on: not in the window
  bool mapComputed = false;
  std::string problem;       // why it was not processed, one line
  double fdrThreshold = 0.0; // p at or below which the map is shown (FDR and P; 0: none passed)
  bool windowFull = false;
  /// The statistic at the threshold (the smallest shown; infinite before the window is
  /// full or when nothing passes) and at the top of the glow's scale (GlowFloor).
  double showThreshold = 0.0;
  double glowTop = 0.0;
  long shownVoxels = 0; // voxels at or above it
  double motionMs = 0, realignMs = 0, windowMs = 0, mapMs = 0;
};

class SessionPipeline
{
public:
  /// Progress of the pre-live step: its name ("co-registration") and 0..1.
  using Progress = std::function<void(const std::string&, double)>;

  /// Reads the T1; throws InputError when it is unusable.
  explicit SessionPipeline(const SessionSettings& settings);

  /// The pre-live step on the T1 alone (no volume needed): the T1 to display, the brain
  /// extracted when the settings ask for it ("brain extraction" progress), else the whole
  /// T1; never throws for want of a template (the result's note says why then).
  const T1ForDisplay& PrepareDisplay(const Progress& progress = {});
  /// The T1 as shown and lit: the brain alone after PrepareDisplay with Auto, else the whole T1.
  const std::shared_ptr<const Volume>& DisplayedT1() const { return this->Display.t1; }
  /// The brain mask (T1 grid) and T1 -> template affine, when the brain was extracted.
  const std::optional<BrainExtractionResult>& Brain() const { return this->Display.brain; }

  /// The pre-live step on the run's first usable volume: co-registration. Times
  /// count from acquisition `runStartIndex` (the run's first acquisition, which may not
  /// have come; -1: this one). Throws InputError when it cannot serve as the reference.
  void Prepare(const AcquiredVolume& first, const Progress& progress = {}, long runStartIndex = -1);
  bool Prepared() const { return this->Corrector != nullptr; }

  /// Called with each motion-corrected volume before its map is computed (the neurofeedback,
  /// which must not wait for the map).
  using CorrectedVolume = std::function<void(const VolumeProcessing&, const Volume& corrected)>;
  /// Motion correction and the window; with `computeMap` also the map and the map as shown.
  VolumeProcessing Process(const AcquiredVolume& volume, bool computeMap, const CorrectedVolume& corrected = {});
  /// The map from the current window, exact everywhere (p-values when asked; the exports');
  /// empty before the window is ready. The live map (LatestMap) is exact only where it can be shown.
  std::optional<ActivityMap> Map(bool pvalues) const;
  /// The map over the whole run so far (every processed volume; the session's main result),
  /// exact everywhere; empty before it is ready.
  std::optional<ActivityMap> WholeRunMap(bool pvalues) const;
  /// Processed volumes in the whole-run map (censored ones are not).
  int WholeRunVolumes() const;
  /// The sliding window's length in volumes (0 before Prepare).
  int WindowVolumes() const;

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
  ActivityMethod Method() const { return this->Settings.activity.method; }
  /// One line for the operator: which voxels glow and the glow's scale, for a processed map.
  std::string GlowLegend(const VolumeProcessing& p) const;
  /// The run's clock (s) at acquisition `index` (after Prepare).
  double AcquisitionS(long index) const;
  const Volume& T1() const { return *this->Anatomy; }
  const std::shared_ptr<const Volume>& SharedT1() const { return this->Anatomy; }

private:
  SessionSettings Settings;
  std::shared_ptr<const Volume> Anatomy;
  T1ForDisplay Display; // the whole T1 until PrepareDisplay
  CoregistrationResult Coregistered;
  Geometry Grid;
  long FirstIndex = 0;
  std::unique_ptr<MotionCorrector> Corrector;
  std::unique_ptr<SlidingWindowActivity> Window;
  std::unique_ptr<SlidingWindowActivity> WholeRun;

  /// Where the live map glows, and how brightly: fills p's threshold fields and `shown`.
  void Grade(const ActivityMap& map, VolumeProcessing& p, Volume& shown) const;
  /// What the live map must be exact for (the glow's threshold), once the window is full.
  MapRequest LiveRequest(bool windowFull) const;
  /// The raw-statistic threshold (Statistic kind), the method's default for value <= 0.
  double StatisticThreshold() const;
  RunQuality QualityOfRun;
  std::shared_ptr<const ActivityMap> Latest;
  std::shared_ptr<const Volume> Shown;
};

} // namespace neuroglow
