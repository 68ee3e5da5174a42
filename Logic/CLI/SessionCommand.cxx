// neuroglow session: the live pipeline without the GUI.
#include "Commands.h"

#include "DesignFiles.h"
#include "InputError.h"
#include "JsonText.h"
#include "Percentile.h"
#include "Interruption.h"
#include "LiveSession.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

namespace neuroglow::cli
{
namespace
{
// The settings of a session, as given on the command line; kept in OUT/session_command.json
// so that `--resume OUT` continues with exactly them.
struct SessionOptions
{
  std::string source, t1, out, method = "cca", frames, resume, events, contrast;
  std::string t1Tf = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json";
  std::string emissionTf = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
  double periodS = 0.0, windowS = 80.0, trS = 0.0, timeoutS = 0.0, fdrQ = 0.0, showAbove = 0.0;
  double pBelow = 0.0, censorFdMm = 0.0;
  double triggerOffsetS = 0.0;
  long count = 0, runStart = -1;
  bool headless = false, restFirst = false, noIllumination = false, eachMap = false, derivatives = false;
};

constexpr const char* SettingsFileName = "session_command.json";

nlohmann::json SettingsJson(const SessionOptions& o)
{
  return { { "source", o.source }, { "t1", o.t1 }, { "period_s", o.periodS }, { "window_s", o.windowS },
    { "method", o.method }, { "tr_s", o.trS }, { "show_above", o.showAbove }, { "fdr_q", o.fdrQ },
    { "p_below", o.pBelow }, { "censor_fd_mm", o.censorFdMm }, { "rest_first", o.restFirst }, { "frames", o.frames },
    { "each_map", o.eachMap }, { "no_illumination", o.noIllumination }, { "tf", o.t1Tf },
    { "emission_tf", o.emissionTf }, { "run_start", o.runStart }, { "trigger_offset_s", o.triggerOffsetS },
    { "events", o.events }, { "contrast", o.contrast }, { "derivatives", o.derivatives } };
}

// The options a session folder was started with (its session_command.json), for --resume.
SessionOptions SettingsOf(const std::string& folder)
{
  const std::string path = (std::filesystem::path(folder) / SettingsFileName).string();
  std::ifstream in(path);
  if (!in)
  {
    throw InputError("session: --resume " + folder + ": no " + SettingsFileName +
      " there (not a folder `neuroglow session` recorded)");
  }
  SessionOptions o;
  try
  {
    const nlohmann::json j = nlohmann::json::parse(in);
    o.source = j.at("source").get<std::string>();
    o.t1 = j.at("t1").get<std::string>();
    o.periodS = j.at("period_s").get<double>();
    o.windowS = j.at("window_s").get<double>();
    o.method = j.at("method").get<std::string>();
    o.trS = j.at("tr_s").get<double>();
    o.showAbove = j.at("show_above").get<double>();
    o.fdrQ = j.at("fdr_q").get<double>();
    o.pBelow = j.value("p_below", 0.0);
    o.censorFdMm = j.value("censor_fd_mm", 0.0);
    o.restFirst = j.at("rest_first").get<bool>();
    o.frames = j.at("frames").get<std::string>();
    o.eachMap = j.at("each_map").get<bool>();
    o.noIllumination = j.at("no_illumination").get<bool>();
    o.t1Tf = j.at("tf").get<std::string>();
    o.emissionTf = j.at("emission_tf").get<std::string>();
    o.runStart = j.value("run_start", -1L); // absent in folders recorded before the run's clock was anchored
    o.triggerOffsetS = j.value("trigger_offset_s", 0.0);
    o.events = j.value("events", std::string()); // absent before designs came from files
    o.contrast = j.value("contrast", std::string());
    o.derivatives = j.value("derivatives", false);
  }
  catch (const nlohmann::json::exception& e)
  {
    throw InputError(path + ": not the settings of a session (" + e.what() + ")");
  }
  o.out = folder;
  return o;
}

void RunSession(SessionOptions o)
{
  if (!o.headless)
  {
    throw InputError("session: the operator's GUI runs in ParaView; here only --headless is available");
  }
  const bool resume = !o.resume.empty();
  if (resume)
  {
    const SessionOptions given = o;
    o = SettingsOf(o.resume);
    o.headless = true;
    o.count = given.count;
    o.timeoutS = given.timeoutS;
  }
  else if (o.source.empty() || o.t1.empty() || o.out.empty())
  {
    throw InputError("session: --source, --t1, --period (or --events) and --out are needed (or --resume DIR)");
  }
  if ((o.periodS > 0.0) == !o.events.empty())
  {
    throw InputError("session: give the design as --period (blocks) or --events (a file), one of them");
  }
  if (!(o.windowS > 0.0) || o.trS < 0.0)
  {
    throw InputError("session: --window must be positive seconds, --tr not negative");
  }
  SessionSettings s;
  s.t1Path = o.t1;
  s.t1TransferFunction = o.t1Tf;
  s.emissionTransferFunction = o.emissionTf;
  s.illumination = !o.noIllumination;
  s.glowThreshold = ChooseGlowThreshold(o.showAbove, o.pBelow, o.fdrQ);
  if (o.censorFdMm > 0.0)
  {
    s.censorHighMotion = true;
    s.motion.fdThresholdMm = o.censorFdMm;
  }
  s.framesFolder = o.frames;
  s.sliceMosaic = !o.frames.empty(); // nobody looks at it here but the frames
  s.exportEachMap = o.eachMap;
  s.activity.method = o.method == "glm" ? ActivityMethod::Glm : ActivityMethod::Cca;
  s.activity.windowS = o.windowS;
  s.activity.trS = o.trS;
  s.activity.design =
    o.events.empty() ? TaskDesign::Periodic({ o.periodS, 0.5 * o.periodS, !o.restFirst }) : ReadDesign(o.events, o.trS);
  s.activity.contrast = s.activity.design.Contrast(o.contrast);
  s.activity.temporalDerivatives = o.derivatives;
  s.runStartIndex = o.runStart;
  s.triggerOffsetS = o.triggerOffsetS;
  LiveSession session(s, o.source, o.out, resume ? RecordingStart::Resume : RecordingStart::New);
  if (!resume)
  {
    std::ofstream((std::filesystem::path(o.out) / SettingsFileName).string()) << ToJsonText(SettingsJson(o), 2) << "\n";
  }
  CatchInterruptions();
  session.Start();
  std::string stopped = "interrupted";
  long lastReceived = 0;
  auto lastArrival = std::chrono::steady_clock::now();
  long shownLines = 0;
  for (;;)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto status = session.Status();
    // The lines logged since the last look (the status keeps the newest 50).
    const long firstKept = status->logLines - static_cast<long>(status->log.size());
    for (long n = std::max(shownLines, firstKept); n < status->logLines; ++n)
    {
      std::cerr << "neuroglow session: " << status->log[static_cast<std::size_t>(n - firstKept)] << "\n";
    }
    shownLines = status->logLines;
    if (status->received != lastReceived)
    {
      lastReceived = status->received;
      lastArrival = std::chrono::steady_clock::now();
    }
    if (Interrupted())
    {
      break;
    }
    if (o.count > 0 && status->processed + status->skipped >= o.count)
    {
      stopped = "count";
      break;
    }
    if (session.Drained())
    {
      stopped = "end of replay";
      break;
    }
    if (o.timeoutS > 0 && std::chrono::steady_clock::now() - lastArrival > std::chrono::duration<double>(o.timeoutS))
    {
      stopped = "timeout";
      break;
    }
  }
  session.Stop();
  const auto status = session.Status();
  const long firstKept = status->logLines - static_cast<long>(status->log.size());
  for (long n = std::max(shownLines, firstKept); n < status->logLines; ++n)
  {
    std::cerr << "neuroglow session: " << status->log[static_cast<std::size_t>(n - firstKept)] << "\n";
  }
  std::vector<double> latency, processing;
  std::ifstream timings((std::filesystem::path(o.out) / "timings.jsonl").string());
  for (std::string text; std::getline(timings, text);)
  {
    const auto line = nlohmann::json::parse(text);
    if (line.value("refill", false))
    {
      continue; // a resume's reprocessing of the recording: no arrival to measure from
    }
    if (line.contains("displayed_s"))
    {
      latency.push_back(1e3 * (line["displayed_s"].get<double>() - line["arrival_s"].get<double>()));
    }
    if (line.contains("processed_s"))
    {
      processing.push_back(1e3 * (line["processed_s"].get<double>() - line["processing_started_s"].get<double>()));
    }
  }
  const nlohmann::json summary = { { "source", o.source }, { "out", o.out }, { "stopped", stopped },
    { "resumed", resume }, { "refilled", status->refilled }, { "received", status->received },
    { "recorded", status->recorded }, { "not_recorded", status->notRecorded }, { "processed", status->processed },
    { "skipped", status->skipped }, { "flagged", status->flagged }, { "maps", status->maps },
    { "maps_skipped_catching_up", status->mapsSkipped },
    { "arrival_to_display_ms", { { "median", Percentile(latency, 0.5) }, { "p99", Percentile(latency, 0.99) } } },
    { "processing_ms", { { "median", Percentile(processing, 0.5) }, { "p99", Percentile(processing, 0.99) } } } };
  std::cout << ToJsonText(summary, 2) << "\n";
}
} // namespace

