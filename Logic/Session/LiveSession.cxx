#include "LiveSession.h"

#include "DicomStructure.h"
#include "InputError.h"
#include "JsonText.h"
#include "NiftiIO.h"
#include "Recorder.h"
#include "SessionExports.h"
#include "VoxelDigest.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>

namespace neuroglow
{
namespace
{
constexpr std::size_t KeptLogLines = 50;
constexpr double CueHoldTrs = 3.0; // no volume for this many TR: the scanner has stopped, no cue

std::string Numbered(const char* prefix, long index, const char* suffix)
{
  char name[64];
  std::snprintf(name, sizeof(name), "%s%06ld%s", prefix, index, suffix);
  return name;
}

// The voxel of the map's largest value (ties: the first); -1s for an empty or all-zero map.
std::array<int, 3> PeakVoxel(const Volume& map)
{
  const auto& v = map.Data();
  const auto peak = std::max_element(v.begin(), v.end());
  if (peak == v.end() || !(*peak > 0.0f))
  {
    return { -1, -1, -1 };
  }
  const auto& d = map.GetGeometry().dims;
  const long n = static_cast<long>(peak - v.begin());
  return { static_cast<int>(n % d[0]), static_cast<int>(n / d[0] % d[1]), static_cast<int>(n / d[0] / d[1]) };
}
} // namespace

Cue ParadigmCue(const SessionStatus& status, SteadyTime now)
{
  if (status.phase == SessionStatus::Phase::Stopped || status.firstIndex < 0 || !(status.trS > 0.0))
  {
    return Cue::None;
  }
  const double sinceArrival = std::chrono::duration<double>(now - status.lastArrival).count();
  if (sinceArrival > CueHoldTrs * status.trS)
  {
    return Cue::None;
  }
  const double t = static_cast<double>(status.lastIndex - status.firstIndex) * status.trS + status.clockOffsetS +
    std::max(0.0, sinceArrival);
  return status.design.IsTask(status.contrast, t) ? Cue::Task : Cue::Rest;
}

const char* PhaseName(SessionStatus::Phase phase)
{
  switch (phase)
  {
    case SessionStatus::Phase::Waiting: return "waiting for the first volume";
    case SessionStatus::Phase::Preparing: return "preparing";
    case SessionStatus::Phase::Live: return "live";
    case SessionStatus::Phase::Stopped: return "stopped";
  }
  return "?";
}

LiveSession::LiveSession(
  const SessionSettings& settings, const std::string& sourceUri, const std::string& outFolder, RecordingStart start)
  : Settings(settings)
  , OutFolder(outFolder)
  , Input(OpenSource(sourceUri))
  , Pipeline(settings)
  , Started(std::chrono::steady_clock::now())
  , Current(std::make_shared<SessionStatus>())
{
  this->Recording = std::make_unique<Recorder>(
    (std::filesystem::path(outFolder) / "recording").string(), this->Input->Describe(), *this, start);
  this->Resuming = start == RecordingStart::Resume;
  const std::string timings = (std::filesystem::path(outFolder) / "timings.jsonl").string();
  this->Timings = std::fopen(timings.c_str(), this->Resuming ? "a" : "w");
  if (!this->Timings)
  {
    throw InputError(timings + ": cannot write");
  }
  this->TimingLines = std::make_unique<TimingsLog>(this->Timings, this->Started);
  const std::string log = (std::filesystem::path(outFolder) / "session.log").string();
  this->LogFile = std::fopen(log.c_str(), "a");
  if (!this->LogFile)
  {
    throw InputError(log + ": cannot write");
  }
  std::error_code error;
  if (!settings.framesFolder.empty() && !std::filesystem::create_directories(settings.framesFolder, error) && error)
  {
    throw InputError(settings.framesFolder + ": cannot make the frames folder (" + error.message() + ")");
  }
  if (settings.exportEachMap &&
    !std::filesystem::create_directories(std::filesystem::path(outFolder) / "maps", error) && error)
  {
    throw InputError(outFolder + "/maps: cannot make the folder (" + error.message() + ")");
  }
  try
  {
    this->T1Identity = AnatomyIdentity(settings.t1Path); // read above: only its headers again
  }
  catch (const InputError&)
  {
    // Nothing to compare the fMRI's patient with; the T1 itself was read.
  }
  this->Feedback = std::make_unique<SessionFeedback>(this->Settings, outFolder, this->Started,
    [this](LogLevel level, const std::string& message) { this->Report(level, message); });
  auto first = std::make_shared<SessionStatus>();
  first->design = settings.activity.design;
  first->contrast = settings.activity.contrast;
  first->clockOffsetS = settings.triggerOffsetS;
  first->fdThresholdMm = settings.motion.fdThresholdMm;
  first->t1 = this->Pipeline.DisplayedT1(); // the whole T1 until the brain is extracted (PrepareDisplay)
  if (settings.sliceMosaic || !settings.framesFolder.empty())
  {
    this->Mosaic = std::make_shared<const SliceMosaic>(this->Pipeline.T1());
    first->mosaicLayout = this->Mosaic;
    first->mosaic = std::make_shared<const MosaicImage>(this->Mosaic->Compose(nullptr, Eigen::Matrix4d::Identity()));
  }
  this->Current = std::move(first);
  if (settings.illumination)
  {
    this->StartLighting();
  }
}

void LiveSession::StartLighting()
{
  // What to light for until a view says what it draws with: the session's own presets. AL
  // starts at once, while the session waits for its first volume.
  GlowRequest initial;
  initial.t1 = TransferFunction::ReadPreset(this->Settings.t1TransferFunction);
  initial.emission = TransferFunction::ReadPreset(this->Settings.emissionTransferFunction);
  initial.haveEmission = true;
  initial.lao = this->Settings.lao;
  this->Lighting = GlowLightingWorker::Start(initial);
  GlowLightingWorker::Observer told;
  told.published = [this](const std::shared_ptr<const GlowLight>& light, double glowMs) {
    const auto latency = this->TimingLines->Lit(light->mapId, std::chrono::steady_clock::now(), glowMs);
    this->Publish([&](SessionStatus& s) {
      s.light = light;
      s.lightFraction = 1.0;
    });
    this->PublishLatency(latency, light->mapId);
  };
  told.lightProgress = [this](double f) { this->Publish([f](SessionStatus& s) { s.lightFraction = f; }); };
  told.requested = [this] { this->TimingLines->ViewTakesPart(); };
  told.displayed = [this](long mapId, SteadyTime uploaded, SteadyTime frameDone) {
    this->PublishLatency(this->TimingLines->Displayed(mapId, uploaded, frameDone), mapId);
  };
  told.problem = [this](const std::string& problem) { this->Report(LogLevel::Warning, problem); };
  told.relighting = [this](const std::string& what) { this->Report(LogLevel::Info, what); };
  this->Lighting->SetObserver(std::move(told));
  if (this->Settings.brain == BrainChoice::Off) // else AL waits for the brain (PrepareDisplay)
  {
    this->Lighting->SetAnatomy(this->Pipeline.SharedT1());
  }
  const auto light = this->Lighting->Current();
  this->Publish([&](SessionStatus& s) {
    s.light = light;
    s.lightFraction = 0.0;
  });
}

void LiveSession::PublishLatency(std::optional<double> latencyMs, long mapId)
{
  if (latencyMs)
  {
    this->Publish([&](SessionStatus& s) {
      s.lastLatencyMs = *latencyMs;
      s.lastShownMap = mapId;
    });
  }
}

LiveSession::~LiveSession()
{
  this->Stop();
  if (this->Lighting)
  {
    this->Lighting->SetObserver({}); // views may hold its lighting longer than this session lives
    this->Lighting->Stop();
  }
  if (this->TimingLines)
  {
    this->TimingLines->Close();
  }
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
  if (this->Resuming) // the recording first, in its order, as files (nothing read yet)
  {
    const std::vector<RecordedVolume>& before = this->Recording->RecordedBefore();
    const std::filesystem::path folder = std::filesystem::path(this->OutFolder) / "recording";
    {
      std::lock_guard<std::mutex> lock(this->QueueMutex);
      for (const RecordedVolume& r : before)
      {
        Queued q;
        q.volume.index = r.index;
        q.volume.missingBefore = r.missingBefore;
        q.volume.late = r.late;
        q.volume.trSeconds = r.trSeconds;
        q.volume.arrival = std::chrono::steady_clock::now();
        q.volume.series = r.series;
        q.volume.origin = (folder / r.file).string();
        q.volume.storedType = r.storedType;
        q.volume.recordedFile = q.volume.origin;
        q.volume.recordedSha256 = r.sha256;
        q.recorded = q.volume.arrival;
        q.parked = true;
        q.refill = true;
        this->Queue.push_back(std::move(q));
      }
    }
    const long recorded = static_cast<long>(this->Recording->Recorded());
    long firstIndex = -1;
    if (!before.empty())
    {
      std::lock_guard<std::mutex> lock(this->QueueMutex);
      const RecordedVolume& first = before.front();
      this->RunFirstIndex = firstIndex =
        std::min(first.index, this->Settings.runStartIndex >= 0 ? this->Settings.runStartIndex : first.runFirstIndex);
    }
    this->Publish([&](SessionStatus& s) {
      s.recorded = recorded;
      s.queued += static_cast<long>(before.size());
      s.queuedOnDisk += static_cast<long>(before.size());
      if (!before.empty())
      {
        s.firstIndex = firstIndex;
        s.trS = RunTrS(before.front().trSeconds, this->Settings);
      }
    });
    this->Report(LogLevel::Info,
      "resumed: the " + std::to_string(before.size()) +
        " recorded volume(s) refill the window first (motion-corrected again, mapped at the newest)");
  }
  this->Input->Start(*this->Recording); // may refuse (a missing folder, a port in use)
  this->BrainWork = std::thread([this] {
    try
    {
      this->PrepareDisplay();
    }
    catch (const std::exception& e) // the session goes on with the whole T1 shown
    {
      this->Report(LogLevel::Error, std::string("brain extraction failed: ") + e.what() + "; showing the whole T1");
      this->BrainReady = true;
    }
  });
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
  this->Worker.join();    // processes what is queued
  this->BrainWork.join(); // its mask is exported
  this->TimingLines->Flush();
  std::vector<std::string> problems;
  const auto& motion = this->MotionByAcquisition;
  const double runS = motion.empty() ? 0.0 : this->Pipeline.AcquisitionS(motion.back().first) + this->Pipeline.TrS();
  auto written =
    WriteSessionExports(this->OutFolder, this->Pipeline, motion, this->Settings.activity.design, runS, problems);
  if (this->Mosaic) // the last map as the conventional display shows it
  {
    try
    {
      WritePng((std::filesystem::path(this->OutFolder) / "activity_mosaic.png").string(),
        this->Mosaic->Compose(this->Pipeline.LatestShown().get(), this->Pipeline.FmriToT1()));
      written.push_back("activity_mosaic.png");
    }
    catch (const std::exception& e)
    {
      problems.push_back(std::string("activity_mosaic.png: not written (") + e.what() + ")");
    }
  }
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
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    if (!(this->Input->Finished() && this->Queue.empty() && this->WorkerIdle))
    {
      return false;
    }
  }
  return this->BrainReady && (!this->Lighting || this->Lighting->Idle()); // the last map lit too, on the brain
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

void LiveSession::ComparePatientOnce(const std::string& origin)
{
  if (this->PatientCompared)
  {
    return;
  }
  this->PatientCompared = true;
  if (!this->T1Identity || !LooksLikeDicom(origin)) // NIfTI, IGTL, a resumed recording
  {
    return;
  }
  try
  {
    const std::string mismatch = PatientMismatch(ReadDicomIdentity(origin), *this->T1Identity);
    if (!mismatch.empty())
    {
      this->Report(LogLevel::Error, mismatch);
      this->Publish([&](SessionStatus& s) { s.patientMismatch = mismatch; });
    }
  }
  catch (const InputError& e)
  {
    this->Report(LogLevel::Warning, std::string("the fMRI's patient not compared with the T1's: ") + e.what());
  }
}

void LiveSession::Deliver(AcquiredVolume volume)
{
  this->ComparePatientOnce(volume.origin);
  const SteadyTime recorded = std::chrono::steady_clock::now();
  const long index = volume.index;
  const SteadyTime arrival = volume.arrival;
  const double volumeTrS = volume.trSeconds;
  bool parked = false;
  long firstIndex = -1;
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    if (this->RunFirstIndex < 0) // the run's clock, as the pipeline will have it (SessionPipeline::Prepare)
    {
      this->RunFirstIndex =
        std::min(index, this->Settings.runStartIndex >= 0 ? this->Settings.runStartIndex : volume.runFirstIndex);
    }
    firstIndex = this->RunFirstIndex;
    Queued q;
    q.volume = std::move(volume);
    q.recorded = recorded;
    // Beyond the in-memory bound a recorded volume waits as its file; one that could not
    // be recorded stays in memory (there is no other copy).
    if (this->InMemory >= this->Settings.queuedInMemory && !q.volume.recordedFile.empty())
    {
      q.parked = parked = true;
      q.grid = q.volume.volume.GetGeometry();
      q.volume.volume = Volume();
    }
    else
    {
      ++this->InMemory;
    }
    this->Queue.push_back(std::move(q));
  }
  this->QueueChanged.notify_all();
  const long recordedCount = static_cast<long>(this->Recording->Recorded());
  const long failed = static_cast<long>(this->Recording->Failed());
  this->Publish([&](SessionStatus& s) {
    ++s.received;
    s.recorded = recordedCount;
    s.notRecorded = failed;
    ++s.queued;
    s.queuedOnDisk += parked ? 1 : 0;
    if (s.firstIndex < 0) // a copy for the views' paradigm cue
    {
      s.firstIndex = firstIndex;
      s.trS = RunTrS(volumeTrS, this->Settings);
    }
    if (index >= s.lastIndex)
    {
      s.lastIndex = index;
      s.lastArrival = arrival;
    }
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

void LiveSession::PrepareDisplay()
{
  const bool extract = this->Settings.brain == BrainChoice::Auto;
  if (extract)
  {
    this->Report(LogLevel::Info, "brain extraction: registering the T1 to the Colin27 template");
  }
  const T1ForDisplay& shown = this->Pipeline.PrepareDisplay(
    [this](const std::string&, double f) { this->Publish([&](SessionStatus& s) { s.brainFraction = f; }); });
  if (shown.brain)
  {
    char line[160];
    std::snprintf(line, sizeof(line), "brain extraction: %zu voxels (%.0f cm3) shown, %.1f s", shown.brain->voxels,
      shown.brain->voxels * this->Pipeline.T1().GetGeometry().spacing[0] *
        this->Pipeline.T1().GetGeometry().spacing[1] * this->Pipeline.T1().GetGeometry().spacing[2] / 1000.0,
      shown.brain->ms / 1000.0);
    this->Report(LogLevel::Info, line);
  }
  else if (extract)
  {
    this->Report(LogLevel::Warning, shown.note);
  }
  if (extract && this->Lighting)
  {
    this->Lighting->SetAnatomy(shown.t1);
  }
  this->Publish([&](SessionStatus& s) {
    s.t1 = shown.t1;
    s.brainFraction = 1.0;
  });
  this->BrainReady = true;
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
      this->QueueChanged.wait(lock, [&] { return this->StopWorker || !this->Queue.empty() || this->ProbeChanged; });
      if (this->Queue.empty() && this->ProbeChanged)
      {
        lock.unlock();
        this->UpdateProbe(); // a pick between volumes shows at once
        continue;
      }
      if (this->Queue.empty())
      {
        return; // stopping, nothing left
      }
      next = std::move(this->Queue.front());
      this->Queue.pop_front();
      newest = this->Queue.empty();
      this->WorkerIdle = false;
      this->InMemory -= next.parked ? 0 : 1;
    }
    this->Publish([&](SessionStatus& s) {
      --s.queued;
      s.queuedOnDisk -= next.parked ? 1 : 0;
      s.refilled += next.refill ? 1 : 0;
    });
    try
    {
      if (next.parked)
      {
        next.volume.volume = ReadBack(next);
      }
    }
    catch (const std::exception& e)
    {
      this->Report(LogLevel::Error,
        "acquisition " + std::to_string(next.volume.index) + " cannot be read back (" + e.what() +
          "): not processed; the session goes on");
      this->Publish([](SessionStatus& s) { ++s.skipped; });
      continue;
    }
    try
    {
      this->ProcessOne(std::move(next.volume), newest, next.refill);
    }
    catch (const std::exception& e)
    {
      this->Report(LogLevel::Error, std::string("processing failed: ") + e.what() + "; the session goes on");
    }
  }
}

Volume LiveSession::ReadBack(const Queued& queued)
{
  Volume back = ReadNiftiVolume(queued.volume.recordedFile);
  if (VoxelSha256(back) != queued.volume.recordedSha256)
  {
    throw InputError(queued.volume.recordedFile + ": its voxels are not those recorded (SHA-256 differs)");
  }
  if (!queued.grid)
  {
    return back; // from a resumed recording: the file's grid is all there is
  }
  if (queued.grid->dims != back.GetGeometry().dims)
  {
    throw InputError(queued.volume.recordedFile + ": not the grid the volume came on");
  }
  Volume volume(*queued.grid, back.GetComponents());
  volume.Data() = std::move(back.Data());
  return volume;
}

bool LiveSession::PrepareOn(const AcquiredVolume& volume)
{
  long firstIndex = -1;
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    firstIndex = this->RunFirstIndex;
  }
  try
  {
    this->Publish([](SessionStatus& s) { s.phase = SessionStatus::Phase::Preparing; });
    this->Pipeline.Prepare(
      volume,
      [this](const std::string& step, double f) {
        this->Publish([&](SessionStatus& s) {
          s.step = step;
          s.stepFraction = f;
        });
      },
      firstIndex);
  }
  catch (const InputError& e)
  {
    this->Publish([](SessionStatus& s) { s.phase = SessionStatus::Phase::Waiting; });
    this->Report(LogLevel::Error,
      std::string("acquisition ") + std::to_string(volume.index) + " cannot start the session (" + e.what() +
        "); trying the next volume");
    return false;
  }
  const Eigen::Matrix4d fmriToT1 = this->Pipeline.FmriToT1();
  this->Feedback->Prepare(this->Pipeline);
  this->Publish([&](SessionStatus& s) {
    s.phase = SessionStatus::Phase::Live;
    s.fmriToT1 = fmriToT1;
  });
  this->Report(LogLevel::Info,
    "live: acquisition " + std::to_string(volume.index) + " is the motion reference; co-registered to the T1 (MI " +
      std::to_string(this->Pipeline.Coregistration().metric) + ")");
  return true;
}

