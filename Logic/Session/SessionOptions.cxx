#include "SessionOptions.h"

#include "DesignFiles.h"
#include "FolderSource.h"
#include "InputError.h"
#include "JsonText.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace neuroglow
{
namespace
{
// The events file's design, else equal blocks of the period.
TaskDesign DesignOf(const AnalysisOptions& o, const OptionNames& names)
{
  if (!o.eventsFile.empty())
  {
    return ReadDesign(o.eventsFile, o.trS);
  }
  if (!(o.periodS > 0.0) || !std::isfinite(o.periodS))
  {
    throw InputError(names.prefix + names.period + " must be positive seconds");
  }
  return TaskDesign::Periodic(BlockParadigm::EqualBlocks(o.periodS, o.taskFirst));
}

void RequireGiven(const std::string& value, const std::string& name, const std::string& prefix)
{
  if (value.empty())
  {
    throw InputError(prefix + name + " is needed");
  }
}

void RequireFraction(double value, const std::string& name, const std::string& prefix)
{
  if (!(value >= 0.0 && value <= 1.0))
  {
    throw InputError(prefix + name + " must lie in [0, 1]");
  }
}

void RequireNotNegative(double value, const std::string& name, const std::string& prefix)
{
  if (!(value >= 0.0))
  {
    throw InputError(prefix + name + " must not be negative");
  }
}

// Refuses what the glow's threshold and the censoring cannot take.
void CheckThresholds(const SessionOptions& o, const OptionNames& names)
{
  RequireNotNegative(o.showAbove, names.showAbove, names.prefix);
  RequireFraction(o.pBelow, names.pBelow, names.prefix);
  RequireFraction(o.fdrQ, names.fdrQ, names.prefix);
  RequireNotNegative(o.censorFdMm, names.censorFd, names.prefix);
}

ActivityMethod MethodOf(const nlohmann::json& j, const std::string& origin)
{
  const std::string name = j.at("method").get<std::string>();
  const std::optional<ActivityMethod> method = MethodNamed(name);
  if (!method)
  {
    throw InputError(origin + ": method \"" + name + "\" is not cca or glm");
  }
  return *method;
}

// The keys of the first versions' session_command.json (at()); later keys are optional.
void ReadFirstKeys(const nlohmann::json& j, SessionOptions& o, const std::string& origin)
{
  o.source = j.at("source").get<std::string>();
  o.t1Path = j.at("t1").get<std::string>();
  o.analysis.periodS = j.at("period_s").get<double>();
  o.analysis.windowS = j.at("window_s").get<double>();
  o.analysis.method = MethodOf(j, origin);
  o.analysis.trS = j.at("tr_s").get<double>();
  o.analysis.taskFirst = !j.at("rest_first").get<bool>();
  o.showAbove = j.at("show_above").get<double>();
  o.fdrQ = j.at("fdr_q").get<double>();
  o.framesFolder = j.at("frames").get<std::string>();
  o.exportEachMap = j.at("each_map").get<bool>();
  o.illumination = !j.at("no_illumination").get<bool>();
  o.t1TransferFunction = j.at("tf").get<std::string>();
  o.emissionTransferFunction = j.at("emission_tf").get<std::string>();
}

void ReadLaterKeys(const nlohmann::json& j, SessionOptions& o)
{
  o.pBelow = j.value("p_below", o.pBelow);
  o.censorFdMm = j.value("censor_fd_mm", o.censorFdMm);
  o.runStart = j.value("run_start", o.runStart); // before the run's clock was anchored: the source's
  o.triggerOffsetS = j.value("trigger_offset_s", o.triggerOffsetS);
  o.analysis.eventsFile = j.value("events", o.analysis.eventsFile); // before designs came from files
  o.analysis.contrast = j.value("contrast", o.analysis.contrast);
  o.analysis.derivatives = j.value("derivatives", o.analysis.derivatives);
  o.analysis.motionRegressors = j.value("motion_regressors", o.analysis.motionRegressors); // before nuisance
  o.analysis.motionDerivatives = j.value("motion_derivatives", o.analysis.motionDerivatives);
  o.analysis.polynomialDrift = j.value("polynomial_drift", o.analysis.polynomialDrift);
  o.brain = j.value("brain", std::string("off")); // folders recorded before brain extraction showed the whole T1
  o.brainTemplate = j.value("brain_template", o.brainTemplate);
  o.series = j.value("series", o.series);
  if (j.contains("feedback")) // before neurofeedback: none
  {
    o.feedback = FeedbackOptionsFromJson(j["feedback"], "session_command.json");
  }
  o.feedbackSham = j.value("feedback_sham", o.feedbackSham);
  o.triggerDevice = j.value("trigger_device", o.triggerDevice);
}
} // namespace

std::string SessionOptions::PresetPath(const std::string& name)
{
  return std::string(NEUROGLOW_PRESET_DIR) + "/" + name;
}

ActivitySettings ActivitySettingsFrom(const AnalysisOptions& o, const OptionNames& names)
{
  if (!(o.trS >= 0.0))
  {
    throw InputError(names.prefix + names.tr + " must not be negative");
  }
  if (!o.wholeRun && !(o.windowS > 0.0))
  {
    throw InputError(names.prefix + names.window + " must be positive seconds");
  }
  ActivitySettings s;
  s.method = o.method;
  s.trS = o.trS;
  s.windowS = o.windowS;
  s.wholeRun = o.wholeRun;
  s.design = DesignOf(o, names);
  s.contrast = s.design.Contrast(o.contrast);
  s.temporalDerivatives = o.derivatives;
  s.noiseModel = o.noiseModel;
  s.motionRegressors = o.motionRegressors || o.motionDerivatives;
  s.motionDerivatives = o.motionDerivatives;
  s.polynomialDrift = o.polynomialDrift;
  return s;
}

SessionSettings SessionSettingsFrom(const SessionOptions& o, const OptionNames& names)
{
  RequireGiven(o.source, names.source, names.prefix);
  RequireGiven(o.t1Path, names.t1, names.prefix);
  RequireGiven(o.outputFolder, names.outputFolder, names.prefix);
  CheckThresholds(o, names);
  SessionSettings s;
  s.activity = ActivitySettingsFrom(o.analysis, names);
  s.t1Path = o.t1Path;
  s.t1TransferFunction = o.t1TransferFunction;
  s.emissionTransferFunction = o.emissionTransferFunction;
  s.illumination = o.illumination;
  s.brain = ParseBrainChoice(o.brain);
  s.brainTemplate = o.brainTemplate;
  s.glowThreshold = ChooseGlowThreshold(o.showAbove, o.pBelow, o.fdrQ);
  s.censorHighMotion = o.censorFdMm > 0.0;
  if (s.censorHighMotion)
  {
    s.motion.fdThresholdMm = o.censorFdMm;
  }
  s.runStartIndex = o.runStart;
  s.triggerOffsetS = o.triggerOffsetS;
  s.sliceMosaic = o.sliceMosaic || !o.framesFolder.empty();
  s.framesFolder = o.framesFolder;
  s.exportEachMap = o.exportEachMap;
  s.feedback = o.feedback;
  s.feedbackSham = o.feedbackSham;
  s.triggerDevice = o.triggerDevice;
  return s;
}

std::string SessionSourceUri(const SessionOptions& o)
{
  return ChooseSeriesInUri(o.source, o.series);
}

std::string MethodName(ActivityMethod method)
{
  return method == ActivityMethod::Glm ? "glm" : "cca";
}

std::optional<ActivityMethod> MethodNamed(const std::string& name)
{
  for (ActivityMethod method : { ActivityMethod::Cca, ActivityMethod::Glm })
  {
    if (name == MethodName(method))
    {
      return method;
    }
  }
  return std::nullopt;
}

std::string SessionOptionsJson(const SessionOptions& o)
{
  const AnalysisOptions& a = o.analysis;
  nlohmann::json j = { { "source", o.source }, { "t1", o.t1Path }, { "period_s", a.periodS }, { "window_s", a.windowS },
    { "method", MethodName(a.method) }, { "tr_s", a.trS }, { "show_above", o.showAbove }, { "fdr_q", o.fdrQ },
    { "p_below", o.pBelow }, { "censor_fd_mm", o.censorFdMm }, { "rest_first", !a.taskFirst },
    { "frames", o.framesFolder }, { "each_map", o.exportEachMap }, { "no_illumination", !o.illumination },
    { "tf", o.t1TransferFunction }, { "emission_tf", o.emissionTransferFunction }, { "run_start", o.runStart },
    { "trigger_offset_s", o.triggerOffsetS }, { "events", a.eventsFile }, { "contrast", a.contrast },
    { "derivatives", a.derivatives }, { "motion_regressors", a.motionRegressors },
    { "motion_derivatives", a.motionDerivatives }, { "polynomial_drift", a.polynomialDrift } };
  j["brain"] = o.brain;
  j["brain_template"] = o.brainTemplate;
  j["series"] = o.series;
  j["feedback"] = FeedbackOptionsJson(o.feedback);
  j["feedback_sham"] = o.feedbackSham;
  j["trigger_device"] = o.triggerDevice;
  return ToJsonText(j, 2);
}

SessionOptions SessionOptionsFromJson(const std::string& text, const std::string& origin)
{
  SessionOptions o;
  try
  {
    const nlohmann::json j = nlohmann::json::parse(text);
    ReadFirstKeys(j, o, origin);
    ReadLaterKeys(j, o);
  }
  catch (const nlohmann::json::exception& e)
  {
    throw InputError(origin + ": not the settings of a session (" + e.what() + ")");
  }
  return o;
}

} // namespace neuroglow
