#include "LiveSession.h"

#include "InputError.h"
#include "Recorder.h"
#include "SessionExports.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace neuroglow
{
namespace
{
constexpr std::size_t KeptLogLines = 50;
}

const char* PhaseName(SessionStatus::Phase phase)
{
  switch (phase)
  {
    case SessionStatus::Phase::Waiting:
      return "waiting for the first volume";
    case SessionStatus::Phase::Preparing:
      return "preparing";
    case SessionStatus::Phase::Live:
      return "live";
    case SessionStatus::Phase::Stopped:
      return "stopped";
  }
  return "?";
}

LiveSession::LiveSession(const SessionSettings& settings, const std::string& sourceUri, const std::string& outFolder)
  : Settings(settings)
  , OutFolder(outFolder)
  , Input(OpenSource(sourceUri))
  , Pipeline(settings)
  , Started(std::chrono::steady_clock::now())
  , Current(std::make_shared<SessionStatus>())
{
  this->Recording = std::make_unique<Recorder>((std::filesystem::path(outFolder) / "recording").string(),
    this->Input->Describe(), *this);
  const std::string timings = (std::filesystem::path(outFolder) / "timings.jsonl").string();
  this->Timings = std::fopen(timings.c_str(), "w");
  if (!this->Timings)
  {
    throw InputError(timings + ": cannot write");
  }
  const std::string log = (std::filesystem::path(outFolder) / "session.log").string();
  this->LogFile = std::fopen(log.c_str(), "a");
  if (!this->LogFile)
  {
    throw InputError(log + ": cannot write");
  }
}

LiveSession::~LiveSession()
{
  this->Stop();
  if (this->Timings)
  {
    std::fclose(this->Timings);
  }
  if (this->LogFile)
  {
    std::fclose(this->LogFile);
  }
}

void LiveSession::Start()
{
  if (this->Running || this->Stopped)
  {
    return;
  }
  this->Input->Start(*this->Recording); // may refuse (a missing folder, a port in use)
  this->Worker = std::thread([this] { this->Work(); });
  this->Running = true;
}

void LiveSession::Stop()
{
  if (!this->Running || this->Stopped)
  {
    return;
  }
  this->Input->Stop(); // whatever it still held is delivered (and recorded) first
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    this->StopWorker = true;
  }
  this->QueueChanged.notify_all();
  this->Worker.join(); // processes what is queued
  std::vector<std::string> problems;
  const auto status = this->Status();
  const double runS = status->motion.empty() ? 0.0
    : static_cast<double>(status->motion.back().first - status->motion.front().first + 1) * this->Pipeline.TrS();
  const auto written = WriteSessionExports(this->OutFolder, this->Pipeline, status->motion,
    this->Settings.activity.paradigm, runS, problems);
  for (const std::string& p : problems)
  {
    this->Report(LogLevel::Warning, p);
  }
  std::string list;
  for (const std::string& w : written)
  {
    list += (list.empty() ? "" : ", ") + w;
  }
  this->Report(LogLevel::Info, "session stopped; exports in " + this->OutFolder + ": " + list);
  this->Publish([](SessionStatus& s) { s.phase = SessionStatus::Phase::Stopped; });
  this->Running = false;
  this->Stopped = true;
}

std::shared_ptr<const SessionStatus> LiveSession::Status() const
{
  std::lock_guard<std::mutex> lock(this->StatusMutex);
  return this->Current;
}

void LiveSession::Publish(const std::function<void(SessionStatus&)>& change)
{
  {
    std::lock_guard<std::mutex> lock(this->StatusMutex);
    auto next = std::make_shared<SessionStatus>(*this->Current);
    change(*next);
    this->Current = std::move(next);
  }
  this->StatusChanged.notify_all();
}

bool LiveSession::Drained() const
{
  std::lock_guard<std::mutex> lock(this->QueueMutex);
  return this->Input->Finished() && this->Queue.empty() && this->WorkerIdle;
}

