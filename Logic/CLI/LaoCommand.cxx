// neuroglow lao: the local ambient occlusion volumes of a T1 (AL) and, given an activity map,
// of its emission (AE), as the glow mapper uses them.
#include "Commands.h"

#include "AmbientOcclusionVolume.h"
#include "AnatomyReader.h"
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
// What `neuroglow lao` was asked for; the defaults are the command's.
struct LaoOptions
{
  // The T1 and its transfer function (ParaView preset JSON); AL is written to `out` if given.
  std::string volume, tf = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json", out;
  // Optional activity map (fMRI grid), a second one to update AE to, the emission transfer
  // function, the fMRI->T1 world matrix file (empty: identity) and where AE goes.
  std::string activity, update, emissionTf = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json", xfm, outAe;
  // fast (AmbientOcclusionVolume, as the renderer) or reference (brute force).
  std::string method = "fast";
  // Opacity unit distance, mm (0: the preset's, else 1).
  double unitMm = 0.0;
  // Reference: every Nth slice along k; updates back and forth after the first.
  int sliceStep = 1, repeat = 0;
  // Fast: also recompute AE over the whole grid.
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

// The options that parse but do not make sense together, in the order they are told.
void CheckOptions(const LaoOptions& o)
{
  if (o.activity.empty() != o.outAe.empty())
  {
    throw InputError("lao: --activity and --out-ae go together");
  }
  if (o.out.empty() && o.outAe.empty())
  {
    throw InputError("lao: nothing to write: give --out (AL) or --activity with --out-ae (AE)");
  }
  if (!o.update.empty() && o.activity.empty())
  {
    throw InputError("lao: --update-activity needs --activity");
  }
  if (o.repeat > 0 && o.update.empty())
  {
    throw InputError("lao: --repeat needs --update-activity");
  }
  o.settings.Validate();
  if (o.method != "reference" && o.sliceStep != 1)
  {
    throw InputError("lao: --slice-step is for --method reference");
  }
}

// The report as it starts: the settings and the seconds reading the T1 and its transfer function took.
nlohmann::json StartReport(const LaoOptions& o, double readS)
{
  const LaoSettings& s = o.settings;
  return { { "method", o.method }, { "rays", s.rays }, { "radius_mm", s.radiusMm }, { "offset_mm", s.offsetMm },
    { "steps", s.steps }, { "sweep_step_mm", s.sweepStepMm }, { "emission_grid", s.emissionGridFactor },
    { "read_s", readS } };
}

// AL's progress on stderr, every 10 %.
LaoProgress AmbientLightProgress()
{
  return [lastPercent = -1](double f) mutable {
    const int percent = static_cast<int>(f * 100.0);
    if (percent / 10 != lastPercent / 10)
    {
      std::cerr << "lao: AL " << percent << "%\n";
      lastPercent = percent;
    }
  };
}

// The optional activity: the map, the one to update to, their emission TF and the fMRI->T1 matrix.
struct ActivityInput
{
  Volume activity, update; // empty when not given
  TransferFunction etf;
  Eigen::Matrix4d xfm = Eigen::Matrix4d::Identity();
};

ActivityInput ReadActivityInput(const LaoOptions& o)
{
  ActivityInput in;
  if (o.activity.empty())
  {
    return in;
  }
  in.activity = ReadNiftiVolume(o.activity);
  if (!o.update.empty())
  {
    in.update = ReadNiftiVolume(o.update);
  }
  in.etf = TransferFunction::ReadPreset(o.emissionTf);
  if (!o.xfm.empty())
  {
    in.xfm = ReadMatrixFile(o.xfm);
  }
  return in;
}

// The brute-force path: AL and AE of the last map given, each timed computing only.
void RunReferenceLao(
  const LaoOptions& o, const Volume& t1, const TransferFunction& tf, const ActivityInput& in, nlohmann::json& report)
{
  const RayDirections rays = FibonacciDirections(o.settings.rays);
  auto start = std::chrono::steady_clock::now();
  const Volume tau = ExtinctionField(t1, tf, o.unitMm);
  report["extinction_s"] = SecondsSince(start);
  if (!o.out.empty())
  {
    start = std::chrono::steady_clock::now();
    const Volume light = AmbientLightReference(tau, o.settings, rays, o.sliceStep);
    report["al_s"] = SecondsSince(start); // computing only, as for the fast path
    WriteNifti(o.out, light);
  }
  if (!o.activity.empty())
  {
    const Volume emission =
      ComputeEmission(in.update.Empty() ? in.activity : in.update, in.etf, in.xfm, t1.GetGeometry());
    start = std::chrono::steady_clock::now();
    const Volume glow = AmbientEmissionReference(tau, emission, o.settings, rays, o.sliceStep);
    report["ae_s"] = SecondsSince(start);
    WriteNifti(o.outAe, glow);
  }
}

// AE recomputed sweeping the whole emission grid, compared with the incremental one (both on
// the emission grid, before either is interpolated to the T1 grid) and written on the T1 grid.
void WriteFullAmbientEmission(
  AmbientOcclusionVolume& lao, const Volume& t1, const LaoOptions& o, nlohmann::json& report)
{
  const auto start = std::chrono::steady_clock::now();
  Volume full = AmbientEmissionFast(lao.EmissionExtinction(), lao.Emission(), o.settings, lao.Directions());
  report["ae_full_s"] = SecondsSince(start);
  report["ae_incremental_vs_full_max"] = LargestDifference(lao.EmissionGridAmbientEmission(), full);
  if (o.settings.emissionGridFactor > 1)
  {
    Volume fine(t1.GetGeometry(), 3);
    InterpolateToFiner(full, o.settings.emissionGridFactor, IndexBox::Whole(t1.GetGeometry().dims), fine);
    full = std::move(fine);
  }
  WriteNifti(o.outAe, full);
}

// The glow's AE: the first map, then any updates, written as computed or recomputed in full.
void RunFastAmbientEmission(
  AmbientOcclusionVolume& lao, const Volume& t1, const LaoOptions& o, const ActivityInput& in, nlohmann::json& report)
{
  lao.SetActivity(in.activity, in.xfm, in.etf);
  report["ae_s"] = lao.LastEmissionUpdate().seconds;
  report["emitting_box_voxels"] = lao.LastEmissionUpdate().changedVoxels;
  if (!in.update.Empty())
  {
    RunUpdates(lao, in.activity, in.update, in.xfm, in.etf, o.repeat, report);
  }
  if (o.aeFull)
  {
    WriteFullAmbientEmission(lao, t1, o, report);
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  const Volume& glow = lao.AmbientEmission(); // on the T1 grid: interpolated here if coarser
  report["ae_to_t1_s"] = SecondsSince(start);
  WriteNifti(o.outAe, glow);
}

// The fast path is the one the renderer uses: AmbientOcclusionVolume.
void RunFastLao(
  const LaoOptions& o, const Volume& t1, const TransferFunction& tf, const ActivityInput& in, nlohmann::json& report)
{
  AmbientOcclusionVolume lao(o.settings);
  lao.SetProgress(AmbientLightProgress());
  auto start = std::chrono::steady_clock::now();
  lao.SetAnatomy(t1);
  lao.SetTransferFunction(tf, o.unitMm);
  report["setup_s"] = SecondsSince(start); // the anatomy, its extinction and the AE buffers
  if (!o.out.empty())
  {
    start = std::chrono::steady_clock::now();
    const Volume& light = lao.AmbientLight();
    report["al_s"] = SecondsSince(start);
    WriteNifti(o.out, light);
  }
  if (!o.activity.empty())
  {
    RunFastAmbientEmission(lao, t1, o, in, report);
  }
}

void RunLao(const LaoOptions& o)
{
  CheckOptions(o);
  const auto start = std::chrono::steady_clock::now();
  const Volume t1 = ReadAnatomy(o.volume);
  const TransferFunction tf = TransferFunction::ReadPreset(o.tf);
  nlohmann::json report = StartReport(o, SecondsSince(start));
  const ActivityInput activity = ReadActivityInput(o);
  if (o.method == "reference")
  {
    RunReferenceLao(o, t1, tf, activity, report);
  }
  else
  {
    RunFastLao(o, t1, tf, activity, report);
  }
  std::cout << ToJsonText(report) << "\n";
}
} // namespace

void AddLaoCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "lao", "Local ambient occlusion of a T1 (AL) and of an activity map's emission (AE), on the T1 grid");
  auto o = std::make_shared<LaoOptions>();
  cmd->add_option("--volume", o->volume, "the subject's T1: NIfTI, or a DICOM series folder")->required();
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
  cmd->callback([o] { RunLao(*o); });
}

} // namespace neuroglow::cli