void LiveSession::Describe(const VolumeProcessing& p, nlohmann::json& line)
{
  line["ms"] = { { "motion", p.motionMs }, { "realign", p.realignMs }, { "window", p.windowMs }, { "map", p.mapMs } };
  line["map"] = p.mapComputed;
  if (p.censored)
  {
    line["censored"] = true;
  }
  if (p.mapComputed)
  {
    line["fdr_p_threshold"] = p.fdrThreshold;
    line["show_threshold"] = p.showThreshold;
    line["shown_voxels"] = p.shownVoxels;
    if (p.shownVoxels > 0 && !this->SaidGlowing)
    {
      this->SaidGlowing = true;
      char threshold[32];
      std::snprintf(threshold, sizeof(threshold), "%.3g", p.showThreshold);
      this->Report(LogLevel::Info,
        "the map glows from acquisition " + std::to_string(p.index) + " (" + std::to_string(p.shownVoxels) +
          " voxels from " + threshold + " up)");
    }
    if (p.windowFull && !this->SaidWindowFull)
    {
      this->SaidWindowFull = true;
      this->Report(LogLevel::Info, "the window is full at acquisition " + std::to_string(p.index));
    }
  }
  if (!p.processed)
  {
    line["skipped"] = p.problem;
    this->Report(LogLevel::Warning, p.problem + "; not processed");
    return;
  }
  line["fd_mm"] = p.motion.fdMm;
  line["dvars_percent"] = p.quality.dvarsPercent;
  line["global_percent"] = p.quality.globalPercent;
  line["spike"] = p.quality.spike;
  line["flags"] = MotionFlagNames(p.motion.flags);
  if (p.quality.spike)
  {
    char why[96];
    std::snprintf(why, sizeof(why), "DVARS %.2f%% of the signal, over %.0fx the run's median", p.quality.dvarsPercent,
      RunQuality::SpikeFactor);
    this->Report(LogLevel::Warning, "acquisition " + std::to_string(p.index) + ": spike (" + why + ")");
  }
  if (p.motion.flags != MotionOk)
  {
    this->Report(LogLevel::Warning,
      "acquisition " + std::to_string(p.index) + ": motion " + MotionFlagNames(p.motion.flags) +
        (p.motion.note.empty() ? "" : " (" + p.motion.note + ")"));
  }
}