bool LiveSession::WaitForProcessed(long processed, double seconds)
{
  std::unique_lock<std::mutex> lock(this->StatusMutex);
  return this->StatusChanged.wait_for(lock, std::chrono::duration<double>(seconds),
    [&] { return this->Current->processed + this->Current->skipped >= processed; });
}

double LiveSession::Seconds(SteadyTime t) const
{
  return std::chrono::duration<double>(t - this->Started).count();
}

void LiveSession::Deliver(AcquiredVolume volume)
{
  const SteadyTime recorded = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    this->Queue.push_back({ std::move(volume), recorded });
  }
  this->QueueChanged.notify_all();
  const long recordedCount = static_cast<long>(this->Recording->Recorded());
  const long failed = static_cast<long>(this->Recording->Failed());
  this->Publish([&](SessionStatus& s) {
    ++s.received;
    s.recorded = recordedCount;
    s.notRecorded = failed;
    ++s.queued;
  });
}

void LiveSession::Report(LogLevel level, const std::string& message)
{
  const std::string line = std::string(LogLevelName(level)) + ": " + message;
  {
    std::lock_guard<std::mutex> lock(this->LogMutex);
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "%9.3f ", this->Seconds(std::chrono::steady_clock::now()));
    std::fputs((stamp + line + "\n").c_str(), this->LogFile);
    std::fflush(this->LogFile);
  }
  this->Publish([&](SessionStatus& s) {
    s.log.push_back(line);
    ++s.logLines;
    if (s.log.size() > KeptLogLines)
    {
      s.log.erase(s.log.begin());
    }
  });
}

void LiveSession::Work()
{
  for (;;)
  {
    Queued next;
    bool newest = false;
    {
      std::unique_lock<std::mutex> lock(this->QueueMutex);
      this->WorkerIdle = true;
      this->QueueChanged.wait(lock, [&] { return this->StopWorker || !this->Queue.empty(); });
      if (this->Queue.empty())
      {
        return; // stopping, nothing left
      }
      next = std::move(this->Queue.front());
      this->Queue.pop_front();
      newest = this->Queue.empty();
      this->WorkerIdle = false;
    }
    this->Publish([](SessionStatus& s) { --s.queued; });
    try
    {
      this->ProcessOne(std::move(next.volume), newest);
    }
    catch (const std::exception& e)
    {
      this->Report(LogLevel::Error, std::string("processing failed: ") + e.what() + "; the session goes on");
    }
  }
}

