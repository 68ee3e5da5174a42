#pragma once
// The session's neurofeedback (docs/feedback.md), on the session's worker: checked when the
// session is made (the regions' files, the destination; a TCP server listens from then on, so
// the stimulus program can connect before the run), set up once the co-registration is known
// (the regions resolved onto the fMRI grid), then fed every motion-corrected volume before
// its map is computed, so that a slow map never delays the value. Each volume's timings line
// gets what was sent and when, and the scanner trigger's time when a trigger is connected:
// trigger -> arrival -> value sent -> shown, the neurofeedback's event record.

#include "AcquiredVolume.h"
#include "LiveFeedback.h"
#include "ScannerTriggers.h"
#include "SessionPipeline.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace neuroglow
{

class SessionFeedback
{
public:
  using Clock = std::chrono::steady_clock;
  using Log = std::function<void(LogLevel, const std::string&)>;

  /// Throws InputError for a region file that cannot be read, an unknown atlas label, a bad
  /// destination or sham file, or a trigger device that cannot be opened. Feedback is off
  /// (every call a no-op) when the settings name no region.
  SessionFeedback(const SessionSettings& settings, const std::string& outFolder, Clock::time_point started, Log log);

  bool Enabled() const { return this->Options.Enabled(); }
  /// After co-registration: the regions on the fMRI grid. A region that cannot be resolved is
  /// reported and turns the feedback off; the session goes on.
  void Prepare(const SessionPipeline& pipeline);
  /// A motion-corrected volume; adds "feedback" (and "trigger_s") to its timings line.
  std::optional<FeedbackValue> Deliver(
    const VolumeProcessing& p, const Volume& corrected, Clock::time_point arrival, nlohmann::json& line);
  /// A volume that arrived but is not processed (late, before the session could start).
  std::optional<FeedbackValue> DeliverUnusable(
    long index, double acquisitionS, Clock::time_point arrival, nlohmann::json& line);
  /// A new map (of volume `index`): the stat kind's input, and the dynamic target re-chosen.
  void NewMap(std::shared_ptr<const ActivityMap> map, long index);
  /// The scanner's trigger pulses (the GUI's key press adds to them).
  ScannerTriggers& Triggers() { return this->Pulses; }

private:
  double Seconds(Clock::time_point t) const;
  void Note(const FeedbackValue& value, nlohmann::json& line);

  FeedbackOptions Options;
  std::string AtlasFolder, Record, Sham, Run;
  Clock::time_point Started;
  Log Say;
  double TrS = 0.0, TriggerOffsetS = 0.0;
  TaskDesign Design;
  std::vector<double> Contrast;
  std::unique_ptr<FeedbackSender> Sender;      // opened at construction, handed to Live at Prepare
  std::unique_ptr<LiveFeedback> Live;          // after Prepare
  std::optional<RegionOfInterest> WholeTarget; // the dynamic target's region before the top fraction
  std::shared_ptr<const ActivityMap> Map;
  long MapIndex = -1;
  ScannerTriggers Pulses;
};

} // namespace neuroglow