std::shared_ptr<const MosaicImage> LiveSession::ShowNewMap(long index, nlohmann::json& line)
{
  if (this->Lighting)
  {
    // Lit on the lighting's thread while this one goes on with the next volume.
    this->TimingLines->Expect(index);
    this->Lighting->SetActivity(this->Pipeline.LatestShown(), this->Pipeline.FmriToT1(), index);
  }
  const SteadyTime start = std::chrono::steady_clock::now();
  auto mosaic = this->ShowMap(index);
  line["ms"]["mosaic"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (this->Settings.exportEachMap)
  {
    const SteadyTime exportStart = std::chrono::steady_clock::now();
    this->ExportMap(index);
    line["ms"]["export"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - exportStart).count();
  }
  return mosaic;
}

void LiveSession::SayCatchingUp(bool catchingUp, long index)
{
  if (catchingUp == this->CatchingUp)
  {
    return;
  }
  this->CatchingUp = catchingUp;
  long behind = 0;
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    behind = static_cast<long>(this->Queue.size());
  }
  this->Report(catchingUp ? LogLevel::Warning : LogLevel::Info,
    catchingUp ? "processing is " + std::to_string(behind) +
        " volume(s) behind: catching up (every volume motion-corrected and recorded, maps only for the newest)"
               : "caught up at acquisition " + std::to_string(index));
}

