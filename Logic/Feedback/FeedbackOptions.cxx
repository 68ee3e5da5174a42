#include "FeedbackOptions.h"

#include "InputError.h"
#include "NiftiIO.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace neuroglow
{
namespace
{
constexpr const char* AtlasPrefix = "aal:";

double Number(const std::string& text, const std::string& what)
{
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
  {
    throw InputError(what + ": '" + text + "' is not a number");
  }
  return v;
}

std::string SmoothingName(const FeedbackSettings& s)
{
  switch (s.smoothing)
  {
    case FeedbackSmoothing::Exponential: return "ema:" + std::to_string(s.smoothingParameter);
    case FeedbackSmoothing::Kalman: return "kalman:" + std::to_string(s.smoothingParameter);
    case FeedbackSmoothing::None: break;
  }
  return "none";
}
} // namespace

RoiSpec ParseRoiSpec(const std::string& text)
{
  const auto comma = text.rfind(',');
  RoiSpec spec{ text.substr(0, comma), comma == std::string::npos ? "" : text.substr(comma + 1) };
  if (spec.source.empty() || (comma != std::string::npos && spec.name.empty()))
  {
    throw InputError("--roi '" + text + "': expected MASK.nii.gz[,NAME] or aal:LABEL[,NAME]");
  }
  if (spec.name.empty())
  {
    spec.name = spec.source.rfind(AtlasPrefix, 0) == 0 ? spec.source.substr(4)
                                                       : std::filesystem::path(spec.source).filename().string();
    for (const char* extension : { ".nii.gz", ".nii" })
    {
      const std::string e = extension;
      if (spec.name.size() > e.size() && spec.name.compare(spec.name.size() - e.size(), e.size(), e) == 0)
      {
        spec.name.resize(spec.name.size() - e.size());
        break;
      }
    }
  }
  return spec;
}

FeedbackKind ParseFeedbackKind(const std::string& text)
{
  if (text == "psc")
    return FeedbackKind::PercentSignalChange;
  if (text == "stat")
    return FeedbackKind::MapMean;
  if (text == "difference")
    return FeedbackKind::Difference;
  throw InputError("--feedback-kind '" + text + "': expected psc, stat or difference");
}

std::string FeedbackKindName(FeedbackKind kind)
{
  switch (kind)
  {
    case FeedbackKind::MapMean: return "stat";
    case FeedbackKind::Difference: return "difference";
    case FeedbackKind::PercentSignalChange: break;
  }
  return "psc";
}

void ParseBaseline(const std::string& text, FeedbackSettings& settings)
{
  if (text == "rest")
  {
    settings.baselineFirstS = 0.0;
    return;
  }
  if (text.rfind("first:", 0) == 0)
  {
    settings.baselineFirstS = Number(text.substr(6), "--baseline");
    if (settings.baselineFirstS > 0.0)
    {
      return;
    }
  }
  throw InputError("--baseline '" + text + "': expected rest or first:SECONDS (> 0)");
}

void ParseSmoothing(const std::string& text, FeedbackSettings& settings)
{
  if (text == "none")
  {
    settings.smoothing = FeedbackSmoothing::None;
    return;
  }
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if ((kind == "ema" || kind == "kalman") && colon != std::string::npos)
  {
    settings.smoothing = kind == "ema" ? FeedbackSmoothing::Exponential : FeedbackSmoothing::Kalman;
    settings.smoothingParameter = Number(text.substr(colon + 1), "--feedback-smoothing");
    return;
  }
  throw InputError("--feedback-smoothing '" + text + "': expected none, ema:ALPHA or kalman:RATIO");
}

void ParseRange(const std::string& text, FeedbackSettings& settings)
{
  const auto comma = text.find(',');
  if (comma == std::string::npos)
  {
    throw InputError("--feedback-range '" + text + "': expected LOW,HIGH");
  }
  settings.clampLow = Number(text.substr(0, comma), "--feedback-range");
  settings.clampHigh = Number(text.substr(comma + 1), "--feedback-range");
  if (!(settings.clampLow < settings.clampHigh))
  {
    throw InputError("--feedback-range '" + text + "': LOW must be below HIGH");
  }
}

nlohmann::json FeedbackOptionsJson(const FeedbackOptions& o)
{
  nlohmann::json j;
  j["regions"] = nlohmann::json::array();
  for (const RoiSpec& r : o.regions)
  {
    j["regions"].push_back({ { "source", r.source }, { "name", r.name } });
  }
  j["destination"] = o.destination;
  j["kind"] = FeedbackKindName(o.settings.kind);
  j["smoothing"] = SmoothingName(o.settings);
  // JSON has no infinity: an open end of the range is null.
  j["range"] = { std::isfinite(o.settings.clampLow) ? nlohmann::json(o.settings.clampLow) : nlohmann::json(nullptr),
    std::isfinite(o.settings.clampHigh) ? nlohmann::json(o.settings.clampHigh) : nlohmann::json(nullptr) };
  j["fd_limit_mm"] = o.settings.fdLimitMm;
  j["baseline_first_s"] = o.settings.baselineFirstS;
  j["top_fraction"] = o.topFraction;
  return j;
}

FeedbackOptions FeedbackOptionsFromJson(const nlohmann::json& j, const std::string& origin)
{
  FeedbackOptions o;
  try
  {
    for (const auto& r : j.at("regions"))
    {
      o.regions.push_back({ r.at("source").get<std::string>(), r.at("name").get<std::string>() });
    }
    o.destination = j.at("destination").get<std::string>();
    o.settings.kind = ParseFeedbackKind(j.at("kind").get<std::string>());
    ParseSmoothing(j.at("smoothing").get<std::string>(), o.settings);
    const auto& range = j.at("range");
    o.settings.clampLow = range.at(0).is_null() ? -INFINITY : range.at(0).get<double>();
    o.settings.clampHigh = range.at(1).is_null() ? INFINITY : range.at(1).get<double>();
    o.settings.fdLimitMm = j.at("fd_limit_mm").get<double>();
    o.settings.baselineFirstS = j.at("baseline_first_s").get<double>();
    o.topFraction = j.at("top_fraction").get<double>();
  }
  catch (const nlohmann::json::exception& e)
  {
    throw InputError(origin + ": the feedback settings are malformed (" + e.what() + ")");
  }
  return o;
}

std::vector<RegionOfInterest> ResolveRegions(const FeedbackOptions& options, const Geometry& fmri,
  const Eigen::Matrix4d& fmriToT1, const std::optional<Eigen::Matrix4d>& t1ToTemplate, const std::string& atlasFolder)
{
  std::vector<RegionOfInterest> regions;
  for (const RoiSpec& spec : options.regions)
  {
    if (spec.source.rfind(AtlasPrefix, 0) == 0)
    {
      if (!t1ToTemplate)
      {
        throw InputError("--roi " + spec.source +
          ": an atlas region needs the T1's registration to the Colin27 template (brain extraction on, or the "
          "template itself as the T1)");
      }
      const std::string folder = std::filesystem::path(atlasFolder).string();
      const int label = AtlasLabelNumber(folder + "/aal.nii.txt", spec.source.substr(4));
      const Volume mask = LabelMask(ReadNiftiVolume(folder + "/aal.nii.gz"), label);
      regions.push_back(RegionFromMask(spec.name, mask, fmri, *t1ToTemplate * fmriToT1));
      continue;
    }
    const Volume mask = ReadNiftiVolume(spec.source);
    const bool fmriWorld = mask.GetGeometry().SameGrid(fmri, 1e-3);
    regions.push_back(RegionFromMask(spec.name, mask, fmri, fmriWorld ? Eigen::Matrix4d::Identity().eval() : fmriToT1));
  }
  return regions;
}

} // namespace neuroglow
