// The live session end to end on simulated runs from the real Colin27 T1: every volume
// recorded and processed, the exports written, snapshots that never change under the
// reader, and faults (an unusable first volume, the watched folder removed) survived.
#include "DicomFile.h"
#include "IntakeFixtures.h"
#include "LiveSession.h"
#include "NiftiIO.h"
#include "RegistrationTestRuns.h"
#include "SessionExports.h"
#include "Significance.h"
#include "TestData.h"
#include "TransformFiles.h"
#include "TransformVolume.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <thread>

using namespace neuroglow;
using namespace neuroglow::testing;
namespace fs = std::filesystem;

namespace
{
SessionSettings Settings(bool illumination)
{
  SessionSettings s;
  s.t1Path = DataFile("ch2.nii.gz");
  s.t1TransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json";
  s.emissionTransferFunction = std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json";
  s.illumination = illumination;
  s.brain = BrainChoice::Off; // the whole T1, as these tests were written for (brain extraction: SessionBrainTest)
  s.activity.windowS = 40.0;
  s.activity.design = TaskDesign::Periodic({ 20.0, 10.0 });
  return s;
}

std::vector<nlohmann::json> JsonLines(const std::string& path)
{
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  for (std::string text; std::getline(in, text);)
  {
    lines.push_back(nlohmann::json::parse(text));
  }
  return lines;
}

std::size_t Rows(const std::string& path)
{
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);)
  {
    ++n;
  }
  return n;
}

bool Logged(const SessionStatus& status, const std::string& text)
{
  return std::any_of(status.log.begin(), status.log.end(),
    [&](const std::string& line) { return line.find(text) != std::string::npos; });
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b)
{
  const Eigen::Map<const Eigen::VectorXd> x(a.data(), static_cast<Eigen::Index>(a.size()));
  const Eigen::Map<const Eigen::VectorXd> y(b.data(), static_cast<Eigen::Index>(b.size()));
  const Eigen::VectorXd dx = x.array() - x.mean(), dy = y.array() - y.mean();
  return dx.dot(dy) / std::sqrt(dx.squaredNorm() * dy.squaredNorm());
}

bool WaitUntilDrained(LiveSession& session, double seconds)
{
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!session.Drained())
  {
    if (std::chrono::steady_clock::now() > until)
    {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}
} // namespace

namespace
{
// A simulated motor run (Colin27, activation in the AAL precentral gyri) with `sim`'s settings.
SimulatedRun MotorRun(const SimulationSettings& sim)
{
  const std::string atlasPath = DataFile("aal.nii.gz");
  const Volume atlas = ReadNiftiVolume(atlasPath);
  return RunSimulator(
    Colin27(), LabelMask(atlas, ResolveLabels("Precentral_L,Precentral_R", atlasPath, LabelsPresent(atlas))), sim)
    .Run();
}

// A motor run's settings with little head motion (0.3 mm, 0.3 degrees) and BOLD of `cnr`.
SimulationSettings SteadyMotorSettings(int volumes, double cnr)
{
  SimulationSettings sim;
  sim.volumes = volumes;
  sim.cnr = cnr;
  sim.motionMm = 0.3;
  sim.motionDeg = 0.3;
  return sim;
}
} // namespace

TEST(LiveSession, RecordsAndProcessesEveryVolumeOfAReplayAndWritesTheExports)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  const SimulatedRun sim = SimulatedEpiRun(24, 1.0, 1.0, 5);
  WriteNifti(scratch.File("run.nii.gz"), sim.run);
  const std::string out = scratch.File("session");
  LiveSession session(Settings(false), "replay:" + scratch.File("run.nii.gz") + "?speed=0", out);
  const auto before = session.Status();
  session.Start();
  ASSERT_TRUE(WaitUntilDrained(session, 120.0));
  const auto during = session.Status();
  session.Stop();
  const auto after = session.Status();

  // A snapshot is immutable: the one taken before the start still says nothing happened.
  EXPECT_EQ(before->received, 0);
  EXPECT_EQ(before->phase, SessionStatus::Phase::Waiting);
  EXPECT_EQ(during->received, 24);
  EXPECT_EQ(after->phase, SessionStatus::Phase::Stopped);
  EXPECT_EQ(after->recorded, 24);
  EXPECT_EQ(after->processed, 24);
  EXPECT_EQ(after->skipped, 0);
  EXPECT_GE(after->maps, 1);
  ASSERT_TRUE(after->map);

  // Recorded bit for bit, one line of timings per volume, the exports for other tools.
  for (int t = 0; t < 24; ++t)
  {
    char name[32];
    std::snprintf(name, sizeof(name), "vol_%06d.nii", t);
    ASSERT_EQ(ReadNiftiVolume((fs::path(out) / "recording" / name).string()).Data(), sim.run.volumes[t].Data()) << name;
  }
  const auto timings = JsonLines(out + "/timings.jsonl");
  ASSERT_EQ(timings.size(), 24u);
  for (const auto& line : timings)
  {
    EXPECT_GE(line["processed_s"].get<double>(), line["arrival_s"].get<double>());
  }
  for (const char* name : { "activity.nii.gz", "pvalue.nii.gz", "motion.tsv", "motion.par", "fd.tsv", "volumes.tsv",
         "events.tsv", "fmri_to_t1.txt", "qa.tsv", "qa.json", "tsnr.nii.gz" })
  {
    EXPECT_TRUE(fs::exists(fs::path(out) / name)) << name;
  }
  EXPECT_EQ(Rows(out + "/motion.par"), 24u);
  EXPECT_EQ(Rows(out + "/qa.tsv"), 25u) << "a header and a row per volume";
  std::ifstream qaFile(out + "/qa.json");
  EXPECT_EQ(nlohmann::json::parse(qaFile)["volumes"], 24);
  EXPECT_TRUE(ReadNiftiVolume(out + "/tsnr.nii.gz").GetGeometry().SameGrid(sim.run.geometry, 1e-3));
  // The motion estimates follow the simulated head (within the registration's accuracy).
  const auto motion = ReadMotionTsv(out + "/motion.tsv");
  ASSERT_EQ(motion.size(), 24u);
  double worst = 0.0;
  for (int t = 0; t < 24; ++t)
  {
    worst = std::max(worst, (motion[t].block<3, 1>(0, 3) - sim.motion[t].block<3, 1>(0, 3)).norm());
  }
  EXPECT_LT(worst, 1.0) << "mm, translation against the simulated truth";
}