void LiveSession::ProcessOne(AcquiredVolume volume, bool newestInQueue, bool refill)
{
  const SteadyTime begin = std::chrono::steady_clock::now();
  nlohmann::json line = { { "index", volume.index }, { "arrival_s", this->Seconds(volume.arrival) },
    { "processing_started_s", this->Seconds(begin) }, { "late", volume.late },
    { "missing_before", volume.missingBefore } };
  if (refill)
  {
    line["refill"] = true; // resumed: recorded before, processed again (arrival_s is the resume's)
  }
  const bool usable = !volume.late && (this->Pipeline.Prepared() || this->PrepareOn(volume));
  if (!usable)
  {
    this->SkipUnusable(volume, std::move(line));
    return;
  }
  std::optional<FeedbackValue> feedback;
  const VolumeProcessing p =
    this->Pipeline.Process(volume, newestInQueue, [&](const VolumeProcessing& corrected, const Volume& voxels) {
      feedback = this->Feedback->Deliver(corrected, voxels, volume.arrival, line);
    });
  if (p.mapComputed)
  {
    this->Feedback->NewMap(this->Pipeline.LatestMap(), volume.index);
  }
  if (!p.processed && this->Pipeline.Prepared())
  {
    feedback = this->Feedback->DeliverUnusable(volume.index, p.acquisitionS, volume.arrival, line);
  }
  if (feedback)
  {
    this->Publish([&](SessionStatus& s) { s.feedback = feedback; });
  }
  line["processed_s"] = this->Seconds(std::chrono::steady_clock::now());
  this->Describe(p, line);
  const auto mosaic = p.mapComputed ? this->ShowNewMap(volume.index, line) : nullptr;
  if (p.processed)
  {
    this->MotionByAcquisition.emplace_back(volume.index, p.motion);
  }
  const bool catchingUp = p.processed && !newestInQueue;
  const double totalMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  this->PublishProcessed(volume.index, p, mosaic, catchingUp, totalMs);
  if (p.processed)
  {
    this->UpdateProbe();
  }
  if (catchingUp)
  {
    line["catching_up"] = true;
  }
  this->SayCatchingUp(catchingUp, volume.index);
  // Without lighting the map is complete here: it is what the views are given.
  if (p.mapComputed && !this->Lighting)
  {
    line["displayed_s"] = line["processed_s"];
    this->PublishLatency(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - volume.arrival).count(),
      volume.index);
  }
  this->PublishLatency(
    this->TimingLines->Processed(volume.index, std::move(line), volume.arrival, p.mapComputed && this->Lighting),
    volume.index);
}

