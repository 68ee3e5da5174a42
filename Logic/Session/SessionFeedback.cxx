#include "SessionFeedback.h"

#include "InputError.h"
#include "NiftiHeader.h"

#include <cmath>
#include <filesystem>

namespace neuroglow
{
namespace
{
constexpr const char* AtlasPrefix = "aal:";
} // namespace

SessionFeedback::SessionFeedback(
  const SessionSettings& settings, const std::string& outFolder, Clock::time_point started, Log log)
  : Options(settings.feedback)
  , AtlasFolder(settings.brainTemplate.empty() ? DefaultBrainTemplateFolder() : settings.brainTemplate)
  , Record((std::filesystem::path(outFolder) / "feedback.jsonl").string())
  , Sham(settings.feedbackSham)
  , Run(std::filesystem::path(outFolder).filename().string())
  , Started(started)
  , Say(std::move(log))
  , TriggerOffsetS(settings.triggerOffsetS)
  , Design(settings.activity.design)
  , Contrast(settings.activity.contrast)
{
  if (!settings.triggerDevice.empty())
  {
    this->Pulses.Listen(settings.triggerDevice);
  }
  if (!this->Enabled())
  {
    if (!this->Options.destination.empty() || !this->Sham.empty())
    {
      throw InputError("feedback: a destination or sham values need a region (--roi)");
    }
    return;
  }
  // Everything that can be checked before the first volume is, so that a typo costs nothing.
  for (const RoiSpec& spec : this->Options.regions)
  {
    if (spec.source.rfind(AtlasPrefix, 0) == 0)
    {
      AtlasLabelNumber(this->AtlasFolder + "/aal.nii.txt", spec.source.substr(4));
    }
    else
    {
      ReadNiftiHeader(spec.source);
    }
  }
  if (this->Options.settings.kind == FeedbackKind::Difference && this->Options.regions.size() < 2)
  {
    throw InputError("feedback: --feedback-kind difference needs a second --roi (the reference region)");
  }
  if (this->Options.topFraction > 0.0 && this->Options.settings.baselineFirstS > 0.0)
  {
    throw InputError("feedback: a dynamic target (--roi-top) needs --baseline rest: its voxels change between blocks");
  }
  if (!this->Options.destination.empty())
  {
    this->Sender = FeedbackSender::Open(this->Options.destination);
  }
}

double SessionFeedback::Seconds(Clock::time_point t) const
{
  return std::chrono::duration<double>(t - this->Started).count();
}

void SessionFeedback::Prepare(const SessionPipeline& pipeline)
{
  if (!this->Enabled() || this->Live)
  {
    return;
  }
  try
  {
    this->TrS = pipeline.TrS();
    const auto& brain = pipeline.Brain();
    const std::optional<Eigen::Matrix4d> t1ToTemplate =
      brain ? std::optional<Eigen::Matrix4d>(brain->t1ToTemplate) : std::nullopt;
    std::vector<RegionOfInterest> regions =
      ResolveRegions(this->Options, pipeline.FmriGrid(), pipeline.FmriToT1(), t1ToTemplate, this->AtlasFolder);
    std::optional<RegionOfInterest> reference;
    if (regions.size() > 1)
    {
      reference = regions[1];
    }
    if (this->Options.topFraction > 0.0)
    {
      this->WholeTarget = regions[0];
    }
    FeedbackSignal signal(this->Options.settings, this->Design, this->Contrast, regions[0], reference);
    this->Live = std::make_unique<LiveFeedback>(
      std::move(signal), std::move(this->Sender), this->Record, this->Run, this->Started, this->TrS);
    if (!this->Sham.empty())
    {
      this->Live->UseSham(this->Sham);
    }
    std::string what = "feedback: " + FeedbackKindName(this->Options.settings.kind) + " of " + regions[0].name + " (" +
      std::to_string(regions[0].voxels.size()) + " voxels)";
    if (reference)
    {
      what += " minus " + reference->name + " (" + std::to_string(reference->voxels.size()) + " voxels)";
    }
    const std::string destination = this->Live->Destination();
    this->Say(LogLevel::Info,
      what + (destination.empty() ? ", recorded and shown only" : ", sent to " + destination) +
        (this->Sham.empty() ? "" : "; SHAM: the subject sees " + this->Sham));
  }
  catch (const InputError& e)
  {
    this->Options.regions.clear(); // off: the session goes on without it
    this->Say(LogLevel::Error, std::string("feedback is off: ") + e.what());
  }
}

void SessionFeedback::Note(const FeedbackValue& value, nlohmann::json& line)
{
  line["feedback"] = { { "value", std::isfinite(value.value) ? nlohmann::json(value.value) : nlohmann::json() },
    { "flags", value.flags }, { "sent_s", this->Live->LastSentS() } };
  if (this->TrS > 0.0)
  {
    // Pulse n starts the run's acquisition n (the first pulse starts the run).
    const long n = std::lround((value.acquisitionS - this->TriggerOffsetS) / this->TrS);
    if (const auto pulse = this->Pulses.PulseTime(n))
    {
      line["trigger_s"] = this->Seconds(*pulse);
    }
  }
  for (const std::string& problem : this->Live->TakeProblems())
  {
    this->Say(LogLevel::Warning, "feedback: " + problem);
  }
}

std::optional<FeedbackValue> SessionFeedback::Deliver(
  const VolumeProcessing& p, const Volume& corrected, Clock::time_point arrival, nlohmann::json& line)
{
  if (!this->Live)
  {
    return std::nullopt;
  }
  FeedbackInput in;
  in.index = p.index;
  in.acquisitionS = p.acquisitionS;
  in.voxels = corrected.Data().data();
  in.fdMm = p.motion.fdMm;
  in.spike = p.quality.spike;
  in.map = this->Map ? &this->Map->value : nullptr;
  in.mapIndex = this->MapIndex;
  const FeedbackValue value = this->Live->Deliver(in, arrival);
  this->Note(value, line);
  return value;
}

std::optional<FeedbackValue> SessionFeedback::DeliverUnusable(
  long index, double acquisitionS, Clock::time_point arrival, nlohmann::json& line)
{
  if (!this->Live)
  {
    return std::nullopt;
  }
  const FeedbackValue value = this->Live->DeliverUnusable(index, acquisitionS, arrival);
  this->Note(value, line);
  return value;
}

void SessionFeedback::NewMap(std::shared_ptr<const ActivityMap> map, long index)
{
  if (!this->Live || !map)
  {
    return;
  }
  this->Map = std::move(map);
  this->MapIndex = index;
  if (this->WholeTarget)
  {
    this->Live->Signal().SetNextTarget(TopFraction(*this->WholeTarget, this->Map->value, this->Options.topFraction));
  }
}

} // namespace neuroglow
