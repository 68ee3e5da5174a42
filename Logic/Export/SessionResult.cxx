#include "SessionResult.h"

#include "AnatomyReader.h"
#include "GlowGrading.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "SessionPipeline.h"
#include "Significance.h"
#include "TransformFiles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace neuroglow
{
namespace
{
std::string Part(const std::string& folder, const char* name)
{
  const std::string path = (std::filesystem::path(folder) / name).string();
  if (!std::filesystem::exists(path))
  {
    throw InputError("dicom export: " + folder + " has no " + name + " (not a finished session folder)");
  }
  return path;
}

SessionOptions RecordedOptions(const std::string& folder)
{
  const std::string path = Part(folder, "session_command.json");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return SessionOptionsFromJson(text.str(), path);
}

} // namespace

SessionResult ReadSessionResult(const std::string& folder, const std::string& t1)
{
  SessionResult r;
  r.options = RecordedOptions(folder);
  r.activity = ReadNiftiVolume(Part(folder, "activity_whole_run.nii.gz"));
  r.pvalue = ReadNiftiVolume(Part(folder, "pvalue_whole_run.nii.gz"));
  r.fmriToT1 = ReadMatrixFile(Part(folder, "fmri_to_t1.txt"));
  r.t1Path = t1.empty() ? r.options.t1Path : t1;
  if (r.t1Path.empty())
  {
    throw InputError("dicom export: " + folder + "/session_command.json names no T1 (give --t1)");
  }
  r.t1 = ReadAnatomy(r.t1Path);
  const std::filesystem::path mask = std::filesystem::path(folder) / "brain_mask.nii.gz";
  if (std::filesystem::exists(mask))
  {
    r.brainMask = ReadNiftiVolume(mask.string());
    if (!r.brainMask.GetGeometry().SameGrid(r.t1.GetGeometry(), 1e-3))
    {
      throw InputError("dicom export: " + mask.string() + " is not on the grid of the T1 " + r.t1Path);
    }
  }
  if (!r.activity.GetGeometry().SameGrid(r.pvalue.GetGeometry()))
  {
    throw InputError("dicom export: the whole-run map and its p-values are not on one grid");
  }
  return r;
}

Volume SessionResult::T1AsShown() const
{
  Volume shown = this->t1;
  if (!this->brainMask.Empty())
  {
    for (std::size_t v = 0; v < shown.Data().size(); ++v)
    {
      shown.Data()[v] = this->brainMask.Data()[v] > 0.5f ? shown.Data()[v] : 0.0f;
    }
  }
  return shown;
}

std::string MethodLabel(const SessionResult& result)
{
  return result.options.analysis.method == ActivityMethod::Glm ? "GLM" : "CCA";
}

std::string StatisticLabel(const SessionResult& result)
{
  return result.options.analysis.method == ActivityMethod::Glm ? "t" : "rho";
}

ThresholdedMap ThresholdResult(const SessionResult& result)
{
  const SessionOptions& o = result.options;
  // The session's brain is where its map holds p < 1 (the whole-run map is 1 outside it).
  std::vector<char> brain(result.pvalue.Data().size());
  std::transform(result.pvalue.Data().begin(), result.pvalue.Data().end(), brain.begin(),
    [](float p) { return static_cast<char>(p < 1.0f); });
  const PassingVoxels passing = FindPassingVoxels(
    result.activity, result.pvalue, brain, ChooseGlowThreshold(o.showAbove, o.pBelow, o.fdrQ), o.analysis.method);
  return ThresholdedMap{ PassingStatistic(result.activity, passing),
    GradedGlow(result.activity, passing, o.analysis.method), passing.rule, passing.count };
}

} // namespace neuroglow
