// neuroglow receive and neuroglow send-igtl: live intake from the command line.
#include "Commands.h"

#include "IgtlSender.h"
#include "InputError.h"
#include "Interruption.h"
#include "JsonText.h"
#include "NiftiIO.h"
#include "Recorder.h"
#include "Source.h"
#include "StoredType.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

namespace neuroglow::cli
{
namespace
{
// What `neuroglow receive` was asked for: the source URI and the session folder to record to.
struct ReceiveOptions
{
  std::string source, record;
  long count = 0;       // stop after this many volumes (0: no limit)
  double timeout = 0.0; // stop after this many seconds without a new volume (0: never)
};

// What `neuroglow send-igtl` was asked for: the NIfTI to send, the receiver and the device name
// (empty: the file's name).
struct SendOptions
{
  std::string file, host = "127.0.0.1", device;
  int port = 18944;
  double tr = -1.0; // seconds between volumes (negative: the file's TR; 0: no pause)
  long count = 0;   // send only the first N volumes (0: all)
};

// The end of the chain: counts what arrived, prints log lines to stderr, wakes the waiter.
class ReceiveTally final : public VolumeSink
{
public:
  void Deliver(AcquiredVolume volume) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    const SteadyTime now = std::chrono::steady_clock::now();
    // Monotonic clock readings (CLOCK_MONOTONIC on Linux, as Python's time.monotonic()), so
    // that a benchmark can compare them with the moment it finished writing a file.
    this->Volumes.push_back({ { "index", volume.index }, { "missing_before", volume.missingBefore },
      { "late", volume.late }, { "dims", volume.volume.GetGeometry().dims }, { "stored_type", volume.storedType },
      { "arrival_monotonic_s", std::chrono::duration<double>(volume.arrival.time_since_epoch()).count() },
      { "delivered_monotonic_s", std::chrono::duration<double>(now.time_since_epoch()).count() },
      { "recorded_after_ms", std::chrono::duration<double, std::milli>(now - volume.arrival).count() } });
    this->Gaps += volume.missingBefore > 0 ? 1 : 0;
    this->LastArrival = std::chrono::steady_clock::now();
    this->Changed.notify_all();
  }
  void Report(LogLevel level, const std::string& message) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    std::cerr << "neuroglow receive: " << LogLevelName(level) << ": " << message << "\n";
    this->Warnings += level == LogLevel::Warning ? 1 : 0;
    this->Errors += level == LogLevel::Error ? 1 : 0;
  }

  std::mutex Mutex;
  std::condition_variable Changed;
  nlohmann::json Volumes = nlohmann::json::array();
  long Gaps = 0, Warnings = 0, Errors = 0;
  SteadyTime LastArrival = std::chrono::steady_clock::now();
};

// Waits for the first reason to stop (checked every 100 ms) and names it for the summary.
std::string WaitForStop(ReceiveTally& tally, const Source& source, const ReceiveOptions& o)
{
  std::unique_lock<std::mutex> lock(tally.Mutex);
  for (;;)
  {
    tally.Changed.wait_for(lock, std::chrono::milliseconds(100));
    if (Interrupted())
    {
      return "interrupted";
    }
    if (o.count > 0 && static_cast<long>(tally.Volumes.size()) >= o.count)
    {
      return "count";
    }
    if (source.Finished())
    {
      return "end of replay";
    }
    if (o.timeout > 0 &&
      std::chrono::steady_clock::now() - tally.LastArrival > std::chrono::duration<double>(o.timeout))
    {
      return "timeout";
    }
  }
}

