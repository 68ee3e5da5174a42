// neuroglow study make | run | score: the kit for a user study comparing visualisations of
// activity patterns (issue #22, the seed paper's section 6; docs/study.md). `make` and
// `score` are Logic (Logic/Study); `run` is the Qt study window, the separate program
// neuroglow-study, since this command links no Qt.
#include "Commands.h"

#include "InputError.h"
#include "JsonText.h"
#include "StudyMake.h"
#include "StudyScore.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace neuroglow::cli
{
namespace
{
namespace fs = std::filesystem;

struct MakeCommandLine
{
  StudyMakeOptions options;
  std::string screen = "1920x1080";
  unsigned seed = 1; // study.json's seed: the patterns' and every participant's order
};

std::array<int, 2> ParseScreen(const std::string& text)
{
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || !in.eof() || w < 64 || h < 64 || w > 16384 || h > 16384)
  {
    throw InputError("study make: --screen must be WIDTHxHEIGHT, 64..16384 pixels each (got \"" + text + "\")");
  }
  return { w, h };
}

void RunMake(MakeCommandLine& c)
{
  const std::array<int, 2> screen = ParseScreen(c.screen);
  c.options.screenWidth = screen[0];
  c.options.screenHeight = screen[1];
  c.options.patterns.seed = c.seed;
  const StudyManifest m =
    MakeStudy(c.options, [](const std::string& line) { std::cerr << "study make: " << line << "\n"; });
  nlohmann::json conditions = nlohmann::json::array();
  for (const StudyCondition& k : m.conditions)
  {
    conditions.push_back(k.name);
  }
  std::cout << ToJsonText({ { "study", c.options.out }, { "pairs", m.pairs.size() }, { "conditions", conditions },
                            { "manifest", (fs::path(c.options.out) / "study.json").string() } },
                 2)
            << "\n";
}

void RunScore(const std::string& folder)
{
  if (!fs::is_directory(folder))
  {
    throw InputError("study score: " + folder + " is not a folder");
  }
  const StudyScores s = ScoreStudy(folder);
  WriteStudyResults(folder, s);
  std::cout << ToJsonText({ { "participants", s.participants }, { "conditions", s.conditions },
                            { "results", (fs::path(folder) / "results").string() },
                            { "report", (fs::path(folder) / "results" / "report.md").string() } },
                 2)
            << "\n";
}

void AddMake(CLI::App& study)
{
  auto line = std::make_shared<MakeCommandLine>();
  StudyMakeOptions& o = line->options;
  o.t1TransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json";
  o.emissionTransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
  CLI::App* c = study.add_subcommand("make", "Make a study's stimuli: pairs of activity patterns drawn per condition");
  c->add_option("--t1", o.t1, "the T1 (NIfTI, or DICOM as for every --t1)")->required();
  c->add_option("--out", o.out, "the study folder to make (must not hold a study)")->required();
  c->add_option("--pairs", o.patterns.pairs, "pairs, even: half in set A, half in B; same and different alike")
    ->capture_default_str();
  c->add_option("--seed", line->seed, "seed of the patterns and of every participant's order")->capture_default_str();
  c->add_option("--conditions", o.conditions, "slices, dvr, dvr-lao-off, dvr-ae-off, dvr-ve-on (comma-separated)")
    ->delimiter(',')
    ->capture_default_str();
  c->add_option("--screen", line->screen, "the screen the study is shown on, WIDTHxHEIGHT pixels")
    ->capture_default_str();
  c->add_option("--presentation-s", o.presentationS, "seconds each pair is shown")->capture_default_str();
  c->add_option("--view-size", o.viewPixels, "pixels of each DVR view's edge (0: from the screen)")
    ->capture_default_str();
  c->add_option("--radius", o.patterns.radiusVoxels, "mean cluster radius, fMRI voxels")->capture_default_str();
  c->add_option("--jitter", o.patterns.jitterVoxels, "position noise: at most this per axis, voxels")
    ->capture_default_str();
  c->add_option("--shape-noise", o.patterns.shapeNoise, "shape noise, relative (radii and surface ripple)")
    ->capture_default_str();
  c->add_option("--depth-mm", o.depthMm, "cluster centres within this of the brain's outside, mm")
    ->capture_default_str();
  c->add_option("--brain", o.brain, "auto: grey matter and DVR in the brain extracted (Colin27); off: the whole T1")
    ->capture_default_str();
  c->add_option("--brain-template", o.brainTemplate, "folder with ch2.nii.gz and ch2bet.nii.gz (default: mricron's)");
  c->add_option("--tf", o.t1TransferFunction, "T1 transfer function (ParaView preset JSON)")->capture_default_str();
  c->add_option("--emission-tf", o.emissionTransferFunction, "emission transfer function (preset JSON)")
    ->capture_default_str();
  c->callback([line] { RunMake(*line); });
}
} // namespace

int RunStudyWindow(int argc, char** argv)
{
  // The window is Qt, which this command does not link: it becomes neuroglow-study, found
  // beside this executable (/proc/self/exe's folder, never PATH). execv replaces this process
  // in place: the same PID, no child process, no shell; the arguments pass through as they
  // are, after "study".
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  const fs::path window = error ? fs::path() : self.parent_path() / "neuroglow-study";
  if (error || access(window.c_str(), X_OK) != 0)
  {
    std::cerr << "neuroglow: study run needs the study window, neuroglow-study, beside neuroglow ("
              << (error ? std::string("/proc/self/exe unreadable") : window.string())
              << " is missing: built without the Qt widgets?)\n";
    return 2;
  }
  std::vector<char*> arguments{ const_cast<char*>("neuroglow-study") };
  for (int n = 2; n < argc; ++n) // argv[1] is "study"; neuroglow-study takes "run DIR ..."
  {
    arguments.push_back(argv[n]);
  }
  arguments.push_back(nullptr);
  execv(window.c_str(), arguments.data());
  std::cerr << "neuroglow: study run: " << window.string() << " could not be started (" << std::strerror(errno)
            << ")\n";
  return 2;
}

void AddStudyCommand(CLI::App& app)
{
  CLI::App* study = app.add_subcommand("study", "A user study of the visualisations: make, run, score (docs/study.md)");
  study->require_subcommand(1);
  AddMake(*study);
  // Registered for --help; main() hands `study run ...` to RunStudyWindow before parsing.
  study->add_subcommand("run", "Show a made study to one participant: neuroglow-study's window (Qt)")
    ->allow_extras()
    ->add_option("folder", "the study folder; then --participant P --order slices-first|dvr-first");
  auto folder = std::make_shared<std::string>();
  CLI::App* score =
    study->add_subcommand("score", "Score every participant: DIR/results/ (Table 1, d', tests, charts)");
  score->add_option("folder", *folder, "the study folder")->required();
  score->callback([folder] { RunScore(*folder); });
}

} // namespace neuroglow::cli