void LiveSession::SkipUnusable(const AcquiredVolume& volume, nlohmann::json line)
{
  if (volume.late)
  {
    this->Report(LogLevel::Warning,
      "acquisition " + std::to_string(volume.index) + " came late: recorded, not processed (the window has moved on)");
  }
  line["skipped"] = volume.late ? "late" : "not a usable reference";
  if (this->Pipeline.Prepared())
  {
    const auto feedback =
      this->Feedback->DeliverUnusable(volume.index, this->Pipeline.AcquisitionS(volume.index), volume.arrival, line);
    if (feedback)
    {
      this->Publish([&](SessionStatus& s) { s.feedback = feedback; });
    }
  }
  this->Publish([](SessionStatus& s) { ++s.skipped; });
  this->TimingLines->Processed(volume.index, std::move(line), volume.arrival, false);
}

void LiveSession::PublishProcessed(
  long index, const VolumeProcessing& p, std::shared_ptr<const MosaicImage> mosaic, bool catchingUp, double totalMs)
{
  const auto map = this->Pipeline.LatestMap();
  const auto shown = this->Pipeline.LatestShown();
  const std::string legend = p.mapComputed ? this->Pipeline.GlowLegend(p) : std::string();
  this->Publish([&](SessionStatus& s) {
    if (p.processed)
    {
      ++s.processed;
      s.motion.emplace_back(index, p.motion);
      s.quality.push_back(p.quality);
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
      s.glowLegend = legend;
      s.mosaic = mosaic ? mosaic : s.mosaic;
    }
    s.lastProcessingMs = totalMs;
  });
}

