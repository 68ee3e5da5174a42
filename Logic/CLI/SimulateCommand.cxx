// neuroglow simulate: a realistic task-fMRI run from a real T1 and atlas, with ground truth.
#include "Commands.h"

#include "AnatomyReader.h"
#include "AtlasLabels.h"
#include "DesignFiles.h"
#include "InputError.h"
#include "MathConstants.h"
#include "NiftiIO.h"
#include "RunSimulator.h"
#include "SimulatedRunWriter.h"
#include "TissueContrast.h"

#include <functional>
#include <iostream>

namespace neuroglow::cli
{
namespace
{
// What `neuroglow simulate` was asked for; the defaults are the command's.
struct SimulateOptions
{
  // The T1 and the label atlas (NIfTI), the activated labels (numbers or names) and the output folder.
  std::string t1, atlas, labels, out;
  // EPI matrix nx,ny,nz and voxel size, mm (one value or x,y,z).
  std::vector<int> matrix{ 64, 64, 22 };
  std::vector<double> voxel{ 3.75 };
  // fMRI->T1 offset tx,ty,tz (mm), rx,ry,rz (degrees) about the EPI grid centre.
  std::vector<double> offset{ 0, 0, 0, 0, 0, 0 };
  bool restFirst = false;
  // Task + rest period of the blocks, s.
  double periodS = BlockParadigm::DefaultPeriodS;
  // A task design file instead of the blocks (BIDS events.tsv or BrainVoyager .prt).
  std::string events;
  bool quiet = false;
  SimulationSettings settings;
};

// The simulation's settings: the options' design, EPI grid and fMRI->T1 offset added in.
SimulationSettings SettingsOf(const SimulateOptions& o)
{
  SimulationSettings s = o.settings;
  s.design = o.events.empty() ? TaskDesign::Periodic(BlockParadigm::EqualBlocks(o.periodS, !o.restFirst))
                              : ReadDesign(o.events, s.trS);
  for (int a = 0; a < 3; ++a)
  {
    s.matrix[a] = o.matrix[a];
    s.voxelMm[a] = o.voxel.size() == 3 ? o.voxel[a] : o.voxel.front();
  }
  const double degree = Pi / 180.0;
  for (int a = 0; a < 3; ++a)
  {
    s.fmriOffset.translationMm[a] = o.offset[a];
    s.fmriOffset.rotationRad[a] = o.offset[3 + a] * degree;
  }
  return s;
}

void PrintTissueClasses(const TissueClasses& c)
{
  std::cerr << "simulate: T1 tissue classes: background < " << c.backgroundThreshold << ", CSF " << c.centres[0]
            << ", grey " << c.centres[1] << ", white " << c.centres[2] << "\n";
}

// Volumes done on one stderr line, every 10th and the last; nothing when quiet.
std::function<void(int, int)> VolumeProgress(bool quiet)
{
  return [quiet](int done, int total) {
    if (!quiet && (done % 10 == 0 || done == total))
    {
      std::cerr << "\rsimulate: " << done << "/" << total << " volumes" << std::flush;
    }
  };
}

void RunSimulate(const SimulateOptions& o)
{
  const SimulationSettings s = SettingsOf(o);
  const Volume t1 = ReadAnatomy(o.t1);
  const Volume atlas = ReadNiftiVolume(o.atlas);
  const std::vector<int> labels = ResolveLabels(o.labels, o.atlas, LabelsPresent(atlas));
  const Volume mask = LabelMask(atlas, labels);
  const RunSimulator simulator(t1, mask, s); // keeps references to t1 and mask
  CreateRunFolder(o.out);
  if (!o.quiet)
  {
    PrintTissueClasses(simulator.GetTissueClasses());
  }
  const SimulatedRun run = simulator.Run(VolumeProgress(o.quiet));
  if (!o.quiet)
  {
    std::cerr << "\n";
  }
  WriteSimulatedRun(o.out, run, s);
  std::cout << "simulate: wrote " << run.run.volumes.size() << " volumes to " << o.out << "/run.nii.gz (noise sigma "
            << run.noiseSigma << ", " << labels.size() << " labels)\n";
}
} // namespace

void AddSimulateCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand(
    "simulate", "Make a realistic EPI run from a real T1 with activation in atlas labels, plus ground truth");
  auto o = std::make_shared<SimulateOptions>();
  SimulationSettings& s = o->settings;
  cmd->add_option("--t1", o->t1, "the subject's T1: NIfTI, or a DICOM series folder")->required();
  cmd->add_option("--atlas", o->atlas, "label atlas NIfTI (3D), e.g. aal.nii.gz")->required();
  cmd->add_option("--labels", o->labels,
    "activated labels: numbers or names from the atlas's .txt sidecar, comma-separated "
    "(none: a null run)");
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--volumes", s.volumes, "acquisitions (dropped ones included)")->capture_default_str();
  cmd->add_option("--tr", s.trS, "repetition time, s")->capture_default_str();
  cmd->add_option("--period", o->periodS, "task + rest period, s (blocks of half each)")->capture_default_str();
  cmd->add_option("--events", o->events,
    "task design instead of the blocks: BIDS events.tsv or BrainVoyager .prt; every condition activates the labels");
  cmd->add_flag("--rest-first", o->restFirst, "start with a rest block (default: task first)");
  cmd->add_option("--matrix", o->matrix, "EPI matrix nx,ny,nz")->delimiter(',')->expected(3)->capture_default_str();
  cmd->add_option("--voxel", o->voxel, "EPI voxel size, mm (one value, or three: x,y,z)")
    ->delimiter(',')
    ->expected(1, 3)
    ->capture_default_str();
  cmd->add_option("--cnr", s.cnr, "BOLD amplitude over noise sigma (blocks: the plateau; events: the response's peak)")
    ->capture_default_str();
  cmd->add_option("--snr", s.snr, "mean brain signal over noise sigma")->capture_default_str();
  cmd->add_option("--motion-mm", s.motionMm, "peak head translation, mm")->capture_default_str();
  cmd->add_option("--motion-deg", s.motionDeg, "peak head rotation per axis, degrees")->capture_default_str();
  cmd->add_option("--drift", s.driftPerMinute, "linear signal drift, fraction per minute")->capture_default_str();
  cmd->add_option("--ar", s.ar, "AR(1) coefficient of the noise")->capture_default_str();
  cmd->add_option("--seed", s.seed, "random seed (same seed, same output)")->capture_default_str();
  cmd
    ->add_option(
      "--fmri-offset", o->offset, "fMRI->T1 offset tx,ty,tz (mm), rx,ry,rz (degrees) about the EPI grid centre")
    ->delimiter(',')
    ->expected(6);
  cmd->add_option("--spikes", s.spikes, "volumes with a spike (one slice brightened)")->capture_default_str();
  cmd->add_option("--drop", s.dropped, "acquisitions dropped from the output")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o] { RunSimulate(*o); });
}

} // namespace neuroglow::cli
