#pragma once
// What the operator asks of the neurofeedback, as the CLI's flags and session_command.json
// hold it, and the regions it names resolved onto the fMRI grid once the session knows that
// grid and its co-registration:
//   --roi SPEC[,NAME]     (repeatable) the first is the target, a second the reference. SPEC:
//                          a NIfTI mask (on the fMRI grid: fMRI world; any other grid: T1
//                          world), or aal:LABEL (an AAL region, through the T1's registration
//                          to the Colin27 template);
//   --roi-top FRACTION     the target becomes its top fraction of voxels by the current map
//                          (re-chosen as each map comes: a "dynamic ROI");
//   --feedback URI         udp://HOST:PORT or tcp://HOST:PORT (FeedbackSender.h); none: the
//                          values are recorded and shown only;
//   --feedback-kind psc|stat|difference, --baseline rest|first:SECONDS,
//   --feedback-smoothing none|ema:ALPHA|kalman:RATIO, --feedback-range LOW,HIGH,
//   --feedback-fd-limit MM.

#include "FeedbackSignal.h"
#include "RegionOfInterest.h"

#include <nlohmann/json_fwd.hpp>

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

struct RoiSpec
{
  std::string source; // a mask's path, or "aal:LABEL"
  std::string name;   // as the lines and the display call it
};

struct FeedbackOptions
{
  std::vector<RoiSpec> regions; // none: no feedback
  std::string destination;      // "": record and show only
  FeedbackSettings settings;
  double topFraction = 0.0; // > 0: the dynamic target
  bool Enabled() const { return !this->regions.empty(); }
};

/// "PATH[,NAME]" or "aal:LABEL[,NAME]"; NAME defaults to the file's stem or the label.
RoiSpec ParseRoiSpec(const std::string& text);
/// psc, stat, difference. Throws InputError listing them.
FeedbackKind ParseFeedbackKind(const std::string& text);
std::string FeedbackKindName(FeedbackKind kind);
/// "rest" or "first:SECONDS" into settings.baselineFirstS.
void ParseBaseline(const std::string& text, FeedbackSettings& settings);
/// "none", "ema:ALPHA", "kalman:RATIO".
void ParseSmoothing(const std::string& text, FeedbackSettings& settings);
/// "LOW,HIGH".
void ParseRange(const std::string& text, FeedbackSettings& settings);

nlohmann::json FeedbackOptionsJson(const FeedbackOptions& options);
/// Throws InputError naming `origin` for a malformed object.
FeedbackOptions FeedbackOptionsFromJson(const nlohmann::json& json, const std::string& origin);

/// The regions on the fMRI grid, in the order given. `fmriToT1`: fMRI world -> T1 world (RAS
/// mm); `t1ToTemplate`: T1 world -> template world, needed for aal: regions (else they are
/// refused, saying why); `atlasFolder` holds aal.nii.gz and aal.nii.txt.
std::vector<RegionOfInterest> ResolveRegions(const FeedbackOptions& options, const Geometry& fmri,
  const Eigen::Matrix4d& fmriToT1, const std::optional<Eigen::Matrix4d>& t1ToTemplate, const std::string& atlasFolder);

} // namespace neuroglow