std::shared_ptr<const MosaicImage> LiveSession::ShowMap(long index)
{
  if (!this->Mosaic)
  {
    return nullptr;
  }
  auto image = std::make_shared<const MosaicImage>(
    this->Mosaic->Compose(this->Pipeline.LatestShown().get(), this->Pipeline.FmriToT1()));
  if (!this->Settings.framesFolder.empty())
  {
    const std::string path =
      (std::filesystem::path(this->Settings.framesFolder) / Numbered("frame_", index, ".png")).string();
    try
    {
      WritePng(path, *image);
      this->FrameFailed = false;
    }
    catch (const std::exception& e)
    {
      if (!this->FrameFailed) // once per run of failures, not once per volume
      {
        this->Report(
          LogLevel::Error, std::string(e.what()) + "; the session goes on without frames until one can be written");
      }
      this->FrameFailed = true;
    }
  }
  return image;
}

void LiveSession::ExportMap(long index)
{
  const std::string path =
    (std::filesystem::path(this->OutFolder) / "maps" / Numbered("activity_", index, ".nii.gz")).string();
  try
  {
    // The export is exact everywhere (the live map only where it can be shown).
    const auto map = this->Pipeline.Map(false);
    if (!map)
    {
      return;
    }
    WriteNifti(path, map->value);
    this->MapExportFailed = false;
  }
  catch (const std::exception& e)
  {
    if (!this->MapExportFailed)
    {
      this->Report(LogLevel::Error, path + ": not written (" + e.what() + "); the session goes on");
    }
    this->MapExportFailed = true;
  }
}

