#include "SessionExports.h"

#include "JsonText.h"
#include "MotionMeasures.h"
#include "NiftiIO.h"
#include "TransformFiles.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace neuroglow
{

std::vector<std::string> WriteSessionExports(const std::string& folder, const SessionPipeline& pipeline,
  const std::vector<std::pair<long, MotionEstimate>>& motion, const TaskDesign& design, double runSeconds,
  std::vector<std::string>& problems)
{
  namespace fs = std::filesystem;
  std::vector<std::string> written;
  auto path = [&](const char* name) { return (fs::path(folder) / name).string(); };
  auto attempt = [&](const char* name, const std::function<void()>& write) {
    try
    {
      write();
      written.push_back(name);
    }
    catch (const std::exception& e)
    {
      problems.push_back(std::string(name) + ": not written (" + e.what() + ")");
    }
  };
  nlohmann::json maps = nlohmann::json::object();
  const std::string statistic = pipeline.Method() == ActivityMethod::Glm
    ? "GLM t of the contrast (AR(1)-corrected)"
    : "signed restricted canonical correlation rho";
  if (const auto map = pipeline.WholeRunMap(true))
  {
    attempt("activity_whole_run.nii.gz", [&] { WriteNifti(path("activity_whole_run.nii.gz"), map->value); });
    attempt("pvalue_whole_run.nii.gz", [&] { WriteNifti(path("pvalue_whole_run.nii.gz"), map->pvalue); });
    maps["main"] = "activity_whole_run.nii.gz";
    maps["activity_whole_run.nii.gz"] = { { "what", "the session's result: every processed volume of the run" },
      { "statistic", statistic }, { "volumes", map->samples }, { "effective_samples", map->effectiveSamples },
      { "pvalues", "pvalue_whole_run.nii.gz" } };
  }
  else
  {
    problems.push_back("activity_whole_run.nii.gz: not written (too few volumes for the method)");
  }
  if (const auto map = pipeline.Map(true))
  {
    attempt("activity.nii.gz", [&] { WriteNifti(path("activity.nii.gz"), map->value); });
    attempt("pvalue.nii.gz", [&] { WriteNifti(path("pvalue.nii.gz"), map->pvalue); });
    maps["activity.nii.gz"] = { { "what",
                                  "the live view's last sliding window (" + std::to_string(map->samples) + " of " +
                                    std::to_string(pipeline.WindowVolumes()) + " volumes)" },
      { "statistic", statistic }, { "volumes", map->samples }, { "effective_samples", map->effectiveSamples },
      { "pvalues", "pvalue.nii.gz" } };
  }
  else
  {
    problems.push_back("activity.nii.gz: not written (the window never filled: too few volumes)");
  }
  if (!maps.empty())
  {
    attempt("maps.json", [&] {
      std::ofstream out(path("maps.json"));
      out << ToJsonText(maps, 2) << "\n";
      if (!out)
      {
        throw std::runtime_error("write failed");
      }
    });
  }
  if (!motion.empty())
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
    attempt("motion.tsv", [&] { WriteMotionTsv(path("motion.tsv"), matrices); });
    attempt("motion.par", [&] { WriteParFile(path("motion.par"), parameters); });
    attempt("fd.tsv", [&] { WriteColumnTsv(path("fd.tsv"), "fd_mm", fd); });
    attempt("volumes.tsv", [&] {
      std::ofstream out(path("volumes.tsv"));
      out << "row\tacquisition\ttime_s\tfd_mm\tflags\n";
      for (std::size_t r = 0; r < motion.size(); ++r)
      {
        const long index = motion[r].first;
        out << r << "\t" << index << "\t" << pipeline.AcquisitionS(index) << "\t" << motion[r].second.fdMm << "\t"
            << MotionFlagNames(motion[r].second.flags) << "\n";
      }
      if (!out)
      {
        throw std::runtime_error("write failed");
      }
    });
  }
  attempt("events.tsv", [&] {
    std::ofstream out(path("events.tsv"));
    design.WriteEventsTsv(out, 0.0, runSeconds);
    if (!out)
    {
      throw std::runtime_error("write failed");
    }
  });
  if (pipeline.Prepared())
  {
    attempt("fmri_to_t1.txt", [&] { WriteMatrixFile(path("fmri_to_t1.txt"), pipeline.FmriToT1()); });
  }
  const RunQuality& quality = pipeline.Quality();
  if (!quality.Volumes().empty())
  {
    attempt("qa.tsv", [&] {
      std::ofstream out(path("qa.tsv"));
      out << "acquisition\ttime_s\tfd_mm\tdvars_percent\tglobal_percent\tspike\tcensor_fd\n";
      for (const VolumeQuality& q : quality.Volumes())
      {
        out << q.index << "\t" << q.timeS << "\t" << q.fdMm << "\t" << q.dvarsPercent << "\t" << q.globalPercent << "\t"
            << (q.spike ? 1 : 0) << "\t" << (q.highMotion ? 1 : 0) << "\n";
      }
      if (!out)
      {
        throw std::runtime_error("write failed");
      }
    });
    attempt("tsnr.nii.gz", [&] { WriteNifti(path("tsnr.nii.gz"), quality.TsnrMap()); });
    attempt("qa.json", [&] {
      std::ofstream out(path("qa.json"));
      out << ToJsonText(quality.Summary(pipeline.LatestShown().get()), 2) << "\n";
      if (!out)
      {
        throw std::runtime_error("write failed");
      }
    });
  }
  return written;
}

} // namespace neuroglow