void AddSessionCommand(CLI::App& app)
{
  auto o = std::make_shared<SessionOptions>();
  CLI::App* c = app.add_subcommand(
    "session", "Run the live pipeline (record, motion-correct, CCA, glow) on a source, without the GUI");
  // The session's settings: needed unless --resume (checked in RunSession, with one line),
  // which takes them from the folder and so refuses them on the command line.
  std::vector<CLI::Option*> settings = {
    c->add_option("--source", o->source, "replay:..., folder:... or igtl://... (see receive)"),
    c->add_option("--t1", o->t1, "the subject's T1 (NIfTI)"),
    c->add_option("--period", o->periodS, "task + rest period, s"),
    c->add_option("--out", o->out, "session folder: recording/, timings.jsonl, exports"),
    c->add_option("--window", o->windowS, "sliding window, s")->capture_default_str(),
    c->add_option("--method", o->method, "cca or glm")->check(CLI::IsMember({ "cca", "glm" }))->capture_default_str(),
    c->add_option("--tr", o->trS, "TR in s when the source does not carry it"),
    c->add_option("--fdr", o->fdrQ,
       "the glow shows task activation significant at this false-discovery rate q, graded by the statistic "
       "(0: by the statistic alone, rho 0.9 or t 5)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str(),
    c->add_option("--censor-fd", o->censorFdMm,
       "leave volumes whose framewise displacement is above this (mm) out of the window and the whole-run map")
      ->check(CLI::NonNegativeNumber),
    c->add_option("--p-below", o->pBelow, "instead: where the uncorrected p is at most this")
      ->check(CLI::Range(0.0, 1.0)),
    c->add_option("--show-above", o->showAbove, "instead: where the statistic (rho for CCA, t for GLM) reaches this")
      ->check(CLI::NonNegativeNumber),
    c->add_flag("--rest-first", o->restFirst, "the run starts with a rest block"),
    c->add_option("--run-start", o->runStart,
      "acquisition number of the run's first volume, whether it came or not: the paradigm's clock "
      "starts there (default: the source's numbering, DICOM 1, otherwise 0)"),
    c->add_option("--trigger-offset", o->triggerOffsetS,
       "s from the paradigm's start to the run's first acquisition (e.g. dummy scans not sent)")
      ->capture_default_str(),
    c->add_option("--frames", o->frames, "write each map as a slice mosaic PNG here (frame_NNNNNN.png)"),
    c->add_flag("--each-map", o->eachMap, "also export each map: OUT/maps/activity_NNNNNN.nii.gz"),
    c->add_flag("--no-illumination", o->noIllumination, "skip AL and AE (no T1 glow)"),
    c->add_option("--tf", o->t1Tf, "T1 transfer function (ParaView preset JSON)"),
    c->add_option("--emission-tf", o->emissionTf, "activity emission transfer function (preset JSON)"),
  };
  CLI::Option* resume = c->add_option("--resume", o->resume,
    "continue the session in this folder (after a crash or a stop) with its own settings "
    "(its session_command.json): the recording goes on, its volumes refill the window first");
  for (CLI::Option* setting : settings)
  {
    resume->excludes(setting);
  }
  c->add_flag("--headless", o->headless, "no GUI (the only mode of this command)");
  c->add_option("--count", o->count, "stop after this many volumes (0: no limit)")->check(CLI::NonNegativeNumber);
  c->add_option("--timeout", o->timeoutS, "stop after this many seconds without a volume (0: never)")
    ->check(CLI::NonNegativeNumber);
  c->callback([o] { RunSession(*o); });
}

} // namespace neuroglow::cli
