// The live session end to end on simulated runs from the real Colin27 T1: every volume
// recorded and processed, the exports written, snapshots that never change under the
// reader, and faults (an unusable first volume, the watched folder removed) survived.
#include "IntakeFixtures.h"
#include "LiveSession.h"
#include "NiftiIO.h"
#include "RegistrationTestRuns.h"
#include "SessionExports.h"
#include "TestData.h"
#include "TransformFiles.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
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
  s.activity.windowS = 40.0;
  s.activity.paradigm.periodS = 20.0;
  s.activity.paradigm.taskS = 10.0;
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
         "events.tsv", "fmri_to_t1.txt" })
  {
    EXPECT_TRUE(fs::exists(fs::path(out) / name)) << name;
  }
  EXPECT_EQ(Rows(out + "/motion.par"), 24u);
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

TEST(LiveSession, LightsTheMapWithItsGlowWhenIlluminationIsOn)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2.nii.gz"));
  ScratchDir scratch;
  const SimulatedRun sim = SimulatedEpiRun(16, 0.5, 0.5, 8);
  WriteNifti(scratch.File("run.nii.gz"), sim.run);
  LiveSession session(Settings(true), "replay:" + scratch.File("run.nii.gz") + "?speed=0", scratch.File("s"));
  session.Start();
  ASSERT_TRUE(WaitUntilDrained(session, 180.0));
  session.Stop();
  double glowMs = 0.0;
  for (const auto& line : JsonLines(scratch.File("s/timings.jsonl")))
  {
    if (line.value("map", false))
    {
      glowMs = std::max(glowMs, line["ms"]["illumination"].get<double>());
    }
  }
  EXPECT_GT(glowMs, 0.0) << "no map had its AE updated";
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
  const auto written = WriteSessionExports(scratch.Get().string(), pipeline, {}, restFirst, 90.0, problems);
  EXPECT_NE(std::find(written.begin(), written.end(), "events.tsv"), written.end());
  std::ifstream in(scratch.File("events.tsv"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "onset\tduration\ttrial_type\n0\t20\trest\n20\t20\ttask\n40\t20\trest\n60\t20\ttask\n80\t10\trest\n");
  EXPECT_FALSE(problems.empty()); // no map: said so, not written
}