TEST(LiveSession, StartsOnTheNextVolumeWhenTheFirstCannotBeTheReference)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  const SimulatedRun sim = SimulatedEpiRun(6, 0.5, 0.5, 6);
  fs::create_directories(scratch.File("volumes"));
  WriteNifti(scratch.File("volumes/vol_0000.nii.gz"), Volume(sim.run.geometry)); // all zeros
  for (int t = 1; t < 6; ++t)
  {
    WriteNifti(scratch.File("volumes/vol_000" + std::to_string(t) + ".nii.gz"), sim.run.volumes[t]);
  }
  LiveSession session(Settings(false), "replay:" + scratch.File("volumes") + "?speed=0&tr=2", scratch.File("s"));
  session.Start();
  ASSERT_TRUE(WaitUntilDrained(session, 60.0));
  session.Stop();
  const auto status = session.Status();
  EXPECT_EQ(status->recorded, 6);
  EXPECT_EQ(status->processed, 5);
  EXPECT_EQ(status->skipped, 1);
  ASSERT_FALSE(status->motion.empty());
  EXPECT_EQ(status->motion.front().first, 1); // acquisition 1 is the reference
  EXPECT_TRUE(Logged(*status, "acquisition 0 cannot start the session"));
}

TEST(LiveSession, GoesOnWhenTheWatchedFolderIsRemovedAndComesBack)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  const SimulatedRun sim = SimulatedEpiRun(6, 0.5, 0.5, 7);
  const std::string folder = scratch.File("export");
  fs::create_directories(folder);
  LiveSession session(Settings(false), "folder:" + folder, scratch.File("s"));
  session.Start();
  for (int t = 0; t < 3; ++t)
  {
    WriteNifti(folder + "/vol_000" + std::to_string(t) + ".nii", sim.run.volumes[t]);
  }
  ASSERT_TRUE(session.WaitForProcessed(3, 60.0));
  fs::remove_all(folder);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  fs::create_directories(folder);
  for (int t = 3; t < 6; ++t)
  {
    WriteNifti(folder + "/vol_000" + std::to_string(t) + ".nii", sim.run.volumes[t]);
  }
  ASSERT_TRUE(session.WaitForProcessed(6, 60.0));
  session.Stop();
  const auto status = session.Status();
  EXPECT_EQ(status->recorded, 6);
  EXPECT_EQ(status->processed, 6) << ::testing::PrintToString(status->log);
  EXPECT_TRUE(Logged(*status, "the folder was removed"));
}

TEST(LiveSession, LightsTheNewestMapOnItsOwnThreadAndLogsWhenEachWasLit)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  NEUROGLOW_REQUIRE_DATA(DataFile("aal.nii.gz"));
  SimulationSettings sim; // 40 s period, TR 2 s
  sim.volumes = 44;
  sim.cnr = 2.0;
  const SimulatedRun run = MotorRun(sim);
  ScratchDir scratch;
  WriteNifti(scratch.File("run.nii.gz"), run.run);
  SessionSettings settings = Settings(true);
  settings.activity.windowS = 80.0; // full at acquisition 39
  settings.activity.design = sim.design;
  // The lighting is tested here, not the threshold: with 1.5 mm of head motion the noise's
  // AR(1) estimate shrinks the effective samples so far that FDR q 0.05 passes nothing in
  // these 44 volumes (Testing/Benchmarks/calibration); rho 0.9 shows the activation.
  settings.glowThreshold = { ThresholdKind::Statistic, 0.9 };
  // At replay speed 0 maps come faster than they are lit: the lighting takes the newest.
  LiveSession session(settings, "replay:" + scratch.File("run.nii.gz") + "?speed=0", scratch.File("s"));
  session.Start();
  ASSERT_TRUE(WaitUntilDrained(session, 300.0));
  session.Stop();
  const auto status = session.Status();
  ASSERT_NE(status->light, nullptr);
  long lastMapped = -1, lit = 0, previous = -1;
  for (const auto& line : JsonLines(scratch.File("s/timings.jsonl")))
  {
    EXPECT_GT(line["index"].get<long>(), previous) << "lines in acquisition order";
    previous = line["index"].get<long>();
    if (!line.value("map", false))
    {
      continue;
    }
    lastMapped = line["index"].get<long>();
    if (line.contains("superseded"))
    {
      EXPECT_FALSE(line.contains("lit_s")) << line.dump();
      continue;
    }
    ++lit;
    ASSERT_TRUE(line.contains("lit_s")) << line.dump();
    EXPECT_GE(line["lit_s"].get<double>(), line["processed_s"].get<double>() - 0.5) << line.dump();
    EXPECT_EQ(line["displayed_s"], line["lit_s"]) << "headless: displayed when its lighting is complete";
    EXPECT_GE(line["ms"]["illumination"].get<double>(), 0.0);
  }
  EXPECT_GT(lit, 0) << ::testing::PrintToString(status->log);
  EXPECT_EQ(status->light->mapId, lastMapped) << "the newest map is always lit";
  EXPECT_NE(status->light->ambientLight, nullptr) << "AL of the T1";
  EXPECT_NE(status->light->emission, nullptr) << "the full window's activation glows";
  EXPECT_NE(status->light->ambientEmission, nullptr) << "and lights the tissue around it";
  EXPECT_EQ(status->lastShownMap, lastMapped);
  EXPECT_GT(status->lastLatencyMs, 0.0);
}

