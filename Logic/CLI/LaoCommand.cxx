// neuroglow lao: the local ambient occlusion volumes of a T1 (AL) and, given an activity map,
// of its emission (AE), as the glow mapper uses them.
#include "Commands.h"

#include "AmbientOcclusionVolume.h"
#include "GridCoarsening.h"
#include "InputError.h"
#include "JsonText.h"
#include "LaoReference.h"
#include "NiftiIO.h"
#include "OpticalFields.h"
#include "ShearedRayLao.h"
#include "TransformFiles.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <vector>

namespace neuroglow::cli
{
namespace
{
struct LaoOptions
{
  std::string volume, tf = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json", out;
  std::string activity, update, emissionTf = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json", xfm, outAe;
  std::string method = "fast";
  double unitMm = 0.0;
  int sliceStep = 1, repeat = 0;
  bool aeFull = false;
  LaoSettings settings;
};

double SecondsSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The largest |a - b| over all voxels and components (same grid).
double LargestDifference(const Volume& a, const Volume& b)
{
  double worst = 0.0;
  for (std::size_t v = 0; v < a.Data().size(); ++v)
  {
    worst = std::max(worst, static_cast<double>(std::abs(a.Data()[v] - b.Data()[v])));
  }
  return worst;
}

/// CPU seconds of this process so far (all threads): on a shared machine the time an update
/// took on the processors, apart from the time it waited for them.
double ProcessSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

/// The update to the second map, then `repeat` more back and forth (ending on the second map
/// when `repeat` is even), each timed; what they swept goes to the report.
void RunUpdates(AmbientOcclusionVolume& lao, const Volume& first, const Volume& second, const Eigen::Matrix4d& xfm,
  const TransferFunction& etf, int repeat, nlohmann::json& report)
{
  std::vector<double> seconds, cpu;
  for (int n = 0; n <= repeat; ++n)
  {
    const double before = ProcessSeconds();
    lao.SetActivity(n % 2 == 0 ? second : first, xfm, etf);
    cpu.push_back(ProcessSeconds() - before);
    seconds.push_back(lao.LastEmissionUpdate().seconds);
    if (n == 0)
    {
      const auto& u = lao.LastEmissionUpdate();
      report["ae_update_s"] = u.seconds;
      report["ae_update_incremental"] = u.incremental;
      report["changed_box_voxels"] = u.changedVoxels;
      report["ae_update_clusters"] = u.clusters;
      report["ae_update_swept_voxels"] = u.sweptVoxels;
    }
  }
  report["ae_clusters"] = lao.EmittingClusterBoxes().size();
  report["ae_box_voxels"] = lao.AmbientEmissionBox().VoxelCount();
  report["ae_update_cpu_s"] = cpu.front();
  if (repeat > 0)
  {
    report["ae_update_repeats_s"] = seconds;
    report["ae_update_cpu_repeats_s"] = cpu;
    std::sort(seconds.begin(), seconds.end());
    std::sort(cpu.begin(), cpu.end());
    report["ae_update_median_s"] = seconds[seconds.size() / 2];
    report["ae_update_cpu_median_s"] = cpu[cpu.size() / 2];
  }
}
} // namespace

void AddLaoCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "lao", "Local ambient occlusion of a T1 (AL) and of an activity map's emission (AE), on the T1 grid");
  auto o = std::make_shared<LaoOptions>();
  cmd->add_option("--volume", o->volume, "T1 NIfTI")->required();
  cmd->add_option("--tf", o->tf, "T1 transfer function (ParaView preset JSON)")->capture_default_str();
  cmd->add_option("--unit-mm", o->unitMm, "opacity unit distance, mm (default: the preset's, else 1)");
  cmd->add_option("--rays", o->settings.rays, "ray directions K")->capture_default_str();
  cmd->add_option("--radius-mm", o->settings.radiusMm, "radius R, mm")->capture_default_str();
  cmd->add_option("--offset-mm", o->settings.offsetMm, "offset a, mm")->capture_default_str();
  cmd->add_option("--steps", o->settings.steps, "steps S from a to R (the reference's D = (R-a)/S)")
    ->capture_default_str();
  cmd
    ->add_option(
      "--sweep-step-mm", o->settings.sweepStepMm, "fast method: step along its rays, mm (0: one slice per step)")
    ->capture_default_str();
  cmd
    ->add_option("--emission-grid", o->settings.emissionGridFactor,
      "fast method: AE on a grid this many times coarser than the T1 (1-4), interpolated back")
    ->capture_default_str();
  cmd->add_option("--method", o->method, "fast or reference (brute force)")
    ->check(CLI::IsMember({ "fast", "reference" }))
    ->capture_default_str();
  cmd
    ->add_option(
      "--slice-step", o->sliceStep, "reference only: compute every Nth slice along k (the others are written as NaN)")
    ->capture_default_str();
  cmd->add_option("--out", o->out, "AL NIfTI (float32, T1 grid); without it AL is not computed (AE only)");
  cmd->add_option("--activity", o->activity, "activity map NIfTI (fMRI grid)");
  cmd->add_option("--emission-tf", o->emissionTf, "emission transfer function (preset JSON)")->capture_default_str();
  cmd->add_option("--xfm", o->xfm, "fMRI-to-T1 world matrix file (4 lines of 4 numbers; default identity)");
  cmd->add_option("--out-ae", o->outAe, "AE NIfTI (3 x float32 RGB, T1 grid)");
  cmd->add_option("--update-activity", o->update,
    "a second activity map: AE is updated to it incrementally (timed as ae_update_s) and written");
  cmd
    ->add_option("--repeat", o->repeat,
      "with --update-activity: that many more updates, back and forth between the two maps (timed as "
      "ae_update_repeats_s, median ae_update_median_s); the last map shown is written")
    ->check(CLI::Range(0, 1000))
    ->capture_default_str();
  cmd->add_flag("--ae-full", o->aeFull,
    "fast method: also recompute AE sweeping the whole grid (timed as ae_full_s; its largest difference from the "
    "incremental AE on the emission grid: ae_incremental_vs_full_max) and write that");
  cmd->callback([o]() {
    if (o->activity.empty() != o->outAe.empty())
    {
      throw InputError("lao: --activity and --out-ae go together");
    }
    if (o->out.empty() && o->outAe.empty())
    {
      throw InputError("lao: nothing to write: give --out (AL) or --activity with --out-ae (AE)");
    }
    if (!o->update.empty() && o->activity.empty())
    {
      throw InputError("lao: --update-activity needs --activity");
    }
    if (o->repeat > 0 && o->update.empty())
    {
      throw InputError("lao: --repeat needs --update-activity");
    }
    o->settings.Validate();
    const bool reference = o->method == "reference";
    if (!reference && o->sliceStep != 1)
    {
      throw InputError("lao: --slice-step is for --method reference");
    }
    auto start = std::chrono::steady_clock::now();
    const Volume t1 = ReadNiftiVolume(o->volume);
    const TransferFunction tf = TransferFunction::ReadPreset(o->tf);
    const double readS = SecondsSince(start);
    nlohmann::json report = { { "method", o->method }, { "rays", o->settings.rays },
      { "radius_mm", o->settings.radiusMm }, { "offset_mm", o->settings.offsetMm }, { "steps", o->settings.steps },
      { "sweep_step_mm", o->settings.sweepStepMm }, { "emission_grid", o->settings.emissionGridFactor },
      { "read_s", readS } };

    const RayDirections rays = FibonacciDirections(o->settings.rays);
    int lastPercent = -1;
    auto progress = [&](double f) {
      const int percent = static_cast<int>(f * 100.0);
      if (percent / 10 != lastPercent / 10)
      {
        std::cerr << "lao: AL " << percent << "%\n";
        lastPercent = percent;
      }
    };
    // Optional activity: the map(s), their emission TF and the fMRI->T1 matrix.
    Volume activity, update;
    TransferFunction etf;
    Eigen::Matrix4d xfm = Eigen::Matrix4d::Identity();
    if (!o->activity.empty())
    {
      activity = ReadNiftiVolume(o->activity);
      if (!o->update.empty())
      {
        update = ReadNiftiVolume(o->update);
      }
      etf = TransferFunction::ReadPreset(o->emissionTf);
      if (!o->xfm.empty())
      {
        xfm = ReadMatrixFile(o->xfm);
      }
    }
    if (reference)
    {
      start = std::chrono::steady_clock::now();
      const Volume tau = ExtinctionField(t1, tf, o->unitMm);
      report["extinction_s"] = SecondsSince(start);
      if (!o->out.empty())
      {
        start = std::chrono::steady_clock::now();
        const Volume light = AmbientLightReference(tau, o->settings, rays, o->sliceStep);
        report["al_s"] = SecondsSince(start); // computing only, as for the fast path
        WriteNifti(o->out, light);
      }
      if (!o->activity.empty())
      {
        const Volume emission = ComputeEmission(update.Empty() ? activity : update, etf, xfm, t1.GetGeometry());
        start = std::chrono::steady_clock::now();
        const Volume glow = AmbientEmissionReference(tau, emission, o->settings, rays, o->sliceStep);
        report["ae_s"] = SecondsSince(start);
        WriteNifti(o->outAe, glow);
      }
      std::cout << ToJsonText(report) << "\n";
      return;
    }
    // The fast path is the one the renderer uses: AmbientOcclusionVolume.
    AmbientOcclusionVolume lao(o->settings);
    lao.SetProgress(progress);
    start = std::chrono::steady_clock::now();
    lao.SetAnatomy(t1);
    lao.SetTransferFunction(tf, o->unitMm);
    report["setup_s"] = SecondsSince(start); // the anatomy, its extinction and the AE buffers
    if (!o->out.empty())
    {
      start = std::chrono::steady_clock::now();
      const Volume& light = lao.AmbientLight();
      report["al_s"] = SecondsSince(start);
      WriteNifti(o->out, light);
    }
    if (!o->activity.empty())
    {
      lao.SetActivity(activity, xfm, etf);
      report["ae_s"] = lao.LastEmissionUpdate().seconds;
      report["emitting_box_voxels"] = lao.LastEmissionUpdate().changedVoxels;
      if (!update.Empty())
      {
        RunUpdates(lao, activity, update, xfm, etf, o->repeat, report);
      }
      if (o->aeFull)
      {
        start = std::chrono::steady_clock::now();
        Volume full = AmbientEmissionFast(lao.EmissionExtinction(), lao.Emission(), o->settings, lao.Directions());
        report["ae_full_s"] = SecondsSince(start);
        // The incremental AE (emission grid) against this recomputation, before either is
        // interpolated to the T1 grid.
        report["ae_incremental_vs_full_max"] = LargestDifference(lao.EmissionGridAmbientEmission(), full);
        if (o->settings.emissionGridFactor > 1)
        {
          Volume fine(t1.GetGeometry(), 3);
          InterpolateToFiner(full, o->settings.emissionGridFactor, IndexBox::Whole(t1.GetGeometry().dims), fine);
          full = std::move(fine);
        }
        WriteNifti(o->outAe, full);
      }
      else
      {
        start = std::chrono::steady_clock::now();
        const Volume& glow = lao.AmbientEmission(); // on the T1 grid: interpolated here if coarser
        report["ae_to_t1_s"] = SecondsSince(start);
        WriteNifti(o->outAe, glow);
      }
    }
    std::cout << ToJsonText(report) << "\n";
  });
}

} // namespace neuroglow::cli
