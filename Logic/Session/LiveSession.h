#pragma once
// A live session: source -> recorder (disk first) -> a queue -> the SessionPipeline on one
// worker thread -> the shown map to the GlowLightingWorker, the one owner of the glow's
// lighting (AL from the T1 once and whenever a view's opacity changes, cE and AE per map, on
// its own thread, so the next volume is motion-corrected while the last map is lit) -> an
// immutable GlowLight in the status, which the views upload and draw. The source's thread
// never waits for processing; the GUI (or the CLI) reads immutable SessionStatus snapshots
// and never blocks on the worker. If processing falls behind, the worker still
// motion-corrects and windows every volume but computes the map only for the newest one, and
// says so; nothing is ever dropped from the recording.
// The queue holds at most SessionSettings::queuedInMemory volumes' voxels; the others wait as
// their recorded files and are read back (SHA-256 checked) when their turn comes, so a long
// backlog costs disk reads, not memory. A session can be resumed in its folder (after a
// crash or a stop): the recording is continued and its volumes refill the window first.
// Per volume it appends a line to OUT/timings.jsonl (TimingsLog: arrival, processed, lit,
// displayed and frame-done times in seconds from the session's start, ms per stage) and each
// log line to OUT/session.log. At Stop() it writes the exports for conventional routines into OUT (see
// WriteSessionExports) and the last map in the slice mosaic, activity_mosaic.png.

#include "AcquiredVolume.h"
#include "DicomIdentity.h"
#include "GlowLightingWorker.h"
#include "Recorder.h"
#include "SessionFeedback.h"
#include "SessionPipeline.h"
#include "SliceMosaic.h"
#include "Source.h"
#include "TimingsLog.h"

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <thread>