namespace
{
/// The shown map and the mean map value over `region` of a session on `folder`'s mosaics.
struct PhaseRun
{
  std::shared_ptr<const Volume> shown;
  double regionMean = 0.0;
};

PhaseRun RunOnMosaics(const std::string& folder, const std::string& out, long runStart, long volumes,
  const std::vector<std::size_t>& region)
{
  SessionSettings settings = Settings(false);
  settings.activity.design = TaskDesign::Periodic({ 36.0, 18.0 }); // 12 volumes at the mosaic's TR of 3 s
  settings.activity.windowS = 72.0;
  settings.glowThreshold = { ThresholdKind::Statistic, 0.8 };
  settings.runStartIndex = runStart;
  LiveSession session(settings, "folder:" + folder + "?gap_wait=0.5", out);
  session.Start();
  EXPECT_TRUE(session.WaitForProcessed(volumes, 180.0)) << ::testing::PrintToString(session.Status()->log);
  session.Stop();
  PhaseRun run;
  const auto status = session.Status();
  EXPECT_NE(status->map, nullptr);
  if (!status->map)
  {
    return run;
  }
  run.shown = status->shown;
  for (std::size_t v : region)
  {
    run.regionMean += status->map->value.Data()[v] / static_cast<double>(region.size());
  }
  return run;
}
} // namespace

// The paradigm's clock is the scanner's: acquisition number x TR from the run's first
// acquisition (DICOM numbers from 1), whichever volume came first. A session started at
// acquisition 7 of a mosaic series sees the same activation, with the same sign and glow, as
// one started at acquisition 1; timed from its first volume instead it would be 18 s (half a
// period) off, and the activation would turn negative and not glow.
TEST(LiveSession, KeepsTheParadigmsPhaseWhenItStartsLateInAMosaicSeries)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  fs::create_directories(scratch.File("codes"));
  const MosaicWriter writer(scratch.File("codes"));
  const Volume base = ReadDicomInThisProcess(MosaicTemplate()).volumes.front();
  ASSERT_TRUE(base.GetGeometry().SameGrid(writer.VolumeGrid()));
  // The real EPI as the baseline; a 4% block response in a ball of radius 3 voxels at the
  // centre of the brain's bright part; 1% white noise.
  const auto& d = base.GetGeometry().dims;
  std::vector<std::size_t> region;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const double r2 = (i - 32.0) * (i - 32.0) + (j - 36.0) * (j - 36.0) + (k - 17.0) * (k - 17.0);
        if (r2 <= 9.0 && base.At(i, j, k) > 100.0f)
        {
          region.push_back(base.Offset(i, j, k));
        }
      }
  ASSERT_GT(region.size(), 40u);
  BlockParadigm paradigm;
  paradigm.periodS = 36.0;
  paradigm.taskS = 18.0;
  std::mt19937 random(7);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  constexpr long Acquisitions = 40;
  fs::create_directories(scratch.File("all"));
  fs::create_directories(scratch.File("late"));
  for (long a = 1; a <= Acquisitions; ++a)
  {
    Volume v = base;
    const float response = static_cast<float>(paradigm.Response((a - 1) * 3.0));
    for (std::size_t n = 0; n < v.Data().size(); ++n)
    {
      v.Data()[n] += 0.01f * base.Data()[n] * noise(random);
    }
    for (std::size_t n : region)
    {
      v.Data()[n] += 0.04f * base.Data()[n] * response;
    }
    const std::string name = "/" + std::to_string(a) + ".dcm";
    writer.Write(scratch.File("all") + name, a, v);
    if (a >= 7)
    {
      fs::copy_file(scratch.File("all") + name, scratch.File("late") + name);
    }
  }
  const PhaseRun whole = RunOnMosaics(scratch.File("all"), scratch.File("s1"), -1, Acquisitions, region);
  const PhaseRun late = RunOnMosaics(scratch.File("late"), scratch.File("s7"), -1, Acquisitions - 6, region);
  const PhaseRun fromFirst = RunOnMosaics(scratch.File("late"), scratch.File("s7f"), 7, Acquisitions - 6, region);
  ASSERT_TRUE(whole.shown && late.shown && fromFirst.shown);
  EXPECT_GT(whole.regionMean, 0.8) << "the activation rises with the task";
  EXPECT_NEAR(late.regionMean, whole.regionMean, 0.05) << "started at acquisition 7: the same sign and strength";
  // In the activation: what glows in one glows in the other; the control shows next to nothing.
  long inWhole = 0, inLate = 0, inBoth = 0, inControl = 0;
  for (std::size_t n : region)
  {
    const bool a = whole.shown->Data()[n] != 0.0f, b = late.shown->Data()[n] != 0.0f;
    inWhole += a;
    inLate += b;
    inBoth += a && b;
    inControl += fromFirst.shown->Data()[n] != 0.0f;
  }
  EXPECT_GT(inWhole, static_cast<long>(region.size() / 2)) << "it glows";
  EXPECT_GE(inBoth, static_cast<long>(0.9 * std::max(inWhole, inLate))) << "the same voxels glow";
  EXPECT_LT(fromFirst.regionMean, -0.5) << "the control: timed from the first volume received, the phase is lost";
  EXPECT_LT(inControl, static_cast<long>(region.size() / 10)) << "and so is the glow";
}