void RunReceive(const ReceiveOptions& o)
{
  std::unique_ptr<Source> source = OpenSource(o.source);
  ReceiveTally tally;
  Recorder recorder(o.record, source->Describe(), tally);
  CatchInterruptions();
  source->Start(recorder);
  std::cerr << "neuroglow receive: " << source->Describe() << " -> " << o.record << "\n";
  const std::string stopped = WaitForStop(tally, *source, o);
  source->Stop(); // delivers whatever it still held: it is recorded too
  std::lock_guard<std::mutex> lock(tally.Mutex);
  const nlohmann::json summary = { { "source", source->Describe() }, { "record", o.record }, { "stopped", stopped },
    { "received", tally.Volumes.size() }, { "recorded", recorder.Recorded() }, { "not_recorded", recorder.Failed() },
    { "gaps", tally.Gaps }, { "warnings", tally.Warnings }, { "errors", tally.Errors }, { "volumes", tally.Volumes } };
  std::cout << ToJsonText(summary, 2) << "\n";
}

// The IGTL device name: as given, else the file's name up to its first dot.
std::string DeviceName(const SendOptions& o)
{
  if (!o.device.empty())
  {
    return o.device;
  }
  const std::string name = std::filesystem::path(o.file).filename().string();
  return name.substr(0, name.find('.'));
}

void RunSendIgtl(const SendOptions& o)
{
  NiftiFile file = ReadNifti(o.file);
  const double tr = o.tr >= 0 ? o.tr : file.series.trSeconds;
  const std::string device = DeviceName(o);
  IgtlSender sender(o.host, o.port);
  const auto start = std::chrono::steady_clock::now();
  long sent = 0;
  nlohmann::json sentAt = nlohmann::json::array(); // monotonic seconds, when each send returned
  for (const Volume& v : file.series.volumes)
  {
    if (o.count > 0 && sent >= o.count)
    {
      break;
    }
    if (sent > 0 && tr > 0)
    {
      std::this_thread::sleep_until(start +
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(tr * sent)));
    }
    const std::string type = FitsStoredType(v, file.storedType) ? file.storedType : "float32";
    sender.Send(v, IsStorableType(type) ? type : "float32", device);
    sentAt.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
    ++sent;
  }
  const nlohmann::json summary = { { "file", o.file }, { "to", o.host + ":" + std::to_string(o.port) },
    { "device", device }, { "sent", sent }, { "tr_s", tr }, { "sent_monotonic_s", sentAt } };
  std::cout << ToJsonText(summary, 2) << "\n";
}
} // namespace

void AddReceiveCommand(CLI::App& app)
{
  auto o = std::make_shared<ReceiveOptions>();
  auto* cmd = app.add_subcommand(
    "receive", "Receive live volumes from a source and record each to a session folder before anything else");
  cmd
    ->add_option("--source", o->source,
      "replay:FILE|DIR[?speed=N&tr=S], folder:DIR[?poll=1&gap_wait=S&settle=S&slices=N], "
      "igtl://HOST:PORT[?max_mb=M&allow=IP,IP]")
    ->required();
  cmd->add_option("--record", o->record, "Session folder to create (must not hold a session)")->required();
  cmd->add_option("--count", o->count, "Stop after this many volumes (0: no limit)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--timeout", o->timeout, "Stop after this many seconds without a new volume (0: never)")
    ->check(CLI::NonNegativeNumber);
  cmd->callback([o] { RunReceive(*o); });
}

void AddSendIgtlCommand(CLI::App& app)
{
  auto o = std::make_shared<SendOptions>();
  auto* cmd = app.add_subcommand("send-igtl",
    "Send the volumes of a NIfTI file as OpenIGTLink IMAGE messages (the scanner side, for demos and tests)");
  cmd->add_option("file", o->file, "3D or 4D NIfTI (.nii, .nii.gz)")->required();
  cmd->add_option("--host", o->host, "Receiver address");
  cmd->add_option("--port", o->port, "Receiver port")->check(CLI::Range(1, 65535));
  cmd->add_option("--tr", o->tr, "Seconds between volumes (default: the file's TR; 0: no pause)");
  cmd->add_option("--device", o->device, "IGTL device name, the series (default: the file's name)");
  cmd->add_option("--count", o->count, "Send only the first N volumes")->check(CLI::NonNegativeNumber);
  cmd->callback([o] { RunSendIgtl(*o); });
}

} // namespace neuroglow::cli
