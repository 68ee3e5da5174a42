#pragma once
// What an operator chooses for a live session, the same whatever the host: the `neuroglow
// session` command's flags and the NeuroGlowSession source's properties map onto these
// fields and nothing else. Their defaults are written here once (the block design's in
// BlockParadigm, the window's in DefaultWindowS), and one builder turns them into the
// pipeline's SessionSettings, refusing a bad value with one InputError line that names it as
// the host does (OptionNames). `neuroglow activity` builds its analysis the same way.
// The options are kept in a session folder as session_command.json (SessionOptionsJson), so
// that a resumed session continues with exactly them.
// Times in seconds, displacements in mm.

#include "FeedbackOptions.h"
#include "SessionPipeline.h"

#include <optional>
#include <string>

namespace neuroglow
{

/// The task design and its analysis (the session's and `neuroglow activity`'s).
struct AnalysisOptions
{
  std::string eventsFile;                         // BIDS events.tsv or BrainVoyager .prt; "": blocks
  double periodS = BlockParadigm::DefaultPeriodS; // the blocks' task + rest (equal halves)
  bool taskFirst = true;                          // the run starts with a task block
  std::string contrast;                           // e.g. "finger-foot"; "": every condition +1
  bool derivatives = false;                       // each condition's temporal derivative too
  ActivityMethod method = ActivityMethod::Cca;
  double windowS = DefaultWindowS;
  bool wholeRun = false; // the window is the whole run so far (windowS unused)
  double trS = 0.0;      // 0: the source's (an events file in volumes needs it first)
  ActivitySettings::NoiseModel noiseModel = ActivitySettings::NoiseModel::Autocorrelation;
  /// Nuisance regressors (ActivitySettings): the 6 realignment parameters, and with
  /// motionDerivatives (which implies them) their change per volume. Off by default.
  bool motionRegressors = false;
  bool motionDerivatives = false;
  bool polynomialDrift = false; // drift beyond the linear (ActivitySettings::polynomialDrift)
};

struct SessionOptions
{
  /// OpenIGTLink's port on this machine, where a scanner's bridge sends its images.
  std::string source = "igtl://127.0.0.1:18944"; // or replay:FILE, folder:DIR
  std::string t1Path;                            // the subject's T1 (NIfTI, or a DICOM series folder)
  std::string outputFolder;                      // the session folder: recording, exports
  bool resume = false;                           // continue the session recorded in outputFolder
  /// folder: the DICOM series to take, by number or description; "": the acquisition, not the
  /// scanner's derived series (SeriesChoice). Added to the source's URI by SessionSourceUri.
  std::string series;
  AnalysisOptions analysis;
  /// Where the glow shows (ChooseGlowThreshold): the statistic when showAbove > 0, else an
  /// uncorrected p when pBelow > 0, else FDR at fdrQ (default q 0.05); all 0: rho 0.9 or t 5.
  double showAbove = 0.0, pBelow = 0.0, fdrQ = DefaultFdrQ;
  double censorFdMm = 0.0;     // volumes moving more are left out of the maps (0: none)
  long runStart = -1;          // the run's first acquisition number (-1: the source's)
  double triggerOffsetS = 0.0; // from the paradigm's start to that acquisition
  bool illumination = true;    // AL and AE: the T1's light and the activity's glow
  /// The T1 shown and lit: the brain alone ("auto", extracted before the live phase so the
  /// scalp does not hide the glow) or the whole T1 ("off"); the template's folder ("": its default).
  std::string brain = "auto";
  std::string brainTemplate;
  std::string t1TransferFunction = PresetPath("T1Brain.json");
  std::string emissionTransferFunction = PresetPath("EmissionRamp.json");
  bool sliceMosaic = true;  // the map as a slice mosaic (the GUI's 2D view; frames need it too)
  std::string framesFolder; // when set: that mosaic as frame_NNNNNN.png per map
  bool exportEachMap = false;
  /// Neurofeedback (docs/feedback.md): regions, value, destination; the feedback.jsonl a sham
  /// session shows; the serial device the scanner's trigger comes on ("": none).
  FeedbackOptions feedback;
  std::string feedbackSham;
  std::string triggerDevice;

  /// A preset that comes with NeuroGlow (Resources/Presets, or the package's share folder).
  static std::string PresetPath(const std::string& name);
};

/// The source's URI with the chosen series in it (ChooseSeriesInUri), as LiveSession opens it.
std::string SessionSourceUri(const SessionOptions& options);

/// What a host calls the options in its refusals: its flags or its property names, after a
/// prefix saying who refuses ("session: ").
struct OptionNames
{
  std::string prefix;
  std::string period = "the period", window = "the window", tr = "the TR";
  std::string source = "the source", t1 = "the T1", outputFolder = "the output folder";
  std::string showAbove = "the statistic threshold", pBelow = "the p threshold", fdrQ = "the FDR q";
  std::string censorFd = "the FD censoring threshold";
};

/// The analysis the options ask for: the events file's design when one is given, else equal
/// blocks of periodS. Throws InputError for a period or window that is not positive seconds
/// (the window unless wholeRun), a negative TR, an unreadable design or an unknown contrast.
ActivitySettings ActivitySettingsFrom(const AnalysisOptions& options, const OptionNames& names);

/// The session's settings: the analysis (above) and the glow, censoring, clock and outputs.
/// Throws InputError, naming the option, for a missing source, T1 or output folder, a
/// threshold out of its range or a bad analysis option.
SessionSettings SessionSettingsFrom(const SessionOptions& options, const OptionNames& names);

/// "cca" or "glm" (the command line's and session_command.json's names), and back (none
/// for another name).
std::string MethodName(ActivityMethod method);
std::optional<ActivityMethod> MethodNamed(const std::string& name);

/// The options as session_command.json holds them (one JSON object), and back; reading
/// refuses with one InputError line, naming `origin`, a text that is not such an object.
/// Keys absent in folders recorded by older versions take their defaults then.
std::string SessionOptionsJson(const SessionOptions& options);
SessionOptions SessionOptionsFromJson(const std::string& text, const std::string& origin);

} // namespace neuroglow