TEST(SessionExports, WritesTheParadigmAsBidsEventsInOnsetOrder)
{
  ScratchDir scratch;
  SessionPipeline pipeline(Settings(false));
  BlockParadigm restFirst;
  restFirst.periodS = 40.0;
  restFirst.taskS = 20.0;
  restFirst.taskFirst = false;
  std::vector<std::string> problems;
  const auto written =
    WriteSessionExports(scratch.Get().string(), pipeline, {}, TaskDesign::Periodic(restFirst), 90.0, problems);
  EXPECT_NE(std::find(written.begin(), written.end(), "events.tsv"), written.end());
  std::ifstream in(scratch.File("events.tsv"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "onset\tduration\ttrial_type\n0\t20\trest\n20\t20\ttask\n40\t20\trest\n60\t20\ttask\n80\t10\trest\n");
  EXPECT_FALSE(problems.empty()); // no map: said so, not written
}

namespace
{
// A 30-volume motor run with a strong activation, replayed at 3x into a session that writes
// a frame and a map per map and shows rho from 0.5, run until it has stopped.
struct FramesAndMapsSession
{
  SimulationSettings sim;
  SimulatedRun run;
  std::string frames, out;
  std::unique_ptr<LiveSession> session;
  std::shared_ptr<const SessionStatus> status;
};

void RunFramesAndMapsSession(const ScratchDir& scratch, FramesAndMapsSession& s)
{
  s.sim = SteadyMotorSettings(30, 3.0);
  s.sim.design = TaskDesign::Periodic({ 20.0, 10.0 });
  s.run = MotorRun(s.sim);
  WriteNifti(scratch.File("run.nii.gz"), s.run.run);
  SessionSettings settings = Settings(false);
  s.frames = scratch.File("frames");
  settings.framesFolder = s.frames;
  settings.exportEachMap = true;
  settings.glowThreshold = { ThresholdKind::Statistic, 0.5 };
  s.out = scratch.File("s");
  // At 3x (0.67 s per volume) the worker keeps up here and maps nearly every volume once the
  // window is ready; on a slower build (sanitizers, with other work on the machine) it
  // catches up and maps fewer (at 5x it once mapped only the last): what counts is one frame
  // and one export per map, and the last volume mapped.
  s.session = std::make_unique<LiveSession>(settings, "replay:" + scratch.File("run.nii.gz") + "?speed=3", s.out);
  s.session->Start();
  ASSERT_TRUE(WaitUntilDrained(*s.session, 120.0));
  s.session->Stop();
  s.status = s.session->Status();
}

void ExpectOneFrameAndOneExportPerMap(const FramesAndMapsSession& s)
{
  auto count = [](const std::string& folder) {
    return std::distance(fs::directory_iterator(folder), fs::directory_iterator{});
  };
  EXPECT_EQ(count(s.frames), s.status->maps);
  EXPECT_TRUE(fs::exists(s.out + "/activity_mosaic.png"));
  EXPECT_EQ(count(s.out + "/maps"), s.status->maps);
}

// The last export is the final map, exact everywhere; the shown map is the same where it is
// not 0, and where it is 0 (left by its bound) the exact value cannot reach the bound.
void ExpectTheLastExportIsTheShownMapWhereItIsShown(const FramesAndMapsSession& s)
{
  char name[64];
  std::snprintf(name, sizeof(name), "/maps/activity_%06d.nii.gz", 29);
  const auto exported = ReadNiftiVolume(s.out + name).Data();
  const auto& shown = s.status->map->value.Data();
  ASSERT_EQ(exported.size(), shown.size());
  long agree = 0;
  for (std::size_t i = 0; i < shown.size(); ++i)
  {
    if (shown[i] != 0.0f)
    {
      EXPECT_NEAR(exported[i], shown[i], 1e-6) << "voxel " << i;
      ++agree;
    }
    else
    {
      EXPECT_LT(std::abs(exported[i]), s.status->map->exactFrom + 1e-6) << "voxel " << i;
    }
  }
  EXPECT_GT(agree, 20);
}

// The mosaic shows the map: its red pixels are where the shown map is.
void ExpectTheMosaicShowsTheMap(const SessionStatus& status)
{
  ASSERT_TRUE(status.mosaic && status.mosaicLayout);
  long red = 0;
  for (std::size_t p = 0; p < status.mosaic->rgb.size(); p += 3)
  {
    red += status.mosaic->rgb[p] == 255 && status.mosaic->rgb[p + 2] == 0;
  }
  EXPECT_GT(red, 20);
}

// Without a pick the time course is the peak voxel's: in the activation, following the paradigm.
void ExpectThePeaksTimeCourseFollowsTheParadigm(const FramesAndMapsSession& s)
{
  const VoxelTimeCourse& peak = s.status->probe;
  EXPECT_FALSE(peak.picked);
  ASSERT_GE(peak.voxel[0], 0);
  EXPECT_GT(s.run.activation.At(peak.voxel[0], peak.voxel[1], peak.voxel[2]), 0.3f);
  ASSERT_EQ(peak.timeS.size(), 20u); // the window: 40 s at TR 2 s
  std::vector<double> response, signal;
  for (std::size_t n = 0; n < peak.timeS.size(); ++n)
  {
    response.push_back(s.sim.design.Response(0, peak.timeS[n]));
    signal.push_back(peak.value[n]);
  }
  EXPECT_GT(Correlation(response, signal), 0.5);
}

// A pick (here, after the stop: no worker) takes the voxel at that T1 point.
void ExpectAPickTakesTheVoxelAtThatPoint(const FramesAndMapsSession& s)
{
  const VoxelTimeCourse& peak = s.status->probe;
  const auto pixel = s.status->mosaicLayout->PixelAt(peak.t1WorldMm + Eigen::Vector3d(0.0, -30.0, 0.0));
  ASSERT_TRUE(pixel);
  const Eigen::Vector3d picked = *s.status->mosaicLayout->WorldAt((*pixel)[0], (*pixel)[1]);
  s.session->SetProbe(picked);
  const VoxelTimeCourse& other = s.session->Status()->probe;
  EXPECT_TRUE(other.picked);
  EXPECT_NE(other.voxel, peak.voxel);
  EXPECT_LT((other.t1WorldMm - picked).norm(), 3.75) << "mm: the centre of the voxel holding the pick";
  EXPECT_EQ(other.timeS.size(), 20u);
}
} // namespace

TEST(LiveSession, WritesAFrameAndAMapPerMapAndFollowsTheMostActiveVoxel)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  NEUROGLOW_REQUIRE_DATA(DataFile("aal.nii.gz"));
  ScratchDir scratch;
  FramesAndMapsSession s;
  ASSERT_NO_FATAL_FAILURE(RunFramesAndMapsSession(scratch, s));
  ASSERT_GE(s.status->maps, 2);
  ExpectOneFrameAndOneExportPerMap(s);
  ASSERT_NO_FATAL_FAILURE(ExpectTheLastExportIsTheShownMapWhereItIsShown(s));
  ASSERT_NO_FATAL_FAILURE(ExpectTheMosaicShowsTheMap(*s.status));
  ASSERT_NO_FATAL_FAILURE(ExpectThePeaksTimeCourseFollowsTheParadigm(s));
  ExpectAPickTakesTheVoxelAtThatPoint(s);
}