namespace neuroglow
{

/// One voxel through the sliding window: what the map at that voxel was computed from.
struct VoxelTimeCourse
{
  bool picked = false;                                 // false: the latest map's peak
  std::array<int, 3> voxel{ -1, -1, -1 };              // fMRI grid index; -1 before the first map
  Eigen::Vector3d t1WorldMm = Eigen::Vector3d::Zero(); // the voxel's centre in T1 world (RAS)
  float mapValue = 0.0f;                               // the latest map there (rho or t)
  /// The live map is exact only where it can be shown: 0 there can mean "below this" (rho).
  double mapExactFrom = 0.0;
  std::vector<double> timeS; // acquisition times, s from the run's start
  std::vector<float> value;  // the motion-corrected signal
};

/// What the session looks like now; the GUI's only view of it.
struct SessionStatus
{
  enum class Phase
  {
    Waiting,   // for the first volume
    Preparing, // co-registration, AL
    Live,
    Stopped
  };
  Phase phase = Phase::Waiting;
  std::string step; // pre-live step being done ("co-registration")
  double stepFraction = 0.0;
  double lightFraction = 1.0; // < 1 while AL is being computed (the previous AL, if any, still shown)
  long received = 0, recorded = 0, notRecorded = 0;
  long processed = 0; // motion-corrected and in the window
  long skipped = 0;   // recorded but not processed (late, unusable)
  long flagged = 0;   // processed with a motion quality flag
  long maps = 0;
  long queued = 0;                        // waiting for processing
  long queuedOnDisk = 0;                  // of those, waiting as their recorded files (not held in memory)
  long refilled = 0;                      // resumed: volumes of the recording processed again to refill the window
  long mapsSkipped = 0;                   // volumes processed without a map while catching up
  double lastProcessingMs = 0.0;          // motion .. map of the last volume
  double lastLatencyMs = 0.0;             // arrival -> displayed (TimingsLog), the last map shown
  long lastShownMap = -1;                 // its acquisition index
  std::shared_ptr<const ActivityMap> map; // the latest map (value, p)
  std::shared_ptr<const Volume> shown;    // as shown: from the threshold up
  std::string glowLegend;                 // which voxels glow, and the glow's scale
  std::shared_ptr<const GlowLight> light; // its lighting, for the views (null: no illumination)
  /// The T1 as shown and lit (T1 grid): the brain alone once extracted (SessionSettings::brain),
  /// the whole T1 before that or without it. What a view should draw the glow in.
  std::shared_ptr<const Volume> t1;
  double brainFraction = 1.0; // < 1 while the brain is being extracted (beside the processing)
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity(); // once co-registered (RAS mm)
  std::vector<std::pair<long, MotionEstimate>> motion;    // acquisition index, estimate
  std::vector<VolumeQuality> quality;                     // per processed volume, as `motion`
  double fdThresholdMm = 0.9;                             // FD above it: a volume to censor
  std::vector<std::string> log;                           // the last lines, newest last
  long logLines = 0;                                      // lines ever logged (log holds the newest)
  std::shared_ptr<const SliceMosaic> mosaicLayout;        // the slice mosaic's layout (for picking)
  std::shared_ptr<const MosaicImage> mosaic;              // the latest shown map in it (the T1 alone before)
  VoxelTimeCourse probe;                                  // the picked voxel, or the map's peak
  // The acquisition clock and the design, for the subject's cue and the time course's plot:
  TaskDesign design;
  std::vector<double> contrast; // its weights (empty: every condition +1)
  double trS = 0.0;             // of the run (0 before the first volume)
  long firstIndex = -1;         // acquisition index of the run's first volume (a copy: the session keeps its own)
  double clockOffsetS = 0.0;    // the run's first acquisition's time on the paradigm's clock (s)
  long lastIndex = -1;          // and of the newest one received
  SteadyTime lastArrival{};     // when the newest one arrived
  /// The first fMRI volume's Patient ID differs from the DICOM T1's (PatientMismatch): the
  /// line to show in red; empty when they agree or there is nothing to compare.
  std::string patientMismatch;
  /// The newest neurofeedback value sent (none without --roi, or before the first).
  std::optional<FeedbackValue> feedback;
};

const char* PhaseName(SessionStatus::Phase phase);

/// What the subject is asked to do now.
enum class Cue
{
  None, // no run (not started, stopped, or no volume for 3 TR: the scanner has stopped)
  Task,
  Rest
};
/// The paradigm's block at `now` on the acquisition clock: the newest volume's acquisition
/// time from the run's start plus the time since it arrived. Arrival comes after the scanner
/// has reconstructed the volume, so the cue runs late by that (typically well under a TR).
Cue ParadigmCue(const SessionStatus& status, SteadyTime now);

class LiveSession final : public VolumeSink
{
public:
  /// Opens the source and reads the T1 (not yet started). Throws InputError on a bad source,
  /// T1, transfer function, or an output folder that holds a session. With
  /// RecordingStart::Resume, `outFolder` must hold a session: its recording is continued (see
  /// Recorder) and Start() first queues the recorded volumes, which are motion-corrected
  /// again (against the same first volume) and refill the window; timings and the log go on.
  LiveSession(const SessionSettings& settings, const std::string& sourceUri, const std::string& outFolder,
    RecordingStart start = RecordingStart::New);
  ~LiveSession() override;
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  void Start();
  /// Stops the source, processes what is queued, writes the exports. Idempotent.
  void Stop();
  std::shared_ptr<const SessionStatus> Status() const;
  /// True once the source is finished (a replay at its end) and everything is processed and lit.
  bool Drained() const;
  /// Blocks until `processed` volumes are processed or skipped, or `seconds` pass; true if reached.
  bool WaitForProcessed(long processed, double seconds);
  /// The voxel whose time course the status carries: the one at a T1 world point (RAS mm),
  /// or, with none, the latest map's peak. Taken by the worker at once, also between volumes.
  /// Call from the thread that starts and stops the session.
  void SetProbe(const std::optional<Eigen::Vector3d>& t1WorldMm);
  /// A scanner trigger pulse now (the operator's trigger key, or a USB trigger box typing
  /// "5"): the timings of that acquisition count from it. Any thread.
  void PulseTrigger() { this->Feedback->Triggers().Pulse(); }

