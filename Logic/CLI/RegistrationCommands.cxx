// neuroglow motion-correct and neuroglow coregister: the registration library on files.
#include "Commands.h"

#include "AnatomyReader.h"
#include "Coregistration.h"
#include "InputError.h"
#include "JsonText.h"
#include "MotionCorrector.h"
#include "MotionMeasures.h"
#include "NiftiIO.h"
#include "Percentile.h"
#include "TransformFiles.h"
#include "TransformVolume.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace neuroglow::cli
{
namespace
{
// What `neuroglow motion-correct` was asked for; the defaults are the command's.
struct MotionOptions
{
  // The 4D run, the output folder, the interpolation of corrected.nii.gz (linear or sinc), the
  // metric (ms: mean squares, cc: correlation) and the method (fast or itk).
  std::string run, out, interpolation = "linear", metric = "ms", method = "fast";
  // The volume every other is registered to.
  int reference = 0;
  bool writeCorrected = false, quiet = false;
  MotionCorrectionSettings settings;
};

// What `neuroglow coregister` was asked for: the EPI (FILE or FILE,INDEX), the T1, the matrix
// file to write and the start (header, geometry or moments).
struct CoregisterOptions
{
  std::string moving, fixed, out, start = "header";
  CoregistrationSettings settings;
};

nlohmann::json MatrixJson(const Eigen::Matrix4d& m)
{
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
  {
    rows.push_back({ m(r, 0), m(r, 1), m(r, 2), m(r, 3) });
  }
  return rows;
}

// "EPI.nii.gz,7" -> ("EPI.nii.gz", 7); no suffix -> volume 0.
std::pair<std::string, int> FileAndIndex(const std::string& spec)
{
  const auto comma = spec.rfind(',');
  if (comma == std::string::npos || comma + 1 == spec.size())
  {
    return { spec, 0 };
  }
  const std::string suffix = spec.substr(comma + 1);
  if (!std::all_of(suffix.begin(), suffix.end(), [](unsigned char c) { return std::isdigit(c); }) || suffix.size() > 6)
  {
    throw InputError("--moving '" + spec + "': expected FILE or FILE,INDEX with a volume number");
  }
  return { spec.substr(0, comma), std::stoi(suffix) };
}

// Throws unless the run has two volumes or more and the reference is one of them.
void CheckRun(const VolumeSeries& run, const MotionOptions& o)
{
  const int n = static_cast<int>(run.volumes.size());
  if (n < 2)
  {
    throw InputError(o.run + ": has one volume; motion correction needs a 4D run");
  }
  if (o.reference < 0 || o.reference >= n)
  {
    throw InputError(
      "--reference " + std::to_string(o.reference) + ": the run has volumes 0.." + std::to_string(n - 1));
  }
}

MotionCorrectionSettings SettingsOf(const MotionOptions& o)
{
  MotionCorrectionSettings s = o.settings;
  s.correlation = o.metric == "cc";
  s.method = ParseMotionMethod(o.method);
  return s;
}

// Every volume registered in order; the flagged ones (apart from not converging) said on stderr.
void CorrectEveryVolume(MotionCorrector& corrector, const VolumeSeries& run)
{
  for (std::size_t t = 0; t < run.volumes.size(); ++t)
  {
    const MotionEstimate& e = corrector.Correct(run.volumes[t]);
    if (e.flags != MotionOk && e.flags != MotionNotConverged)
    {
      std::cerr << "neuroglow: volume " << t << " flagged " << MotionFlagNames(e.flags) << ": " << e.note << "\n";
    }
  }
}

void WriteQualityTsv(const std::filesystem::path& path, const std::vector<MotionEstimate>& estimates)
{
  std::ofstream q(path);
  q << "volume\tfd_mm\tmetric\titerations\tms\tflags\n";
  for (std::size_t t = 0; t < estimates.size(); ++t)
  {
    const MotionEstimate& e = estimates[t];
    q << t << "\t" << e.fdMm << "\t" << e.metric << "\t" << e.iterations << "\t" << e.ms << "\t"
      << MotionFlagNames(e.flags) << "\n";
  }
  if (!q.flush())
  {
    throw InputError(path.string() + ": write failed");
  }
}

// motion.tsv, motion.par, fd.tsv and quality.tsv in `dir`; their paths.
nlohmann::json WriteMotionFiles(const std::filesystem::path& dir, const std::vector<MotionEstimate>& estimates)
{
  std::vector<Eigen::Matrix4d> motion;
  std::vector<RigidParameters> parameters;
  std::vector<double> fd;
  for (const MotionEstimate& e : estimates)
  {
    motion.push_back(e.motion);
    parameters.push_back(e.parameters);
    fd.push_back(e.fdMm);
  }
  WriteMotionTsv((dir / "motion.tsv").string(), motion);
  WriteParFile((dir / "motion.par").string(), parameters);
  WriteColumnTsv((dir / "fd.tsv").string(), "fd_mm", fd);
  WriteQualityTsv(dir / "quality.tsv", estimates);
  return { (dir / "motion.tsv").string(), (dir / "motion.par").string(), (dir / "fd.tsv").string(),
    (dir / "quality.tsv").string() };
}

// The run realigned to the reference: corrected.nii.gz in `dir`; its path.
std::string WriteCorrectedRun(const std::filesystem::path& dir, const VolumeSeries& run,
  const std::vector<MotionEstimate>& estimates, Interpolation interpolation)
{
  VolumeSeries corrected;
  corrected.geometry = run.geometry;
  corrected.trSeconds = run.trSeconds;
  for (std::size_t t = 0; t < run.volumes.size(); ++t)
  {
    corrected.volumes.push_back(Realign(run.volumes[t], estimates[t].motion, interpolation));
  }
  WriteNifti((dir / "corrected.nii.gz").string(), corrected);
  return (dir / "corrected.nii.gz").string();
}

nlohmann::json MotionReport(const MotionOptions& o, const MotionCorrector& corrector, const nlohmann::json& outputs)
{
  const auto& estimates = corrector.Estimates();
  std::vector<double> fd, ms;
  nlohmann::json flagged = nlohmann::json::array();
  for (std::size_t t = 0; t < estimates.size(); ++t)
  {
    const MotionEstimate& e = estimates[t];
    fd.push_back(e.fdMm);
    ms.push_back(e.ms);
    if (e.flags != MotionOk)
    {
      flagged.push_back({ { "volume", t }, { "flags", MotionFlagNames(e.flags) }, { "note", e.note } });
    }
  }
  return { { "volumes", estimates.size() }, { "reference", o.reference },
    { "centre_mm", { corrector.Centre().x(), corrector.Centre().y(), corrector.Centre().z() } },
    { "mask_voxels", corrector.Mask().count }, { "method", o.method }, { "points_per_level", corrector.PointCounts() },
    { "ms_per_volume",
      { { "median", Percentile(ms, 0.5) }, { "p95", Percentile(ms, 0.95) }, { "max", Percentile(ms, 1.0) } } },
    { "max_fd_mm", Percentile(fd, 1.0) }, { "flagged", flagged }, { "outputs", outputs }, { "ms", ms } };
}

void RunMotionCorrection(const MotionOptions& o)
{
  NiftiFile file = ReadNifti(o.run);
  const VolumeSeries& run = file.series;
  CheckRun(run, o);
  const Interpolation interpolation = ParseInterpolation(o.interpolation);
  const MotionCorrectionSettings s = SettingsOf(o);
  std::filesystem::create_directories(o.out);

  MotionCorrector corrector(run.volumes[o.reference], s);
  CorrectEveryVolume(corrector, run);
  const std::filesystem::path dir(o.out);
  nlohmann::json outputs = WriteMotionFiles(dir, corrector.Estimates());
  if (o.writeCorrected)
  {
    outputs.push_back(WriteCorrectedRun(dir, run, corrector.Estimates(), interpolation));
  }
  std::cout << ToJsonText(MotionReport(o, corrector, outputs), 2) << "\n";
}

void RunCoregistration(const CoregisterOptions& o)
{
  const auto [movingPath, index] = FileAndIndex(o.moving);
  NiftiFile epiFile = ReadNifti(movingPath);
  const int n = static_cast<int>(epiFile.series.volumes.size());
  if (index >= n)
  {
    throw InputError(movingPath + ": has volumes 0.." + std::to_string(n - 1) + ", not " + std::to_string(index));
  }
  const Volume t1 = ReadAnatomy(o.fixed);
  CoregistrationSettings s = o.settings;
  s.start = ParseCoregistrationStart(o.start);
  const CoregistrationResult r = Coregister(epiFile.series.volumes[index], t1, s);
  WriteMatrixFile(o.out, r.fmriToT1);
  const nlohmann::json report = { { "matrix", MatrixJson(r.fmriToT1) }, { "metric", r.metric },
    { "iterations", r.iterations }, { "converged", r.converged }, { "stop", r.stopReason }, { "ms", r.ms },
    { "out", o.out } };
  std::cout << ToJsonText(report, 2) << "\n";
}
} // namespace

void AddMotionCorrectCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "motion-correct", "Register every volume of a run rigidly to a reference volume (as the live pipeline does)");
  auto o = std::make_shared<MotionOptions>();
  MotionCorrectionSettings& s = o->settings;
  cmd->add_option("RUN", o->run, "4D NIfTI run")->required();
  cmd->add_option("--out", o->out, "output folder: motion.tsv, motion.par, fd.tsv, quality.tsv")->required();
  cmd->add_option("--reference", o->reference, "reference volume")->capture_default_str();
  cmd->add_flag("--write-corrected", o->writeCorrected, "also write corrected.nii.gz (the realigned run)");
  cmd->add_option("--interpolation", o->interpolation, "for corrected.nii.gz: linear or sinc")->capture_default_str();
  cmd->add_option("--metric", o->metric, "ms (mean squares) or cc (correlation)")
    ->check(CLI::IsMember({ "ms", "cc" }))
    ->capture_default_str();
  cmd
    ->add_option("--method", o->method,
      "fast (Gauss-Newton on a fixed set of sample points) or itk (ITK v4, the slower reference)")
    ->check(CLI::IsMember({ "fast", "itk" }))
    ->capture_default_str();
  cmd->add_option("--levels", s.levels, "pyramid levels (1-4)")->capture_default_str();
  cmd->add_option("--iterations", s.iterations, "optimizer iterations per level, at most")->capture_default_str();
  cmd->add_option("--points", s.points, "fast: sample points per level, chosen once per run (>= 64)")
    ->capture_default_str();
  cmd
    ->add_option("--smoothing", s.smoothingVoxels,
      "fast: Gaussian sigma applied to both volumes at the finest level, voxels (0: none)")
    ->capture_default_str();
  cmd->add_option("--sampling", s.samplingFraction, "itk: fraction of the mask's voxels sampled (0-1]")
    ->capture_default_str();
  cmd->add_option("--max-step", s.maxStepMm, "itk: first optimizer step, mm")->capture_default_str();
  cmd->add_option("--min-step", s.minStepMm, "converged below this step (RMS over the tissue), mm")
    ->capture_default_str();
  cmd->add_option("--fd-threshold", s.fdThresholdMm, "flag volumes whose FD exceeds this, mm")->capture_default_str();
  cmd->callback([o] { RunMotionCorrection(*o); });
}

void AddCoregisterCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "coregister", "Mutual-information registration of an fMRI volume to the T1: writes the fMRI->T1 world matrix");
  auto o = std::make_shared<CoregisterOptions>();
  CoregistrationSettings& s = o->settings;
  cmd->add_option("--moving", o->moving, "EPI NIfTI, optionally FILE,INDEX for a volume of a 4D run")->required();
  cmd->add_option("--fixed", o->fixed, "the subject's T1: NIfTI, or a DICOM series folder")->required();
  cmd->add_option("--out", o->out, "matrix file: 4 lines of 4 numbers (fMRI world -> T1 world, RAS mm)")->required();
  cmd->add_flag("--affine", s.affine, "12-parameter affine instead of rigid");
  cmd->add_option("--levels", s.levels, "pyramid levels (1-5)")->capture_default_str();
  cmd->add_option("--iterations", s.iterations, "optimizer iterations per level, at most")->capture_default_str();
  cmd->add_option("--sampling", s.samplingFraction, "fraction of the EPI mask's voxels sampled (0-1]")
    ->capture_default_str();
  cmd->add_option("--bins", s.histogramBins, "histogram bins of the MI metric")->capture_default_str();
  cmd->add_option("--t1-mm", s.t1WorkingMm, "T1 resampled to this spacing first, mm")->capture_default_str();
  cmd->add_option("--init", o->start, "start: header (as the files are), geometry or moments")->capture_default_str();
  cmd->add_option("--seed", s.seed, "random sampling seed")->capture_default_str();
  cmd->callback([o] { RunCoregistration(*o); });
}

} // namespace neuroglow::cli