void LiveSession::ProcessOne(AcquiredVolume volume, bool newestInQueue)
{
  const SteadyTime begin = std::chrono::steady_clock::now();
  nlohmann::json line = { { "index", volume.index }, { "arrival_s", this->Seconds(volume.arrival) },
    { "processing_started_s", this->Seconds(begin) }, { "late", volume.late },
    { "missing_before", volume.missingBefore } };
  if (volume.late)
  {
    this->Report(LogLevel::Warning, "acquisition " + std::to_string(volume.index) +
        " came late: recorded, not processed (the window has moved on)");
    line["skipped"] = "late";
  }
  else if (!this->Pipeline.Prepared())
  {
    try
    {
      this->Publish([](SessionStatus& s) { s.phase = SessionStatus::Phase::Preparing; });
      this->Pipeline.Prepare(volume, [this](const std::string& step, double f) {
        this->Publish([&](SessionStatus& s) {
          s.step = step;
          s.stepFraction = f;
        });
      });
      const Eigen::Matrix4d fmriToT1 = this->Pipeline.FmriToT1();
      this->Publish([&](SessionStatus& s) {
        s.phase = SessionStatus::Phase::Live;
        s.fmriToT1 = fmriToT1;
      });
      this->Report(LogLevel::Info, "live: acquisition " + std::to_string(volume.index) +
          " is the motion reference; co-registered to the T1 (MI " +
          std::to_string(this->Pipeline.Coregistration().metric) + ")");
    }
    catch (const InputError& e)
    {
      this->Publish([](SessionStatus& s) { s.phase = SessionStatus::Phase::Waiting; });
      this->Report(LogLevel::Error, std::string("acquisition ") + std::to_string(volume.index) +
          " cannot start the session (" + e.what() + "); trying the next volume");
      line["skipped"] = "not a usable reference";
    }
  }
  if (this->Pipeline.Prepared() && !volume.late)
  {
    const VolumeProcessing p = this->Pipeline.Process(volume, newestInQueue);
    const SteadyTime done = std::chrono::steady_clock::now();
    line["processed_s"] = this->Seconds(done);
    line["ms"] = { { "motion", p.motionMs }, { "realign", p.realignMs }, { "window", p.windowMs },
      { "map", p.mapMs }, { "illumination", p.illuminationMs } };
    line["map"] = p.mapComputed;
    if (p.mapComputed && p.windowFull && !this->SaidWindowFull)
    {
      this->SaidWindowFull = true;
      this->Report(LogLevel::Info, "the window is full at acquisition " + std::to_string(volume.index) +
          ": the map glows from now on");
    }
    if (p.mapComputed)
    {
      line["fdr_p_threshold"] = p.fdrThreshold;
    }
    if (p.mapComputed)
    {
      line["displayed_s"] = this->Seconds(done); // the snapshot the views draw from
    }
    if (!p.processed)
    {
      line["skipped"] = p.problem;
      this->Report(LogLevel::Warning, p.problem + "; not processed");
    }
    else
    {
      line["fd_mm"] = p.motion.fdMm;
      line["flags"] = MotionFlagNames(p.motion.flags);
      if (p.motion.flags != MotionOk)
      {
        this->Report(LogLevel::Warning, "acquisition " + std::to_string(volume.index) + ": motion " +
            MotionFlagNames(p.motion.flags) + (p.motion.note.empty() ? "" : " (" + p.motion.note + ")"));
      }
    }
    const bool catchingUp = p.processed && !newestInQueue;
    const auto map = this->Pipeline.LatestMap();
    const auto shown = this->Pipeline.LatestShown();
    const double totalMs = std::chrono::duration<double, std::milli>(done - begin).count();
    const double latencyMs = std::chrono::duration<double, std::milli>(done - volume.arrival).count();
    this->Publish([&](SessionStatus& s) {
      if (p.processed)
      {
        ++s.processed;
        s.motion.emplace_back(volume.index, p.motion);
        s.flagged += p.motion.flags != MotionOk ? 1 : 0;
      }
      else
      {
        ++s.skipped;
      }
      s.mapsSkipped += catchingUp ? 1 : 0;
      if (p.mapComputed)
      {
        ++s.maps;
        s.map = map;
        s.shown = shown;
        s.lastLatencyMs = latencyMs;
      }
      s.lastProcessingMs = totalMs;
    });
    if (catchingUp)
    {
      line["catching_up"] = true;
    }
    if (catchingUp != this->CatchingUp)
    {
      this->CatchingUp = catchingUp;
      long behind = 0;
      {
        std::lock_guard<std::mutex> lock(this->QueueMutex);
        behind = static_cast<long>(this->Queue.size());
      }
      this->Report(catchingUp ? LogLevel::Warning : LogLevel::Info,
        catchingUp ? "processing is " + std::to_string(behind) +
            " volume(s) behind: catching up (every volume motion-corrected and recorded, maps only for the newest)"
                   : "caught up at acquisition " + std::to_string(volume.index));
    }
  }
  else
  {
    this->Publish([](SessionStatus& s) { ++s.skipped; });
  }
  const std::string text = line.dump() + "\n";
  std::fputs(text.c_str(), this->Timings);
  std::fflush(this->Timings);
}

} // namespace neuroglow
