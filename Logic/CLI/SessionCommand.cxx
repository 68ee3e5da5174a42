// neuroglow session: the live pipeline without the GUI.
#include "Commands.h"

#include "AnalysisFlags.h"
#include "HtmlReportWriter.h"
#include "InputError.h"
#include "Interruption.h"
#include "JsonText.h"
#include "LiveSession.h"
#include "Percentile.h"
#include "SessionOptions.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace neuroglow::cli
{
namespace
{
// What the command line asks for: the session's options (kept in OUT/session_command.json,
// so that `--resume OUT` continues with exactly them) and how this run of the command ends.
struct SessionCommandLine
{
  SessionOptions options;
  std::string resume; // the session folder to continue
  bool headless = false;
  long count = 0;        // stop after this many volumes (0: no limit)
  double timeoutS = 0.0; // stop after this long without a volume (0: never)
  // At the stop: OUT/dicom/ (DicomExportCommand.cxx), sent when dicom.pacs is set.
  bool dicomExport = false;
  DicomExportRequest dicom;
};

constexpr const char* SettingsFileName = "session_command.json";

// The options a session folder was started with (its session_command.json), for --resume.
SessionOptions RecordedOptions(const std::string& folder)
{
  const std::string path = (std::filesystem::path(folder) / SettingsFileName).string();
  std::ifstream in(path);
  if (!in)
  {
    throw InputError("session: --resume " + folder + ": no " + SettingsFileName +
      " there (not a folder `neuroglow session` recorded)");
  }
  std::stringstream text;
  text << in.rdbuf();
  SessionOptions o = SessionOptionsFromJson(text.str(), path);
  o.outputFolder = folder;
  o.resume = true;
  return o;
}

// The options this run goes on with: the command line's, or the resumed folder's.
SessionOptions OptionsToRun(const SessionCommandLine& c)
{
  if (!c.headless)
  {
    throw InputError("session: the operator's GUI runs in ParaView; here only --headless is available");
  }
  SessionOptions o = c.resume.empty() ? c.options : RecordedOptions(c.resume);
  if (!o.resume && (o.source.empty() || o.t1Path.empty() || o.outputFolder.empty()))
  {
    throw InputError("session: --source, --t1, --period (or --events) and --out are needed (or --resume DIR)");
  }
  RequireOneDesign(o.analysis, "session");
  o.sliceMosaic = false; // nobody looks at it here but the frames
  return o;
}

// Echoes the session's log lines to stderr, each once.
class LogEcho
{
public:
  void ShowNew(const SessionStatus& status)
  {
    // The status keeps the newest 50 lines.
    const long firstKept = status.logLines - static_cast<long>(status.log.size());
    for (long n = std::max(this->Shown, firstKept); n < status.logLines; ++n)
    {
      std::cerr << "neuroglow session: " << status.log[static_cast<std::size_t>(n - firstKept)] << "\n";
    }
    this->Shown = status.logLines;
  }

private:
  long Shown = 0;
};

// Polls the running session every 50 ms until it should stop; returns why.
std::string WatchUntilStopped(const LiveSession& session, const SessionCommandLine& c, LogEcho& log)
{
  long lastReceived = 0;
  auto lastArrival = std::chrono::steady_clock::now();
  for (;;)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto status = session.Status();
    log.ShowNew(*status);
    if (status->received != lastReceived)
    {
      lastReceived = status->received;
      lastArrival = std::chrono::steady_clock::now();
    }
    if (Interrupted())
    {
      return "interrupted";
    }
    if (c.count > 0 && status->processed + status->skipped >= c.count)
    {
      return "count";
    }
    if (session.Drained())
    {
      return "end of replay";
    }
    if (c.timeoutS > 0 && std::chrono::steady_clock::now() - lastArrival > std::chrono::duration<double>(c.timeoutS))
    {
      return "timeout";
    }
  }
}

// Median and 99th percentile (ms) of arrival -> display and of processing, from timings.jsonl.
nlohmann::json TimingSummary(const std::string& folder)
{
  std::vector<double> latency, processing;
  std::ifstream timings((std::filesystem::path(folder) / "timings.jsonl").string());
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
  return { { "arrival_to_display_ms",
             { { "median", Percentile(latency, 0.5) }, { "p99", Percentile(latency, 0.99) } } },
    { "processing_ms", { { "median", Percentile(processing, 0.5) }, { "p99", Percentile(processing, 0.99) } } } };
}

void PrintSummary(const SessionOptions& o, const std::string& stopped, const SessionStatus& status)
{
  nlohmann::json summary = { { "source", o.source }, { "out", o.outputFolder }, { "stopped", stopped },
    { "resumed", o.resume }, { "refilled", status.refilled }, { "received", status.received },
    { "recorded", status.recorded }, { "not_recorded", status.notRecorded }, { "processed", status.processed },
    { "skipped", status.skipped }, { "flagged", status.flagged }, { "maps", status.maps },
    { "maps_skipped_catching_up", status.mapsSkipped } };
  summary.update(TimingSummary(o.outputFolder));
  std::cout << ToJsonText(summary, 2) << "\n";
}

// The session report (OUT/report.html) once the exports are written; a report that cannot be
// written costs the report, not the session (its folder is complete either way).
void WriteReportAtStop(const std::string& folder)
{
  try
  {
    std::vector<std::string> missing;
    std::cerr << "neuroglow session: info: report in " << WriteSessionReport(folder, ReportInputs{}, missing) << "\n";
  }
  catch (const std::exception& e)
  {
    std::cerr << "neuroglow session: warning: no report: " << e.what() << "\n";
  }
}

void RunSession(const SessionCommandLine& c)
{
  const SessionOptions o = OptionsToRun(c);
  CheckDicomExportRequest(c.dicom);
  LiveSession session(SessionSettingsFrom(o, FlagNames("session")), SessionSourceUri(o), o.outputFolder,
    o.resume ? RecordingStart::Resume : RecordingStart::New);
  if (!o.resume)
  {
    std::ofstream((std::filesystem::path(o.outputFolder) / SettingsFileName).string()) << SessionOptionsJson(o) << "\n";
  }
  CatchInterruptions();
  session.Start();
  LogEcho log;
  const std::string stopped = WatchUntilStopped(session, c, log);
  session.Stop();
  log.ShowNew(*session.Status());
  WriteReportAtStop(o.outputFolder);
  PrintSummary(o, stopped, *session.Status());
  if (c.dicomExport || !c.dicom.pacs.empty())
  {
    DicomExportRequest request = c.dicom;
    request.exportFolder = (std::filesystem::path(o.outputFolder) / "dicom").string();
    ExportSessionAndSend(o.outputFolder, request, std::cerr); // stdout holds the session's summary
  }
}

// The flags that set the session's options (not the analysis'), onto `o`; returns them.
std::vector<CLI::Option*> AddSessionFlags(CLI::App& c, SessionOptions& o)
{
  return {
    c.add_option("--source", o.source, "replay:..., folder:... or igtl://... (see receive)"),
    c.add_option("--series", o.series,
      "folder: the DICOM series to take, by number (12) or description (ep2d_bold); default: the acquisition, "
      "not the scanner's motion-corrected, phase or localiser series"),
    c.add_option("--t1", o.t1Path, "the subject's T1: NIfTI, a DICOM series folder or file of it, or a DICOMDIR"),
    c.add_option("--out", o.outputFolder, "session folder: recording/, timings.jsonl, exports"),
    c.add_option("--fdr", o.fdrQ,
       "the glow shows task activation significant at this false-discovery rate q (Benjamini-Hochberg over the "
       "brain), graded by the statistic (0, with no --p-below or --show-above: rho 0.9 or t 5)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str(),
    c.add_option("--censor-fd", o.censorFdMm,
       "leave volumes whose framewise displacement is above this (mm) out of the window and the whole-run map")
      ->check(CLI::NonNegativeNumber),
    c.add_option("--p-below", o.pBelow, "instead: where the uncorrected p is at most this")
      ->check(CLI::Range(0.0, 1.0)),
    c.add_option("--show-above", o.showAbove, "instead: where the statistic (rho for CCA, t for GLM) reaches this")
      ->check(CLI::NonNegativeNumber),
    c.add_option("--run-start", o.runStart,
      "acquisition number of the run's first volume, whether it came or not: the paradigm's clock "
      "starts there (default: the source's numbering, DICOM 1, otherwise 0)"),
    c.add_option("--trigger-offset", o.triggerOffsetS,
       "s from the paradigm's start to the run's first acquisition (e.g. dummy scans not sent)")
      ->capture_default_str(),
    c.add_option("--frames", o.framesFolder, "write each map as a slice mosaic PNG here (frame_NNNNNN.png)"),
    c.add_flag("--each-map", o.exportEachMap, "also export each map: OUT/maps/activity_NNNNNN.nii.gz"),
    c.add_flag_callback(
      "--no-illumination", [&o] { o.illumination = false; }, "skip AL and AE (no T1 glow)"),
    c.add_option("--tf", o.t1TransferFunction, "T1 transfer function (ParaView preset JSON)"),
    c.add_option("--emission-tf", o.emissionTransferFunction, "activity emission transfer function (preset JSON)"),
    c.add_option("--brain", o.brain,
       "auto: show and light the brain alone, extracted before the live phase by registration to the Colin27 "
       "template (the scalp would hide the glow); off: the whole T1")
      ->check(CLI::IsMember({ "auto", "off" }))
      ->capture_default_str(),
    c.add_option_function<std::vector<std::string>>(
       "--roi",
       [&o](const std::vector<std::string>& specs) {
         for (const std::string& spec : specs)
         {
           o.feedback.regions.push_back(ParseRoiSpec(spec));
         }
       },
       "neurofeedback region MASK.nii.gz[,NAME] (fMRI grid: fMRI world; else T1 world) or aal:LABEL[,NAME]; "
       "the first is the target, a second the reference (docs/feedback.md)")
      ->take_all(),
    c.add_option("--roi-top", o.feedback.topFraction,
       "the target becomes its top fraction of voxels by the newest map, re-chosen at each rest block")
      ->check(CLI::Range(0.0, 1.0)),
    c.add_option("--feedback", o.feedback.destination,
      "send each volume's value: udp://127.0.0.1:PORT or tcp://127.0.0.1:PORT (default: record and show only)"),
    c.add_option_function<std::string>(
      "--feedback-kind", [&o](const std::string& k) { o.feedback.settings.kind = ParseFeedbackKind(k); },
      "psc (percent signal change, default), stat (the ROI's map mean), difference (target - reference PSC)"),
    c.add_option_function<std::string>(
      "--baseline", [&o](const std::string& b) { ParseBaseline(b, o.feedback.settings); },
      "rest (the most recent rest block, default) or first:SECONDS"),
    c.add_option_function<std::string>(
      "--feedback-smoothing", [&o](const std::string& m) { ParseSmoothing(m, o.feedback.settings); },
      "none (default), ema:ALPHA or kalman:RATIO"),
    c.add_option_function<std::string>(
      "--feedback-range", [&o](const std::string& r) { ParseRange(r, o.feedback.settings); },
      "clamp the value into LOW,HIGH"),
    c.add_option("--feedback-fd-limit", o.feedback.settings.fdLimitMm,
       "hold the value (flagged censored) for volumes moved more than this, mm (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str(),
    c.add_option("--feedback-sham", o.feedbackSham, "show the subject another session's values (its feedback.jsonl)"),
    c.add_option("--trigger-device", o.triggerDevice,
      "serial device of the scanner's trigger (each '5' is one acquisition's start): timings count from it"),
    c.add_option("--brain-template", o.brainTemplate,
      "folder with the template ch2.nii.gz and ch2bet.nii.gz (default $NEUROGLOW_BRAIN_TEMPLATE, else "
      "/usr/share/mricron/templates from Debian's mricron-data)"),
  };
}
} // namespace

void AddSessionCommand(CLI::App& app)
{
  auto line = std::make_shared<SessionCommandLine>();
  line->options.source.clear(); // the command line names its source: no default here
  CLI::App* c = app.add_subcommand(
    "session", "Run the live pipeline (record, motion-correct, CCA, glow) on a source, without the GUI");
  // The session's settings: needed unless --resume (checked in OptionsToRun, with one line),
  // which takes them from the folder and so refuses them on the command line.
  std::vector<CLI::Option*> settings = AddSessionFlags(*c, line->options);
  for (CLI::Option* flag : AddAnalysisFlags(*c, line->options.analysis, "TR in s when the source does not carry it"))
  {
    settings.push_back(flag);
  }
  CLI::Option* resume = c->add_option("--resume", line->resume,
    "continue the session in this folder (after a crash or a stop) with its own settings "
    "(its session_command.json): the recording goes on, its volumes refill the window first");
  for (CLI::Option* setting : settings)
  {
    resume->excludes(setting);
  }
  c->add_flag("--headless", line->headless, "no GUI (the only mode of this command)");
  c->add_option("--count", line->count, "stop after this many volumes (0: no limit)")->check(CLI::NonNegativeNumber);
  c->add_option("--timeout", line->timeoutS, "stop after this many seconds without a volume (0: never)")
    ->check(CLI::NonNegativeNumber);
  c->add_flag(
    "--dicom-export", line->dicomExport, "at the stop, write the results as DICOM in OUT/dicom/ (see dicom-export)");
  c->add_option("--pacs", line->dicom.pacs, "at the stop, export and send to AET@HOST:PORT (C-STORE)");
  c->add_option("--calling-aet", line->dicom.callingAeTitle, "this workstation's AE title")->capture_default_str();
  c->add_option("--pacs-timeout", line->dicom.timeoutS, "seconds to wait for the PACS")->check(CLI::Range(1, 3600));
  c->callback([line] { RunSession(*line); });
}

} // namespace neuroglow::cli
