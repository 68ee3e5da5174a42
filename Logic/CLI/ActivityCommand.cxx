// neuroglow activity: the sliding-window CCA (or GLM) map of a run, as the live display
// would compute it volume by volume.
#include "Commands.h"

#include "DesignFiles.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "Resample.h"
#include "Significance.h"
#include "SlidingWindowActivity.h"
#include "TransformFiles.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace neuroglow::cli
{
namespace
{
struct ActivityOptions
{
  std::string run, out, pvalue, everyVolume, motion, timings, events, contrast;
  std::string method = "cca", noiseModel = "ar1";
  double periodS = 0.0, trS = 0.0, windowS = 80.0, q = 0.0, exactFrom = 0.0;
  bool restFirst = false, unrestricted = false, noFilters = false, derivatives = false, wholeRun = false;
};

// The analysis the options ask for; `fileTrS` is the run's own TR (0: unknown).
ActivitySettings SettingsFrom(const ActivityOptions& o, double fileTrS)
{
  ActivitySettings s;
  s.method = o.method == "glm" ? ActivityMethod::Glm : ActivityMethod::Cca;
  s.trS = o.trS > 0.0 ? o.trS : fileTrS;
  if (!(s.trS > 0.0))
  {
    throw InputError(o.run + ": has no TR in its header; give --tr");
  }
  if ((o.periodS > 0.0) == !o.events.empty())
  {
    throw InputError("activity: give the design as --period (blocks) or --events (a file), one of them");
  }
  if (!o.wholeRun && !(o.windowS > 0.0))
  {
    throw InputError("activity: --window must be positive seconds");
  }
  s.windowS = o.windowS;
  s.wholeRun = o.wholeRun;
  s.design =
    o.events.empty() ? TaskDesign::Periodic({ o.periodS, 0.5 * o.periodS, !o.restFirst }) : ReadDesign(o.events, s.trS);
  s.contrast = s.design.Contrast(o.contrast);
  s.temporalDerivatives = o.derivatives;
  s.noiseModel =
    o.noiseModel == "off-task" ? ActivitySettings::NoiseModel::OffTaskNull : ActivitySettings::NoiseModel::Ar1;
  s.restricted = !o.unrestricted;
  s.spatialFilters = !o.noFilters;
  return s;
}
} // namespace

void AddActivityCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "activity", "Task-locked activity map of a run: sliding-window restricted CCA (or GLM), updated per volume");
  auto o = std::make_shared<ActivityOptions>();
  cmd->add_option("RUN", o->run, "4D NIfTI run")->required();
  cmd->add_option("--period", o->periodS, "task + rest period, s: blocks of half each (or --events)");
  cmd->add_option("--events", o->events, "task design: BIDS events.tsv or BrainVoyager .prt (or --period)");
  cmd->add_option("--contrast", o->contrast, "conditions weighed, e.g. finger-foot (default: every condition +1)");
  cmd->add_flag("--derivatives", o->derivatives, "also each condition's temporal derivative (absorbs HRF delays)");
  cmd
    ->add_option("--noise-model", o->noiseModel,
      "p-values' effective samples (block designs): ar1 (the noise's AR(1)) or off-task (the same statistic "
      "at 1.5 and 2.5 x the task frequency, over a brain sample; see Testing/Benchmarks/calibration)")
    ->check(CLI::IsMember({ "off-task", "ar1" }))
    ->capture_default_str();
  cmd->add_flag("--whole-run", o->wholeRun, "the window is the whole run so far (growing; --window unused)");
  cmd->add_option("--tr", o->trS, "repetition time, s (default: the file's)");
  cmd->add_option("--window", o->windowS, "window, s")->capture_default_str();
  cmd->add_option("--method", o->method, "cca or glm")->check(CLI::IsMember({ "cca", "glm" }))->capture_default_str();
  cmd->add_flag("--rest-first", o->restFirst, "the run starts with a rest block");
  cmd->add_flag("--unrestricted", o->unrestricted, "CCA without the non-negative weight restriction");
  cmd->add_flag("--no-spatial-filters", o->noFilters, "CCA on the voxel alone (no 3x3 filters)");
  cmd
    ->add_option("--exact-from", o->exactFrom,
      "CCA: exact only where |rho| can reach this (as the live display, whose threshold is 0.9); "
      "elsewhere a cheap upper bound is below it and the map holds 0 (p = 1). 0: exact everywhere")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  cmd->add_option("--motion", o->motion, "motion.tsv: realign each volume to volume 0 first");
  cmd->add_option("--out", o->out, "map NIfTI: signed rho (CCA) or t (GLM)")->required();
  cmd->add_option("--pvalue", o->pvalue, "p-value NIfTI");
  cmd->add_option("--every-volume", o->everyVolume, "folder: the map after each volume");
  cmd->add_option(
    "--fdr", o->q, "also report the Benjamini-Hochberg p threshold at this q (e.g. 0.05) and the voxels passing");
  cmd->add_option("--timings", o->timings, "JSON file: ms per update (new volume in, map out) for each volume");
  cmd->callback([o]() {
    NiftiFile file = ReadNifti(o->run);
    VolumeSeries& run = file.series;
    if (run.volumes.size() < 2)
    {
      throw InputError(o->run + ": has one volume; a 4D run is needed");
    }
    const ActivitySettings s = SettingsFrom(*o, run.trSeconds);
    std::vector<Eigen::Matrix4d> motion;
    if (!o->motion.empty())
    {
      motion = ReadMotionTsv(o->motion);
      if (motion.size() != run.volumes.size())
      {
        throw InputError(o->motion + ": has " + std::to_string(motion.size()) + " rows for " +
          std::to_string(run.volumes.size()) + " volumes");
      }
    }
    if (!o->everyVolume.empty())
    {
      std::error_code error;
      std::filesystem::create_directories(o->everyVolume, error);
      if (error)
      {
        throw InputError(o->everyVolume + ": cannot create (" + error.message() + ")");
      }
    }

    SlidingWindowActivity activity(run.geometry, s);
    std::vector<double> ms;
    ActivityMap map;
    for (std::size_t a = 0; a < run.volumes.size(); ++a)
    {
      const Volume volume =
        motion.empty() ? std::move(run.volumes[a]) : ResampleToGrid(run.volumes[a], run.geometry, motion[a]);
      const auto start = std::chrono::steady_clock::now();
      activity.AddVolume(volume, a * s.trS);
      // p-values only where they are written: the final map.
      const bool last = a + 1 == run.volumes.size();
      map = activity.Compute(MapRequest{ last && (!o->pvalue.empty() || o->q > 0.0), o->exactFrom });
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      if (!o->everyVolume.empty())
      {
        char name[64];
        std::snprintf(name, sizeof(name), "map_%04zu.nii.gz", a);
        WriteNifti((std::filesystem::path(o->everyVolume) / name).string(), map.value);
      }
    }
    WriteNifti(o->out, map.value);
    if (!o->pvalue.empty())
    {
      WriteNifti(o->pvalue, map.pvalue);
    }
    // Update cost once the window is full (the steady state of a live run).
    std::vector<double> steady(ms.begin() + std::min<std::size_t>(ms.size() - 1, activity.WindowVolumes()), ms.end());
    std::sort(steady.begin(), steady.end());
    const double median = steady[steady.size() / 2], worst = steady.back();
    if (!o->timings.empty())
    {
      std::ofstream out(o->timings);
      out << nlohmann::json({ { "ms_per_update", ms }, { "window_volumes", activity.WindowVolumes() },
                              { "median_ms_full_window", median }, { "max_ms_full_window", worst } })
               .dump()
          << "\n";
      if (!out)
      {
        throw InputError(o->timings + ": cannot write");
      }
    }
    if (o->q > 0.0)
    {
      std::vector<double> tested;
      for (std::size_t v = 0; v < map.pvalue.Data().size(); ++v)
      {
        if (activity.Mask()[v])
        {
          tested.push_back(map.pvalue.Data()[v]);
        }
      }
      const double threshold = FdrThreshold(tested, o->q);
      const auto passing =
        std::count_if(tested.begin(), tested.end(), [&](double p) { return p <= threshold && threshold > 0.0; });
      std::cout << "activity: FDR q = " << o->q << ": p <= " << threshold << ", " << passing << " of " << tested.size()
                << " brain voxels\n";
    }
    std::cout << "activity: " << run.volumes.size() << " volumes, window " << activity.WindowVolumes()
              << " volumes, Neff " << map.effectiveSamples << " (noise AR1 " << map.noiseAr1 << "), update " << median
              << " ms median, " << worst << " ms max";
    if (o->exactFrom > 0.0 && s.method == ActivityMethod::Cca)
    {
      std::cout << "; exact from " << o->exactFrom << ": " << map.boundedVoxels << " of "
                << std::count(activity.Mask().begin(), activity.Mask().end(), 1) << " brain voxels bounded";
    }
    std::cout << "\n";
  });
}

} // namespace neuroglow::cli
