// neuroglow activity: the sliding-window CCA (or GLM) map of a run, as the live display
// would compute it volume by volume.
#include "Commands.h"

#include "AnalysisFlags.h"

#include "InputError.h"
#include "MotionMeasures.h"
#include "NiftiIO.h"
#include "Resample.h"
#include "Significance.h"
#include "SlidingWindowActivity.h"
#include "TransformFiles.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace neuroglow::cli
{
namespace
{
// What the command line asks for: the analysis (shared with `session`) and this command's own.
struct ActivityCommandLine
{
  AnalysisOptions analysis;
  std::string run, out, pvalue, everyVolume, motion, timings;
  double q = 0.0, exactFrom = 0.0, censorFdMm = 0.0;
  bool unrestricted = false, noFilters = false, censor = false;
};

// The analysis the options ask for; `fileTrS` is the run's own TR (0: unknown).
ActivitySettings SettingsFor(const ActivityCommandLine& c, double fileTrS)
{
  AnalysisOptions a = c.analysis;
  a.trS = a.trS > 0.0 ? a.trS : fileTrS;
  if (!(a.trS > 0.0))
  {
    throw InputError(c.run + ": has no TR in its header; give --tr");
  }
  RequireOneDesign(a, "activity");
  ActivitySettings s = ActivitySettingsFrom(a, FlagNames("activity"));
  s.restricted = !c.unrestricted;
  s.spatialFilters = !c.noFilters;
  return s;
}

NiftiFile ReadRun(const std::string& path)
{
  NiftiFile file = ReadNifti(path);
  if (file.series.volumes.size() < 2)
  {
    throw InputError(path + ": has one volume; a 4D run is needed");
  }
  return file;
}

// The motion estimates to realign with (none without --motion), one per volume.
std::vector<Eigen::Matrix4d> MotionFor(const ActivityCommandLine& c, std::size_t volumes)
{
  std::vector<Eigen::Matrix4d> motion;
  if (!c.motion.empty())
  {
    motion = ReadMotionTsv(c.motion);
    if (motion.size() != volumes)
    {
      throw InputError(
        c.motion + ": has " + std::to_string(motion.size()) + " rows for " + std::to_string(volumes) + " volumes");
    }
  }
  return motion;
}

// The grid's centre (world mm): the session's motion parameters are about it (MotionCorrector).
Eigen::Vector3d GridCentre(const Geometry& grid)
{
  const auto& d = grid.dims;
  return grid.IndexToWorld(Eigen::Vector3d(d[0] - 1, d[1] - 1, d[2] - 1) / 2.0);
}

// Refuses --censor-fd without the motion it is computed from, or with a threshold that is not
// a positive number of mm.
void RequireCensoring(const ActivityCommandLine& c)
{
  if (!c.censor)
  {
    return;
  }
  if (c.motion.empty())
  {
    throw InputError("activity: --censor-fd needs the run's realignment to compute FD from, --motion MOTION.tsv");
  }
  if (!(c.censorFdMm > 0.0) || !std::isfinite(c.censorFdMm))
  {
    std::ostringstream why;
    why << "activity: --censor-fd must be a positive framewise displacement in mm, not " << c.censorFdMm;
    throw InputError(why.str());
  }
}

// Per volume, whether --censor-fd leaves it out: FD (Power's, as the session's motion
// correction computes it from consecutive estimates about the grid's centre) above the
// threshold, as RunQuality marks a volume to censor. Volume 0 has FD 0.
std::vector<bool> CensoredVolumes(const ActivityCommandLine& c, std::size_t volumes,
  const std::vector<Eigen::Matrix4d>& motion, const Eigen::Vector3d& centre)
{
  std::vector<bool> censored(volumes, false);
  if (!c.censor)
  {
    return censored;
  }
  for (std::size_t a = 1; a < motion.size(); ++a)
  {
    const double fd =
      FramewiseDisplacement(ParametersFromMatrix(motion[a - 1], centre), ParametersFromMatrix(motion[a], centre));
    censored[a] = fd > c.censorFdMm;
  }
  return censored;
}

void CreateFolder(const std::string& folder)
{
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error)
  {
    throw InputError(folder + ": cannot create (" + error.message() + ")");
  }
}

// The final map and the ms each volume's update took (new volume in, map out).
struct MappedRun
{
  ActivityMap map;
  std::vector<double> ms;
};

// Adds the run volume by volume, as the live display would; writes each map with --every-volume.
// A censored volume is left out of the window (the others keep their times, a x TR); the map
// after it is computed from the window as it was, as in the session.
MappedRun MapVolumeByVolume(const ActivityCommandLine& c, VolumeSeries& run, const std::vector<Eigen::Matrix4d>& motion,
  const std::vector<bool>& censored, SlidingWindowActivity& activity, double trS)
{
  MappedRun mapped;
  const Eigen::Vector3d centre = GridCentre(run.geometry);
  for (std::size_t a = 0; a < run.volumes.size(); ++a)
  {
    auto start = std::chrono::steady_clock::now();
    if (!censored[a])
    {
      const Volume volume =
        motion.empty() ? std::move(run.volumes[a]) : ResampleToGrid(run.volumes[a], run.geometry, motion[a]);
      RealignmentParameters parameters{}; // about the grid's centre, as the session's estimates
      if (!motion.empty())
      {
        parameters = RealignmentOf(ParametersFromMatrix(motion[a], centre));
      }
      start = std::chrono::steady_clock::now(); // the update: new volume in, map out
      activity.AddVolume(volume, a * trS, parameters);
    }
    // p-values only where they are written: the final map.
    const bool last = a + 1 == run.volumes.size();
    mapped.map = activity.Compute(MapRequest{ last && (!c.pvalue.empty() || c.q > 0.0), c.exactFrom });
    mapped.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (!c.everyVolume.empty())
    {
      char name[64];
      std::snprintf(name, sizeof(name), "map_%04zu.nii.gz", a);
      WriteNifti((std::filesystem::path(c.everyVolume) / name).string(), mapped.map.value);
    }
  }
  return mapped;
}

// Update cost once the window is full (the steady state of a live run), ms.
struct UpdateCost
{
  double median = 0.0, worst = 0.0;
};

UpdateCost SteadyCost(const std::vector<double>& ms, std::size_t windowVolumes)
{
  std::vector<double> steady(ms.begin() + std::min<std::size_t>(ms.size() - 1, windowVolumes), ms.end());
  std::sort(steady.begin(), steady.end());
  return { steady[steady.size() / 2], steady.back() };
}

void WriteTimings(const std::string& path, const MappedRun& mapped, int windowVolumes, const UpdateCost& cost)
{
  std::ofstream out(path);
  out << nlohmann::json({ { "ms_per_update", mapped.ms }, { "window_volumes", windowVolumes },
                          { "median_ms_full_window", cost.median }, { "max_ms_full_window", cost.worst } })
           .dump()
      << "\n";
  if (!out)
  {
    throw InputError(path + ": cannot write");
  }
}

// The Benjamini-Hochberg threshold at q over the brain's p-values, and the voxels passing it.
void ReportFdr(double q, const ActivityMap& map, const std::vector<unsigned char>& mask)
{
  std::vector<double> tested;
  for (std::size_t v = 0; v < map.pvalue.Data().size(); ++v)
  {
    if (mask[v])
    {
      tested.push_back(map.pvalue.Data()[v]);
    }
  }
  const double threshold = FdrThreshold(tested, q);
  const auto passing =
    std::count_if(tested.begin(), tested.end(), [&](double p) { return p <= threshold && threshold > 0.0; });
  std::cout << "activity: FDR q = " << q << ": p <= " << threshold << ", " << passing << " of " << tested.size()
            << " brain voxels\n";
}

void PrintSummary(const ActivityCommandLine& c, std::size_t volumes, const SlidingWindowActivity& activity,
  const ActivityMap& map, const UpdateCost& cost)
{
  std::cout << "activity: " << volumes << " volumes, window " << activity.WindowVolumes() << " volumes, Neff "
            << map.effectiveSamples << " (noise AR1 " << map.noiseAr1 << "), update " << cost.median << " ms median, "
            << cost.worst << " ms max";
  if (c.exactFrom > 0.0 && c.analysis.method == ActivityMethod::Cca)
  {
    std::cout << "; exact from " << c.exactFrom << ": " << map.boundedVoxels << " of "
              << std::count(activity.Mask().begin(), activity.Mask().end(), 1) << " brain voxels bounded";
  }
  std::cout << "\n";
}

// With --censor-fd: how many volumes were left out, and which (acquisition indices).
void PrintCensored(const ActivityCommandLine& c, const std::vector<bool>& censored)
{
  if (!c.censor)
  {
    return;
  }
  std::ostringstream indices;
  for (std::size_t a = 0; a < censored.size(); ++a)
  {
    if (censored[a])
    {
      indices << " " << a;
    }
  }
  const auto count = std::count(censored.begin(), censored.end(), true);
  std::cout << "activity: censored " << count << " of " << censored.size() << " volumes over FD " << c.censorFdMm
            << " mm" << (count > 0 ? ":" : "") << indices.str() << "\n";
}

void RunActivity(const ActivityCommandLine& c)
{
  RequireCensoring(c);
  NiftiFile file = ReadRun(c.run);
  VolumeSeries& run = file.series;
  const ActivitySettings s = SettingsFor(c, run.trSeconds);
  const std::vector<Eigen::Matrix4d> motion = MotionFor(c, run.volumes.size());
  const std::vector<bool> censored = CensoredVolumes(c, run.volumes.size(), motion, GridCentre(run.geometry));
  if (s.motionRegressors && motion.empty())
  {
    throw InputError("activity: --nuisance motion needs the run's realignment, --motion MOTION.tsv");
  }
  if (!c.everyVolume.empty())
  {
    CreateFolder(c.everyVolume);
  }
  SlidingWindowActivity activity(run.geometry, s);
  const std::size_t volumes = run.volumes.size();
  const MappedRun mapped = MapVolumeByVolume(c, run, motion, censored, activity, s.trS);
  WriteNifti(c.out, mapped.map.value);
  if (!c.pvalue.empty())
  {
    WriteNifti(c.pvalue, mapped.map.pvalue);
  }
  const UpdateCost cost = SteadyCost(mapped.ms, activity.WindowVolumes());
  if (!c.timings.empty())
  {
    WriteTimings(c.timings, mapped, activity.WindowVolumes(), cost);
  }
  if (c.q > 0.0)
  {
    ReportFdr(c.q, mapped.map, activity.Mask());
  }
  PrintSummary(c, volumes, activity, mapped.map, cost);
  PrintCensored(c, censored);
}
} // namespace

void AddActivityCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "activity", "Task-locked activity map of a run: sliding-window restricted CCA (or GLM), updated per volume");
  auto c = std::make_shared<ActivityCommandLine>();
  AnalysisOptions& a = c->analysis;
  cmd->add_option("RUN", c->run, "4D NIfTI run")->required();
  AddAnalysisFlags(*cmd, a, "repetition time, s (default: the file's)");
  cmd
    ->add_option_function<std::string>(
      "--noise-model",
      [&a](const std::string& name) {
        a.noiseModel = name == "off-task" ? ActivitySettings::NoiseModel::OffTaskNull
                                          : ActivitySettings::NoiseModel::Autocorrelation;
      },
      "how the p-values allow for the noise's autocorrelation: autocorrelation (estimated to lag 32 over a brain "
      "sample, with the least-squares variances under it) or, for block designs, off-task (the same statistic at "
      "1.5 and 2.5 x the task frequency; see Testing/Benchmarks/calibration)")
    ->check(CLI::IsMember({ "off-task", "autocorrelation" }))
    ->default_str("autocorrelation");
  cmd->add_flag("--whole-run", a.wholeRun, "the window is the whole run so far (growing; --window unused)");
  cmd->add_flag("--unrestricted", c->unrestricted, "CCA without the non-negative weight restriction");
  cmd->add_flag("--no-spatial-filters", c->noFilters, "CCA on the voxel alone (no 3x3 filters)");
  cmd
    ->add_option("--exact-from", c->exactFrom,
      "CCA: exact only where |rho| can reach this (as the live display, whose threshold is 0.9); "
      "elsewhere a cheap upper bound is below it and the map holds 0 (p = 1). 0: exact everywhere")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  cmd->add_option("--motion", c->motion, "motion.tsv: realign each volume to volume 0 first");
  cmd->add_option_function<double>(
    "--censor-fd",
    [c](double mm) {
      c->censorFdMm = mm;
      c->censor = true;
    },
    "leave volumes whose framewise displacement (Power's, from --motion) is above this (mm) out of the window "
    "and the map, as the session does");
  cmd->add_option("--out", c->out, "map NIfTI: signed rho (CCA) or t (GLM)")->required();
  cmd->add_option("--pvalue", c->pvalue, "p-value NIfTI");
  cmd->add_option("--every-volume", c->everyVolume, "folder: the map after each volume");
  cmd->add_option(
    "--fdr", c->q, "also report the Benjamini-Hochberg p threshold at this q (e.g. 0.05) and the voxels passing");
  cmd->add_option("--timings", c->timings, "JSON file: ms per update (new volume in, map out) for each volume");
  cmd->callback([c] { RunActivity(*c); });
}

} // namespace neuroglow::cli
