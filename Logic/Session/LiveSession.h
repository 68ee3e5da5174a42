#pragma once
// A live session: source -> recorder (disk first) -> a queue -> the SessionPipeline on one
// worker thread. The source's thread never waits for processing; the GUI (or the CLI) reads
// immutable SessionStatus snapshots and never blocks on the worker. If processing falls
// behind, the worker still motion-corrects and windows every volume but computes the map and
// its glow only for the newest one, and says so; nothing is ever dropped from the recording.
// Per volume it appends a line to OUT/timings.jsonl (arrival, recorded, processed and
// displayed times in seconds from the session's start, ms per stage) and each log line to
// OUT/session.log. At Stop() it writes
// the exports for conventional routines into OUT (see WriteSessionExports).

#include "AcquiredVolume.h"
#include "SessionPipeline.h"
#include "Source.h"

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

namespace neuroglow
{

class Recorder;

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
  std::string step;       // pre-live step being done ("co-registration", "AL")
  double stepFraction = 0.0;
  long received = 0, recorded = 0, notRecorded = 0;
  long processed = 0;     // motion-corrected and in the window
  long skipped = 0;       // recorded but not processed (late, unusable)
  long flagged = 0;       // processed with a motion quality flag
  long maps = 0;
  long queued = 0;        // waiting for processing
  long mapsSkipped = 0;   // volumes processed without a map while catching up
  double lastProcessingMs = 0.0;  // motion .. AE of the last volume
  double lastLatencyMs = 0.0;     // arrival -> map shown, last map
  std::shared_ptr<const ActivityMap> map;               // the latest map (value, p)
  std::shared_ptr<const Volume> shown;                 // as shown: from the threshold up
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity(); // once co-registered (RAS mm)
  std::vector<std::pair<long, MotionEstimate>> motion; // acquisition index, estimate
  std::vector<std::string> log;                        // the last lines, newest last
  long logLines = 0;                                   // lines ever logged (log holds the newest)
};

const char* PhaseName(SessionStatus::Phase phase);

class LiveSession final : public VolumeSink
{
public:
  /// Opens the source and reads the T1 (not yet started). Throws InputError on a bad source,
  /// T1, transfer function, or an output folder that holds a session.
  LiveSession(const SessionSettings& settings, const std::string& sourceUri, const std::string& outFolder);
  ~LiveSession() override;
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  void Start();
  /// Stops the source, processes what is queued, writes the exports. Idempotent.
  void Stop();
  std::shared_ptr<const SessionStatus> Status() const;
  /// True once the source is finished (a replay at its end) and everything is processed.
  bool Drained() const;
  /// Blocks until `processed` volumes are processed or skipped, or `seconds` pass; true if reached.
  bool WaitForProcessed(long processed, double seconds);

  // From the recorder (on the source's thread):
  void Deliver(AcquiredVolume volume) override;
  void Report(LogLevel level, const std::string& message) override;

private:
  void Work();
  void ProcessOne(AcquiredVolume volume, bool newestInQueue);
  void Publish(const std::function<void(SessionStatus&)>& change);
  double Seconds(SteadyTime t) const;

  SessionSettings Settings;
  std::string OutFolder;
  std::unique_ptr<Source> Input;
  std::unique_ptr<Recorder> Recording;
  SessionPipeline Pipeline;
  SteadyTime Started;
  std::FILE* Timings = nullptr;
  std::FILE* LogFile = nullptr; // OUT/session.log: every line the session reports
  std::mutex LogMutex;

  mutable std::mutex QueueMutex;
  std::condition_variable QueueChanged;
  struct Queued
  {
    AcquiredVolume volume;
    SteadyTime recorded;
  };
  std::deque<Queued> Queue;
  bool StopWorker = false, WorkerIdle = true;
  bool CatchingUp = false; // the worker's own: said when it starts and ends
  bool SaidWindowFull = false;
  std::thread Worker;

  mutable std::mutex StatusMutex;
  std::shared_ptr<const SessionStatus> Current;
  std::condition_variable StatusChanged;
  bool Running = false, Stopped = false;
};

} // namespace neuroglow