TEST(ParadigmCue, FollowsTheAcquisitionClockAndGoesBlankWhenTheScannerStops)
{
  SessionStatus s;
  EXPECT_EQ(ParadigmCue(s, std::chrono::steady_clock::now()), Cue::None); // no volume yet
  s.phase = SessionStatus::Phase::Live;
  s.design = TaskDesign::Periodic({ 40.0, 20.0 });
  s.trS = 2.0;
  s.firstIndex = 3;
  s.lastIndex = 12; // 18 s into the run
  s.lastArrival = std::chrono::steady_clock::now();
  using std::chrono::milliseconds;
  EXPECT_EQ(ParadigmCue(s, s.lastArrival + milliseconds(1000)), Cue::Task); // 19 s
  EXPECT_EQ(ParadigmCue(s, s.lastArrival + milliseconds(2500)), Cue::Rest); // 20.5 s
  EXPECT_EQ(ParadigmCue(s, s.lastArrival + milliseconds(7000)), Cue::None); // 3 TR without a volume
  s.design = TaskDesign::Periodic({ 40.0, 20.0, false });
  EXPECT_EQ(ParadigmCue(s, s.lastArrival + milliseconds(1000)), Cue::Rest);
  s.phase = SessionStatus::Phase::Stopped;
  EXPECT_EQ(ParadigmCue(s, s.lastArrival + milliseconds(1000)), Cue::None);
}

namespace
{
// Prepares `pipeline` on the run's first volume (TR 2 s), then processes every volume in
// order with a map asked for each; `each` gets the volume's index and its processing.
void ProcessEveryVolume(
  SessionPipeline& pipeline, const SimulatedRun& run, const std::function<void(int, const VolumeProcessing&)>& each)
{
  AcquiredVolume first;
  first.volume = run.run.volumes[0];
  first.trSeconds = 2.0;
  pipeline.Prepare(first);
  for (int t = 0; t < static_cast<int>(run.run.volumes.size()); ++t)
  {
    AcquiredVolume v = first;
    v.index = t;
    v.volume = run.run.volumes[t];
    each(t, pipeline.Process(v, true));
  }
}
} // namespace

TEST(SessionPipeline, GlowsOnceTheWindowIsFullWhereTheActivationIs)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  NEUROGLOW_REQUIRE_DATA(DataFile("aal.nii.gz"));
  const SimulationSettings sim = SteadyMotorSettings(44, 3.0); // 40 s period, TR 2 s
  const SimulatedRun run = MotorRun(sim);
  SessionSettings settings = Settings(false); // the default threshold: FDR q 0.05
  settings.activity.windowS = 80.0;           // 40 volumes
  settings.activity.design = sim.design;
  SessionPipeline pipeline(settings);
  int firstGlow = -1;
  ProcessEveryVolume(pipeline, run, [&](int t, const VolumeProcessing& p) {
    if (!p.mapComputed)
    {
      return;
    }
    // Shown voxels outside the activation (the truth, in volume 0's pose) within the brain.
    long noise = 0, brain = 0, active = 0, activeShown = 0;
    const auto& shown = pipeline.LatestShown()->Data();
    for (std::size_t n = 0; n < shown.size(); ++n)
    {
      const float truth = run.activation.Data()[n];
      if (truth > 0.5f)
      {
        ++active;
        activeShown += shown[n] != 0.0f;
      }
      else if (truth == 0.0f && pipeline.BrainMask()[n])
      {
        ++brain;
        noise += shown[n] != 0.0f;
      }
    }
    EXPECT_LT(static_cast<double>(noise), 0.01 * brain) << "volume " << t << ", threshold " << p.showThreshold;
    EXPECT_EQ(p.windowFull, t >= 39);
    if (!p.windowFull)
    {
      EXPECT_EQ(p.shownVoxels, 0) << "volume " << t << ": a glow before the window is full";
    }
    // At CNR 3, q 0.05 shows over 10% of this partly covered activation at 40 volumes (at
    // CNR 2 about 9%, where rho 0.9, the default before FDR, showed more than 10%).
    if (activeShown > 0.1 * active && firstGlow < 0)
    {
      firstGlow = t;
    }
  });
  EXPECT_EQ(firstGlow, 39) << "the activation glows from the first full window";
}

namespace
{
// The exact map's p-values over the brain mask: what Benjamini-Hochberg tests.
std::vector<double> BrainPValues(const ActivityMap& exact, const std::vector<unsigned char>& mask)
{
  std::vector<double> tested;
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    if (mask[v])
    {
      tested.push_back(exact.pvalue.Data()[v]);
    }
  }
  return tested;
}