void LiveSession::SetProbe(const std::optional<Eigen::Vector3d>& t1WorldMm)
{
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    this->Probe = t1WorldMm;
    this->ProbeChanged = true;
  }
  if (this->Running && !this->Stopped)
  {
    this->QueueChanged.notify_all();
  }
  else
  {
    this->UpdateProbe(); // no worker: the pipeline is this thread's
  }
}

void LiveSession::UpdateProbe()
{
  std::optional<Eigen::Vector3d> picked;
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    picked = this->Probe;
    this->ProbeChanged = false;
  }
  VoxelTimeCourse course;
  course.picked = picked.has_value();
  const auto map = this->Pipeline.LatestMap();
  if (picked)
  {
    if (const auto voxel = this->Pipeline.FmriVoxelAt(*picked))
    {
      course.voxel = *voxel;
    }
  }
  else if (map)
  {
    course.voxel = PeakVoxel(map->value);
  }
  if (course.voxel[0] >= 0)
  {
    const auto& v = course.voxel;
    const Eigen::Vector3d world = this->Pipeline.FmriGrid().IndexToWorld(Eigen::Vector3d(v[0], v[1], v[2]));
    course.t1WorldMm = (this->Pipeline.FmriToT1() * world.homogeneous()).head<3>();
    course.mapValue = map ? map->value.At(v[0], v[1], v[2]) : 0.0f;
    course.mapExactFrom = map && course.mapValue == 0.0f ? map->exactFrom : 0.0;
    for (const auto& [t, value] : this->Pipeline.TimeCourse(v))
    {
      course.timeS.push_back(t);
      course.value.push_back(value);
    }
  }
  this->Publish([&](SessionStatus& s) { s.probe = std::move(course); });
}

} // namespace neuroglow
