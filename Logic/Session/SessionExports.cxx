#include "SessionExports.h"

#include "JsonText.h"
#include "MotionMeasures.h"
#include "NiftiIO.h"
#include "TransformFiles.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>

namespace neuroglow
{

namespace
{

/// Writes the parts of the exports one by one into the session folder: a part that fails is
/// reported and the others are still written.
class ExportFolder
{
public:
  ExportFolder(const std::string& folder, std::vector<std::string>& problems)
    : Folder(folder)
    , Problems(problems)
  {
  }

  std::string Path(const char* name) const { return (std::filesystem::path(this->Folder) / name).string(); }

  void Attempt(const char* name, const std::function<void()>& write)
  {
    try
    {
      write();
      this->Written.push_back(name);
    }
    catch (const std::exception& e)
    {
      this->Problems.push_back(std::string(name) + ": not written (" + e.what() + ")");
    }
  }

  /// A text file written through `write`; a stream that failed is an error.
  void AttemptText(const char* name, const std::function<void(std::ostream&)>& write)
  {
    this->Attempt(name, [&] {
      std::ofstream out(this->Path(name));
      write(out);
      if (!out)
      {
        throw std::runtime_error("write failed");
      }
    });
  }

  void Report(const std::string& problem) { this->Problems.push_back(problem); }