// Shown exactly where the exact map passes `threshold`; the level grows with the statistic.
void ExpectTheGlowWhereTheExactMapPassesGradedByTheStatistic(
  const SessionPipeline& pipeline, const ActivityMap& exact, double threshold, const VolumeProcessing& last)
{
  const auto& mask = pipeline.BrainMask();
  const auto& shown = pipeline.LatestShown()->Data();
  std::vector<std::pair<float, float>> graded; // (statistic, level)
  for (std::size_t v = 0; v < shown.size(); ++v)
  {
    const bool passes = mask[v] && exact.value.Data()[v] > 0.0f && exact.pvalue.Data()[v] <= threshold;
    ASSERT_EQ(shown[v] > 0.0f, passes) << "voxel " << v;
    if (passes)
    {
      EXPECT_GE(shown[v], GlowFloor);
      EXPECT_LE(shown[v], 1.0f);
      graded.emplace_back(exact.value.Data()[v], shown[v]);
    }
  }
  ASSERT_EQ(static_cast<long>(graded.size()), last.shownVoxels);
  std::sort(graded.begin(), graded.end());
  for (std::size_t n = 1; n < graded.size(); ++n)
  {
    EXPECT_GE(graded[n].second, graded[n - 1].second);
  }
  EXPECT_FLOAT_EQ(graded.front().first, static_cast<float>(last.showThreshold));
  EXPECT_GT(graded.back().second - graded.front().second, 0.2f) << "a stronger activation glows brighter";
}

// The panel's legend: the rule, the threshold and the scale.
void ExpectTheLegendSaysTheRuleTheThresholdAndTheScale(const SessionPipeline& pipeline, const VolumeProcessing& last)
{
  const std::string legend = pipeline.GlowLegend(last);
  EXPECT_NE(
    legend.find("Glow: " + std::to_string(last.shownVoxels) + " voxels where FDR q 0.05 (p <= "), std::string::npos)
    << legend;
  EXPECT_NE(legend.find("white at 1"), std::string::npos) << legend;
}

// The whole run: every processed volume, exported as the main result.
void ExpectTheWholeRunExportedAsTheMainResult(const SessionPipeline& pipeline, const SimulationSettings& sim)
{
  ScratchDir scratch;
  std::vector<std::string> problems;
  const auto written = WriteSessionExports(scratch.Get().string(), pipeline, {}, sim.design, 112.0, problems);
  EXPECT_TRUE(problems.empty()) << ::testing::PrintToString(problems);
  for (const char* name : { "activity_whole_run.nii.gz", "pvalue_whole_run.nii.gz", "activity.nii.gz", "maps.json" })
  {
    EXPECT_NE(std::find(written.begin(), written.end(), name), written.end()) << name;
  }
  const nlohmann::json maps = nlohmann::json::parse(std::ifstream(scratch.File("maps.json")));
  EXPECT_EQ(maps["main"], "activity_whole_run.nii.gz");
  EXPECT_EQ(maps["activity_whole_run.nii.gz"]["volumes"], sim.volumes);
  EXPECT_EQ(maps["activity.nii.gz"]["volumes"], 40);
  const Volume wholeRun = ReadNiftiVolume(scratch.File("activity_whole_run.nii.gz"));
  EXPECT_EQ(wholeRun.Data(), pipeline.WholeRunMap(false)->value.Data());
}
} // namespace

// The live glow: thresholded by Benjamini-Hochberg at q 0.05 (the default) over the exact
// map, though the live map solves only the voxels that could pass; graded by the statistic;
// and the whole-run map beside it in the exports, labelled.
TEST(SessionPipeline, GlowsWhereFdrPassesGradedByTheStatisticAndExportsTheWholeRun)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  NEUROGLOW_REQUIRE_DATA(DataFile("aal.nii.gz"));
  const SimulationSettings sim = SteadyMotorSettings(56, 2.0);
  const SimulatedRun run = MotorRun(sim);
  SessionSettings settings = Settings(false);
  settings.activity.windowS = 80.0;
  settings.activity.design = sim.design;
  settings.glowThreshold = { ThresholdKind::Fdr, 0.05 };
  SessionPipeline pipeline(settings);
  VolumeProcessing last;
  ProcessEveryVolume(pipeline, run, [&](int, const VolumeProcessing& p) { last = p; });
  ASSERT_TRUE(last.mapComputed && last.windowFull);
  const ActivityMap exact = *pipeline.Map(true);
  const double threshold = FdrThreshold(BrainPValues(exact, pipeline.BrainMask()), 0.05);
  ASSERT_GT(threshold, 0.0);
  EXPECT_DOUBLE_EQ(last.fdrThreshold, threshold) << "the bounds leave Benjamini-Hochberg's threshold as it is";
  EXPECT_GT(pipeline.LatestMap()->boundedVoxels, 0) << "and save solving voxels that cannot pass";
  ASSERT_NO_FATAL_FAILURE(ExpectTheGlowWhereTheExactMapPassesGradedByTheStatistic(pipeline, exact, threshold, last));
  ExpectTheLegendSaysTheRuleTheThresholdAndTheScale(pipeline, last);
  ExpectTheWholeRunExportedAsTheMainResult(pipeline, sim);
}

