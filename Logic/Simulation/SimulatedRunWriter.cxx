#include "SimulatedRunWriter.h"

#include "InputError.h"
#include "NiftiIO.h"
#include "TransformFiles.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

namespace neuroglow
{
namespace
{
std::ofstream Open(const std::filesystem::path& path)
{
  std::ofstream out(path);
  if (!out)
  {
    throw InputError(path.string() + ": cannot open for writing");
  }
  return out;
}
} // namespace

void CreateRunFolder(const std::string& directory)
{
  std::error_code error;
  std::filesystem::create_directories(std::filesystem::path(directory) / "truth", error);
  if (error)
  {
    throw InputError(directory + ": cannot create output folder (" + error.message() + ")");
  }
}

void WriteSimulatedRun(const std::string& directory, const SimulatedRun& run, const SimulationSettings& s)
{
  namespace fs = std::filesystem;
  const fs::path dir(directory);
  const fs::path truth = dir / "truth";
  CreateRunFolder(directory);

  WriteNifti((dir / "run.nii.gz").string(), run.run);
  WriteNifti((truth / "activation.nii.gz").string(), run.activation);
  WriteMotionTsv((truth / "motion.tsv").string(), run.motion);
  WriteMatrixFile((truth / "fmri_to_t1.txt").string(), run.fmriToT1);

  nlohmann::json sidecar;
  sidecar["RepetitionTime"] = s.trS;
  const BlockParadigm* blocks = s.design.Paradigm();
  sidecar["TaskName"] = blocks ? "blocks" : "events";
  sidecar["TaskDescription"] = blocks ? "block paradigm simulated by neuroglow simulate"
                                      : "task design (events.tsv) simulated by neuroglow simulate";
  nlohmann::json& sim = sidecar["NeuroGlowSimulation"];
  sim["Acquisitions"] = s.volumes;
  if (blocks)
  {
    sim["PeriodSeconds"] = blocks->periodS;
    sim["TaskSeconds"] = blocks->taskS;
    sim["TaskFirst"] = blocks->taskFirst;
  }
  sim["CNR"] = s.cnr;
  sim["SNR"] = s.snr;
  sim["NoiseSigma"] = run.noiseSigma;
  sim["MeanBrainSignal"] = run.meanBrainSignal;
  sim["MotionMm"] = s.motionMm;
  sim["MotionDeg"] = s.motionDeg;
  sim["DriftPerMinute"] = s.driftPerMinute;
  sim["AR1"] = s.ar;
  sim["Seed"] = s.seed;
  sim["Spikes"] = s.spikes;
  sim["Dropped"] = s.dropped;
  {
    std::ofstream out = Open(dir / "run.json");
    out << sidecar.dump(2) << '\n';
  }
  {
    // BIDS events: the task blocks within the acquired time.
    std::ofstream out = Open(dir / "events.tsv");
    out << std::setprecision(10);
    s.design.WriteEventsTsv(out, 0.0, s.volumes * s.trS);
  }
  {
    std::ofstream out = Open(truth / "dropped.txt");
    for (int a : run.droppedAcquisitions)
    {
      out << a << '\n';
    }
  }
  {
    std::ofstream out = Open(truth / "volumes.tsv");
    out << "volume\tacquisition\ttime_s\tspike_slice\n" << std::setprecision(10);
    for (std::size_t v = 0; v < run.acquisition.size(); ++v)
    {
      const int a = run.acquisition[v];
      std::string spike = "n/a";
      for (const auto& sp : run.spikes)
      {
        if (sp[0] == a)
        {
          spike = std::to_string(sp[1]);
        }
      }
      out << v << '\t' << a << '\t' << a * s.trS << '\t' << spike << '\n';
    }
  }
}

} // namespace neuroglow