  std::vector<std::string> TakeWritten() { return std::move(this->Written); }

private:
  std::string Folder;
  std::vector<std::string>& Problems;
  std::vector<std::string> Written;
};

/// The entry of maps.json that says what one exported map is.
nlohmann::json DescribeMap(
  const std::string& what, const std::string& statistic, const ActivityMap& map, const char* pvalueName)
{
  return { { "what", what }, { "statistic", statistic }, { "volumes", map.samples },
    { "effective_samples", map.effectiveSamples }, { "pvalues", pvalueName } };
}

/// The whole-run map and the last window's map with their p-values, and maps.json naming them.
void WriteActivityMaps(ExportFolder& out, const SessionPipeline& pipeline)
{
  nlohmann::json maps = nlohmann::json::object();
  const std::string statistic = pipeline.Method() == ActivityMethod::Glm
    ? "GLM t of the contrast (AR(1)-corrected)"
    : "signed restricted canonical correlation rho";
  if (const auto map = pipeline.WholeRunMap(true))
  {
    out.Attempt("activity_whole_run.nii.gz", [&] { WriteNifti(out.Path("activity_whole_run.nii.gz"), map->value); });
    out.Attempt("pvalue_whole_run.nii.gz", [&] { WriteNifti(out.Path("pvalue_whole_run.nii.gz"), map->pvalue); });
    maps["main"] = "activity_whole_run.nii.gz";
    maps["activity_whole_run.nii.gz"] = DescribeMap(
      "the session's result: every processed volume of the run", statistic, *map, "pvalue_whole_run.nii.gz");
  }
  else
  {
    out.Report("activity_whole_run.nii.gz: not written (too few volumes for the method)");
  }
  if (const auto map = pipeline.Map(true))
  {
    out.Attempt("activity.nii.gz", [&] { WriteNifti(out.Path("activity.nii.gz"), map->value); });
    out.Attempt("pvalue.nii.gz", [&] { WriteNifti(out.Path("pvalue.nii.gz"), map->pvalue); });
    const std::string what = "the live view's last sliding window (" + std::to_string(map->samples) + " of " +
      std::to_string(pipeline.WindowVolumes()) + " volumes)";
    maps["activity.nii.gz"] = DescribeMap(what, statistic, *map, "pvalue.nii.gz");
  }
  else
  {
    out.Report("activity.nii.gz: not written (the window never filled: too few volumes)");
  }
  if (!maps.empty())
  {
    out.AttemptText("maps.json", [&](std::ostream& text) { text << ToJsonText(maps, 2) << "\n"; });
  }
}

/// motion.tsv, motion.par, fd.tsv and volumes.tsv: one row per processed volume.
void WriteMotionFiles(
  ExportFolder& out, const SessionPipeline& pipeline, const std::vector<std::pair<long, MotionEstimate>>& motion)
{
  std::vector<Eigen::Matrix4d> matrices;
  std::vector<RigidParameters> parameters;
  std::vector<double> fd;
  for (const auto& [index, estimate] : motion)
  {
    matrices.push_back(estimate.motion);
    parameters.push_back(estimate.parameters);
    fd.push_back(estimate.fdMm);
  }
  out.Attempt("motion.tsv", [&] { WriteMotionTsv(out.Path("motion.tsv"), matrices); });
  out.Attempt("motion.par", [&] { WriteParFile(out.Path("motion.par"), parameters); });
  out.Attempt("fd.tsv", [&] { WriteColumnTsv(out.Path("fd.tsv"), "fd_mm", fd); });
  out.AttemptText("volumes.tsv", [&](std::ostream& text) {
    text << "row\tacquisition\ttime_s\tfd_mm\tflags\n";
    for (std::size_t r = 0; r < motion.size(); ++r)
    {
      const long index = motion[r].first;
      text << r << "\t" << index << "\t" << pipeline.AcquisitionS(index) << "\t" << motion[r].second.fdMm << "\t"
           << MotionFlagNames(motion[r].second.flags) << "\n";
    }
  });
}

/// qa.tsv (one row per volume), tsnr.nii.gz and qa.json (the summary).
void WriteQualityFiles(ExportFolder& out, const SessionPipeline& pipeline)
{
  const RunQuality& quality = pipeline.Quality();
  out.AttemptText("qa.tsv", [&](std::ostream& text) {
    text << "acquisition\ttime_s\tfd_mm\tdvars_percent\tglobal_percent\tspike\tcensor_fd\n";
    for (const VolumeQuality& q : quality.Volumes())
    {
      text << q.index << "\t" << q.timeS << "\t" << q.fdMm << "\t" << q.dvarsPercent << "\t" << q.globalPercent << "\t"
           << (q.spike ? 1 : 0) << "\t" << (q.highMotion ? 1 : 0) << "\n";
    }
  });
  out.Attempt("tsnr.nii.gz", [&] { WriteNifti(out.Path("tsnr.nii.gz"), quality.TsnrMap()); });
  out.AttemptText("qa.json",
    [&](std::ostream& text) { text << ToJsonText(quality.Summary(pipeline.LatestShown().get()), 2) << "\n"; });
}

} // namespace

std::vector<std::string> WriteSessionExports(const std::string& folder, const SessionPipeline& pipeline,
  const std::vector<std::pair<long, MotionEstimate>>& motion, const TaskDesign& design, double runSeconds,
  std::vector<std::string>& problems)
{
  ExportFolder out(folder, problems);
  WriteActivityMaps(out, pipeline);
  if (!motion.empty())
  {
    WriteMotionFiles(out, pipeline, motion);
  }
  out.AttemptText("events.tsv", [&](std::ostream& text) { design.WriteEventsTsv(text, 0.0, runSeconds); });
  if (pipeline.Prepared())
  {
    out.Attempt("fmri_to_t1.txt", [&] { WriteMatrixFile(out.Path("fmri_to_t1.txt"), pipeline.FmriToT1()); });
  }
  if (!pipeline.Quality().Volumes().empty())
  {
    WriteQualityFiles(out, pipeline);
  }
  if (const auto& brain = pipeline.Brain())
  {
    out.Attempt("brain_mask.nii.gz", [&] {
      WriteNifti(out.Path("brain_mask.nii.gz"), MaskVolume(pipeline.T1().GetGeometry(), brain->mask), "uint8");
    });
    out.Attempt("t1_to_template.txt", [&] { WriteMatrixFile(out.Path("t1_to_template.txt"), brain->t1ToTemplate); });
  }
  return out.TakeWritten();
}

} // namespace neuroglow