// Censoring: two sudden 3 mm moves (FD far above 0.9 mm) are corrected and in the QA but left
// out of the window and the whole-run map; without censoring they are in.
TEST(SessionPipeline, RegressesItsOwnMotionEstimatesOutOfTheWindowAndTheWholeRun)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  NEUROGLOW_REQUIRE_DATA(DataFile("aal.nii.gz"));
  const SimulationSettings sim = SteadyMotorSettings(44, 3.0); // moves on all six axes
  const SimulatedRun run = MotorRun(sim);
  SessionSettings settings = Settings(false);
  settings.activity.windowS = 80.0;
  settings.activity.design = sim.design;
  settings.activity.motionRegressors = true;
  SessionPipeline pipeline(settings);
  int maps = 0;
  ProcessEveryVolume(pipeline, run, [&](int, const VolumeProcessing& p) { maps += p.mapComputed; });
  EXPECT_GT(maps, 0);
  ASSERT_NE(pipeline.LatestMap(), nullptr);
  EXPECT_EQ(pipeline.LatestMap()->nuisanceRank, 6) << "the estimates of all six axes, in the window";
  const auto wholeRun = pipeline.WholeRunMap(false);
  ASSERT_TRUE(wholeRun.has_value());
  EXPECT_EQ(wholeRun->nuisanceRank, 6) << "and in the whole run";
  // The activation stands out of the brain's noise in the whole-run map (the simulator's
  // slow motion shares the task's band, so regressing it costs some of the activation).
  double active = 0.0, noise = 0.0;
  long activeCount = 0, noiseCount = 0;
  for (std::size_t n = 0; n < wholeRun->value.Data().size(); ++n)
  {
    const float truth = run.activation.Data()[n];
    if (truth > 0.5f)
    {
      active += wholeRun->value.Data()[n];
      ++activeCount;
    }
    else if (truth == 0.0f && pipeline.BrainMask()[n])
    {
      noise += std::abs(wholeRun->value.Data()[n]);
      ++noiseCount;
    }
  }
  EXPECT_GT(active / activeCount, 1.2 * noise / noiseCount)
    << "mean rho of the activation " << active / activeCount << ", mean |rho| of the rest " << noise / noiseCount;
}

TEST(SessionPipeline, CensoringLeavesSuddenMovesOutOfTheMaps)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  const SimulatedRun sim = SimulatedEpiRun(20, 0.0, 0.0, 9);
  Eigen::Matrix4d jump = Eigen::Matrix4d::Identity();
  jump(0, 3) = 3.0; // mm
  for (bool censor : { true, false })
  {
    SessionSettings settings = Settings(false);
    settings.censorHighMotion = censor;
    SessionPipeline pipeline(settings);
    AcquiredVolume first;
    first.volume = sim.run.volumes[0];
    first.trSeconds = 2.0;
    pipeline.Prepare(first);
    long censored = 0, highMotion = 0;
    for (int t = 0; t < 20; ++t)
    {
      AcquiredVolume v = first;
      v.index = t;
      v.volume = t == 8 || t == 14 ? Realign(sim.run.volumes[t], jump) : sim.run.volumes[t];
      const VolumeProcessing p = pipeline.Process(v, false);
      EXPECT_TRUE(p.processed);
      censored += p.censored;
      highMotion += p.quality.highMotion;
    }
    // FD is high into and out of each move: 4 volumes.
    EXPECT_EQ(highMotion, 4);
    EXPECT_EQ(censored, censor ? 4 : 0);
    EXPECT_EQ(pipeline.WholeRunVolumes(), censor ? 16 : 20);
    EXPECT_EQ(pipeline.Quality().Volumes().size(), 20u) << "every volume is in the QA";
  }
}

// A backlog beyond SessionSettings::queuedInMemory waits as its recorded files, and a
// session stopped half-way and resumed on its source continues its recording; either way
// every motion estimate and the final map equal those of an uninterrupted session.
TEST(LiveSession, KeepsItsBacklogOnDiskAndResumesToTheResultsOfAnUninterruptedSession)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  const SimulatedRun sim = SimulatedEpiRun(24, 1.0, 1.0, 5);
  WriteNifti(scratch.File("run.nii.gz"), sim.run);
  VolumeSeries half = sim.run;
  half.volumes.resize(12);
  WriteNifti(scratch.File("half.nii.gz"), half);

  struct Outcome
  {
    std::shared_ptr<const SessionStatus> status;
    long mostOnDisk = 0;
  };
  auto run = [&](std::size_t inMemory, const std::string& file, const std::string& out, RecordingStart start) {
    SessionSettings settings = Settings(false);
    settings.queuedInMemory = inMemory;
    LiveSession session(settings, "replay:" + scratch.File(file) + "?speed=0", out, start);
    session.Start();
    Outcome o;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!session.Drained() && std::chrono::steady_clock::now() < until)
    {
      o.mostOnDisk = std::max(o.mostOnDisk, session.Status()->queuedOnDisk);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    session.Stop();
    o.status = session.Status();
    return o;
  };
  const Outcome reference = run(1000, "run.nii.gz", scratch.File("reference"), RecordingStart::New);
  const Outcome bounded = run(2, "run.nii.gz", scratch.File("bounded"), RecordingStart::New);
  run(1000, "half.nii.gz", scratch.File("resumed"), RecordingStart::New);
  const Outcome resumed = run(1000, "run.nii.gz", scratch.File("resumed"), RecordingStart::Resume);

  EXPECT_EQ(reference.mostOnDisk, 0);
  EXPECT_GE(bounded.mostOnDisk, 10) << "of the 24 volumes recorded at once, most wait on disk";
  EXPECT_EQ(resumed.status->refilled, 12);
  EXPECT_EQ(resumed.status->received, 12); // the source's first 12 were recorded already
  EXPECT_EQ(resumed.status->recorded, 24);
  const auto truth = ReadMotionTsv(scratch.File("reference") + "/motion.tsv");
  ASSERT_EQ(truth.size(), 24u);
  for (const char* name : { "bounded", "resumed" })
  {
    const Outcome& o = std::string(name) == "bounded" ? bounded : resumed;
    EXPECT_EQ(o.status->processed, 24) << name;
    EXPECT_EQ(o.status->skipped, 0) << name;
    const auto motion = ReadMotionTsv(scratch.File(name) + "/motion.tsv");
    ASSERT_EQ(motion.size(), 24u) << name;
    for (std::size_t t = 0; t < 24; ++t)
    {
      EXPECT_TRUE(motion[t].isApprox(truth[t], 1e-9)) << name << " volume " << t;
    }
    ASSERT_TRUE(o.status->map) << name;
    EXPECT_EQ(o.status->map->value.Data(), reference.status->map->value.Data()) << name;
  }
}