  // From the recorder (on the source's thread):
  void Deliver(AcquiredVolume volume) override;
  void Report(LogLevel level, const std::string& message) override;

private:
  void Work();
  void ProcessOne(AcquiredVolume volume, bool newestInQueue, bool refill);
  /// A late volume, or one before the pipeline could be prepared: recorded, counted, not processed.
  void SkipUnusable(const AcquiredVolume& volume, nlohmann::json line);
  /// The status after a processed volume (counts, motion, QA, the newest map and legend).
  void PublishProcessed(
    long index, const VolumeProcessing& p, std::shared_ptr<const MosaicImage> mosaic, bool catchingUp, double totalMs);
  /// The pre-live step on `volume`; false (reported) when it cannot be the motion reference.
  bool PrepareOn(const AcquiredVolume& volume);
  /// The pre-live step on the T1 alone, on a thread of its own from Start() (the worker goes
  /// on with the first volumes meanwhile): the brain extracted for display, then handed to
  /// the lighting (AL) and the status.
  void PrepareDisplay();
  /// Stage times, motion and the window's news into the volume's timings line and the log.
  void Describe(const VolumeProcessing& p, nlohmann::json& line);
  /// The new map to the lighting, the slice mosaic and the exports.
  std::shared_ptr<const MosaicImage> ShowNewMap(long index, nlohmann::json& line);
  void SayCatchingUp(bool catchingUp, long index);
  void StartLighting();
  void PublishLatency(std::optional<double> latencyMs, long mapId);
  void Publish(const std::function<void(SessionStatus&)>& change);
  void UpdateProbe(); // the probe's time course from the window (worker, or no worker running)
  /// The new map in the slice mosaic, and as a frame when asked for.
  std::shared_ptr<const MosaicImage> ShowMap(long index);
  void ExportMap(long index); // OUT/maps/activity_NNNNNN.nii.gz
  double Seconds(SteadyTime t) const;
  /// On the first volume (the source's thread): its DICOM file's Patient ID against the T1's,
  /// said loudly and put in the status when they differ.
  void ComparePatientOnce(const std::string& origin);

  SessionSettings Settings;
  std::string OutFolder;
  std::unique_ptr<Source> Input;
  std::unique_ptr<Recorder> Recording;
  SessionPipeline Pipeline;
  SteadyTime Started;
  std::FILE* Timings = nullptr;
  std::unique_ptr<TimingsLog> TimingLines; // writes into Timings
  std::FILE* LogFile = nullptr;            // OUT/session.log: every line the session reports
  std::mutex LogMutex;

  mutable std::mutex QueueMutex;
  std::condition_variable QueueChanged;
  struct Queued
  {
    AcquiredVolume volume; // no voxels while parked
    SteadyTime recorded;
    bool parked = false;          // waiting as its recorded file (volume.recordedFile)
    std::optional<Geometry> grid; // parked from memory: the grid as it came (the file's is float32)
    bool refill = false;          // from the recording before a resume
  };
  /// A parked volume's voxels, read back from its recorded file and checked against its digest.
  static Volume ReadBack(const Queued& queued);
  std::deque<Queued> Queue;
  std::size_t InMemory = 0; // queued volumes holding their voxels
  bool Resuming = false;
  std::optional<Eigen::Vector3d> Probe; // guarded by QueueMutex, as is ProbeChanged
  bool ProbeChanged = false;
  bool StopWorker = false, WorkerIdle = true;
  bool CatchingUp = false; // the worker's own: said when it starts and ends
  bool SaidWindowFull = false, SaidGlowing = false;
  long RunFirstIndex = -1; // the run's first acquisition (guarded by QueueMutex)
  std::vector<std::pair<long, MotionEstimate>> MotionByAcquisition; // the worker's
  std::shared_ptr<GlowLightingWorker> Lighting;                     // null without illumination
  std::thread Worker;
  std::thread BrainWork;                             // PrepareDisplay, from Start() to Stop()
  std::atomic<bool> BrainReady{ false };             // its T1 is handed out (or the whole T1's, with a warning)
  std::shared_ptr<const SliceMosaic> Mosaic;         // when sliceMosaic or framesFolder is set
  bool FrameFailed = false, MapExportFailed = false; // said once each
  std::unique_ptr<SessionFeedback> Feedback;         // every call a no-op without regions
  std::optional<DicomIdentity> T1Identity;           // a DICOM T1's (AnatomyIdentity)
  bool PatientCompared = false;                      // the source thread's

  mutable std::mutex StatusMutex;
  std::shared_ptr<const SessionStatus> Current;
  std::condition_variable StatusChanged;
  bool Running = false, Stopped = false;
};

} // namespace neuroglow