// A waiting volume kept as its recorded file is checked when it is read back: changed on
// disk meanwhile, it is reported and skipped, and the session goes on with the others.
TEST(LiveSession, ReportsAndSkipsAQueuedVolumeWhoseRecordedFileChangedOnDisk)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  const SimulatedRun sim = SimulatedEpiRun(24, 1.0, 1.0, 5);
  WriteNifti(scratch.File("run.nii.gz"), sim.run);
  SessionSettings settings = Settings(false);
  settings.queuedInMemory = 0; // every waiting volume waits as its file
  const std::string out = scratch.File("s");
  LiveSession session(settings, "replay:" + scratch.File("run.nii.gz") + "?speed=0", out);
  session.Start();
  // All 24 are recorded within a fraction of a second; the co-registration before the first
  // is processed takes seconds, so the last one is still waiting when it is changed.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (session.Status()->recorded < 24 && std::chrono::steady_clock::now() < until)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(session.Status()->recorded, 24);
  ASSERT_LT(session.Status()->processed, 23) << "the last volume was processed before it could be changed";
  const std::string last = out + "/recording/vol_000023.nii";
  Volume changed = ReadNiftiVolume(last);
  changed.Data()[0] += 1.0f;
  WriteNifti(last, changed);
  ASSERT_TRUE(WaitUntilDrained(session, 120.0));
  session.Stop();
  const auto status = session.Status();
  EXPECT_EQ(status->processed, 23);
  EXPECT_EQ(status->skipped, 1);
  EXPECT_TRUE(Logged(*status, "acquisition 23 cannot be read back")) << "the log says which and why";
  EXPECT_TRUE(Logged(*status, "SHA-256"));
}

// The run's quality: DVARS finds a spike the motion estimate cannot see, FD marks the volumes
// to censor, the global signal follows a drift, and tSNR is the voxels' mean over their noise.
TEST(RunQuality, AJumpToANewLevelIsFlaggedTwiceNotForEver)
{
  Geometry g;
  g.dims = { 16, 16, 8 };
  std::mt19937 random(4);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  RunQuality quality(0.9);
  for (int t = 0; t < 30; ++t)
  {
    Volume v(g);
    for (float& x : v.Data())
    {
      // From volume 12 on the whole signal sits 5% higher (the head stayed where it jumped).
      x = (t >= 12 ? 1050.0f : 1000.0f) + 10.0f * noise(random);
    }
    const VolumeQuality& q = quality.Add(t, 2.0 * t, v, 0.1);
    // The jump, and the volume after it (still far from the level before); then no more.
    EXPECT_EQ(q.spike, t == 12 || t == 13) << "volume " << t << ", DVARS " << q.dvarsPercent;
  }
  EXPECT_EQ(quality.Summary()["spikes"], 2);
}

TEST(RunQuality, FlagsASpikeAndHighMotionAndMeasuresTsnr)
{
  Geometry g;
  g.dims = { 24, 24, 12 };
  g.spacing = { 3.0, 3.0, 3.0 };
  std::mt19937 random(3);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  RunQuality quality(0.9);
  const int volumes = 30;
  for (int t = 0; t < volumes; ++t)
  {
    Volume v(g);
    for (int k = 0; k < 12; ++k)
      for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i)
        {
          const bool brain = std::abs(i - 12) < 8 && std::abs(j - 12) < 8 && std::abs(k - 6) < 4;
          const float drift = 1.0f + 0.001f * t;                                  // 0.1% per volume
          v.At(i, j, k) = brain ? 1000.0f * drift + 10.0f * noise(random) : 0.0f; // tSNR 100 in the brain
          if (t == 17 && brain && k == 6)
          {
            v.At(i, j, k) += 300.0f; // one bright slice: a spike
          }
        }
    const double fd = t == 22 ? 1.5 : 0.1;
    const VolumeQuality& q = quality.Add(t, 2.0 * t, v, fd);
    EXPECT_EQ(q.spike, t == 17) << "volume " << t << ", DVARS " << q.dvarsPercent;
    EXPECT_EQ(q.highMotion, t == 22) << "volume " << t;
    EXPECT_NEAR(q.globalPercent, 100.0 * (1.0 + 0.001 * t) + (t == 17 ? 300.0 / 7.0 * 100.0 / 1000.0 : 0.0), 0.2)
      << "volume " << t;
  }
  const nlohmann::json summary = quality.Summary();
  EXPECT_EQ(summary["volumes"], volumes);
  EXPECT_EQ(summary["spikes"], 1);
  EXPECT_EQ(summary["censored_fd"], 1);
  EXPECT_NEAR(summary["fd_max_mm"].get<double>(), 1.5, 1e-9);
  // The spike volume adds variance to its slice; elsewhere tSNR is 1000 / 10 (the drift of
  // 3% over the run adds sd 0.87% of the mean: 1 / sqrt(0.01^2 + 0.0087^2) = 75).
  const Volume tsnr = quality.TsnrMap();
  EXPECT_NEAR(tsnr.At(12, 12, 3), 75.0, 10.0);
  EXPECT_LT(tsnr.At(12, 12, 6), 40.0) << "the spike's slice";
  EXPECT_EQ(tsnr.At(1, 1, 1), 0.0f) << "outside the brain";
}
