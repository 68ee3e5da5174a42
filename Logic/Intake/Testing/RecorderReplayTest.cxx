// The recorder and replay: recorded before delivery, in the arrival type, SHA-256 in the log;
// a recorded session replays bit for bit; damage to a recording is found, not passed on.
#include "InputError.h"
#include "IntakeFixtures.h"
#include "NiftiIO.h"
#include "Recorder.h"
#include "ReplaySource.h"
#include "TestData.h"
#include "VoxelDigest.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

using namespace neuroglow;
using namespace neuroglow::testing;
namespace fs = std::filesystem;

namespace
{
// Checks, at the moment a volume is passed on, that its file is already on disk.
class ChecksFileFirst final : public VolumeSink
{
public:
  explicit ChecksFileFirst(std::string folder)
    : Folder(std::move(folder))
  {
  }
  void Deliver(AcquiredVolume volume) override
  {
    char name[64];
    std::snprintf(name, sizeof(name), "vol_%06ld.nii", volume.index);
    this->OnDiskFirst = this->OnDiskFirst && fs::exists(fs::path(this->Folder) / name);
    this->Volumes.push_back(std::move(volume));
  }
  void Report(LogLevel, const std::string& m) override { this->Lines.push_back(m); }
  std::string Folder;
  bool OnDiskFirst = true;
  std::vector<AcquiredVolume> Volumes;
  std::vector<std::string> Lines;
};

AcquiredVolume Acquired(long index, float base, const std::string& type)
{
  AcquiredVolume v;
  v.index = index;
  v.volume = PatternVolume(9, 8, 7, base);
  v.storedType = type;
  v.series = "epi";
  v.trSeconds = 2.0;
  v.arrival = std::chrono::steady_clock::now();
  return v;
}

std::vector<nlohmann::json> LogLines(const std::string& folder)
{
  std::ifstream in((fs::path(folder) / SessionLogName).string());
  std::vector<nlohmann::json> lines;
  for (std::string text; std::getline(in, text);)
  {
    lines.push_back(nlohmann::json::parse(text));
  }
  return lines;
}
} // namespace

TEST(Recorder, WritesEachVolumeInItsOwnTypeBeforePassingItOn)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  ChecksFileFirst next(session);
  {
    Recorder recorder(session, "test:source", next);
    recorder.Deliver(Acquired(3, 0.0f, "int16"));
    recorder.Deliver(Acquired(4, -5.0f, "int16"));
    recorder.Deliver(Acquired(5, 0.25f, "int16")); // 0.25 + integers: kept as float32, exactly
    recorder.Report(LogLevel::Warning, "a test line");
    EXPECT_EQ(recorder.Recorded(), 3u);
  }
  EXPECT_TRUE(next.OnDiskFirst);
  ASSERT_EQ(next.Volumes.size(), 3u);
  EXPECT_EQ(ReadNifti(scratch.File("session/vol_000003.nii")).storedType, "int16");
  EXPECT_EQ(ReadNifti(scratch.File("session/vol_000005.nii")).storedType, "float32");
  const auto lines = LogLines(session);
  ASSERT_EQ(lines.size(), 5u); // start, 3 volumes, 1 log line
  EXPECT_EQ(lines[0]["event"], "start");
  EXPECT_EQ(lines[1]["index"], 3);
  EXPECT_EQ(lines[1]["sha256"], VoxelSha256(PatternVolume(9, 8, 7, 0.0f)));
  EXPECT_EQ(lines[4]["message"], "a test line");
  for (const auto& entry : fs::directory_iterator(session))
  {
    EXPECT_NE(entry.path().filename().string().rfind(".tmp", 0), 0u) << "temp file left: " << entry.path();
  }
}

TEST(Recorder, NeverOverwritesASession)
{
  ScratchDir scratch;
  ChecksFileFirst next(scratch.File("s"));
  {
    Recorder first(scratch.File("s"), "x", next);
  }
  EXPECT_THROW(Recorder(scratch.File("s"), "x", next), InputError);
}

TEST(Recorder, ReportsAVolumeItCannotRecordAndStillPassesItOn)
{
  ScratchDir scratch;
  ChecksFileFirst next(scratch.File("s"));
  Recorder recorder(scratch.File("s"), "x", next);
  recorder.Deliver(Acquired(1, 0.0f, "int16"));
  recorder.Deliver(Acquired(1, 0.0f, "int16")); // the same acquisition twice: the file exists
  EXPECT_EQ(recorder.Recorded(), 1u);
  EXPECT_EQ(recorder.Failed(), 1u);
  ASSERT_EQ(next.Volumes.size(), 2u);
  ASSERT_FALSE(next.Lines.empty());
  EXPECT_NE(next.Lines.back().find("NOT RECORDED"), std::string::npos);
}

TEST(ReplaySource, ReplaysARecordedSessionBitForBitAndFindsDamage)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  {
    ChecksFileFirst next(session);
    Recorder recorder(session, "test", next);
    for (long i = 0; i < 4; ++i)
    {
      recorder.Deliver(Acquired(10 + i, 50.0f * i, i == 2 ? "float32" : "uint16"));
    }
  }
  {
    CollectingSink sink;
    ReplaySource replay(SourceUri::Parse("replay:" + session + "?speed=0"));
    replay.Start(sink);
    ASSERT_TRUE(sink.WaitFor(4, 10.0));
    replay.Stop();
    EXPECT_TRUE(replay.Finished());
    const auto volumes = sink.Volumes();
    for (long i = 0; i < 4; ++i)
    {
      EXPECT_EQ(volumes[i].index, 10 + i);
      EXPECT_EQ(volumes[i].volume.Data(), PatternVolume(9, 8, 7, 50.0f * i).Data());
      EXPECT_EQ(volumes[i].trSeconds, 2.0);
    }
  }
  // Damage: one recorded file altered, and a crash's half line at the end of the log.
  Volume altered = ReadNiftiVolume(scratch.File("session/vol_000011.nii"));
  altered.Data()[5] += 1.0f;
  fs::remove(scratch.File("session/vol_000011.nii"));
  WriteNifti(scratch.File("session/vol_000011.nii"), altered, "uint16");
  std::ofstream(scratch.File("session/session.jsonl"), std::ios::app) << "{\"event\":\"volume\",\"ind";
  CollectingSink sink;
  ReplaySource replay(SourceUri::Parse("replay:" + session + "?speed=0"));
  replay.Start(sink);
  ASSERT_TRUE(sink.WaitForMessage("SHA-256", 10.0));
  ASSERT_TRUE(sink.WaitFor(3, 10.0));
  replay.Stop();
  EXPECT_EQ(sink.Volumes().size(), 3u);
  EXPECT_EQ(sink.CountMessages("line 6 is not a complete volume entry"), 1u);
}

TEST(ReplaySource, PacesA4DFileAtItsTrTimesTheSpeed)
{
  ScratchDir scratch;
  VolumeSeries series;
  series.trSeconds = 2.0;
  for (int t = 0; t < 4; ++t)
  {
    series.volumes.push_back(PatternVolume(6, 6, 4, 10.0f * t));
  }
  series.geometry = series.volumes.front().GetGeometry();
  WriteNifti(scratch.File("run.nii.gz"), series);
  CollectingSink sink;
  ReplaySource replay(SourceUri::Parse("replay:" + scratch.File("run.nii.gz") + "?speed=10"));
  replay.Start(sink);
  ASSERT_TRUE(sink.WaitFor(4, 10.0));
  replay.Stop();
  const auto volumes = sink.Volumes();
  const double span = std::chrono::duration<double>(volumes[3].arrival - volumes[0].arrival).count();
  EXPECT_NEAR(span, 3 * 2.0 / 10, 0.1); // three TRs of 2 s at 10x
  EXPECT_EQ(volumes[2].volume.Data(), series.volumes[2].Data());
  EXPECT_THROW(ReplaySource(SourceUri::Parse("replay:" + scratch.File("none.nii.gz"))), InputError);
  EXPECT_THROW(ReplaySource(SourceUri::Parse("replay:" + scratch.File("run.nii.gz") + "?speed=fast")), InputError);
}

TEST(SourceUri, ParsesTheThreeKindsAndRefusesOthers)
{
  const SourceUri folder = SourceUri::Parse("folder:/data/export?poll=1&gap_wait=0.5");
  EXPECT_EQ(folder.scheme, "folder");
  EXPECT_EQ(folder.target, "/data/export");
  EXPECT_EQ(folder.Number("gap_wait", 0), 0.5);
  EXPECT_EQ(SourceUri::Parse("igtl://127.0.0.1:18944").target, "127.0.0.1:18944");
  EXPECT_THROW(SourceUri::Parse("http://scanner"), InputError);
  EXPECT_THROW(SourceUri::Parse("/just/a/path"), InputError);
  EXPECT_THROW(SourceUri::Parse("folder:"), InputError);
  EXPECT_THROW(SourceUri::Parse("folder:/x?novalue"), InputError);
  EXPECT_THROW(OpenSource("igtl:127.0.0.1"), InputError);
}

TEST(Recorder, NamesFromTheSourceAreDataNeverPathsAndStrayBytesCostNoLogLine)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  ChecksFileFirst next(session);
  {
    Recorder recorder(session, "igtl://127.0.0.1:18944", next);
    AcquiredVolume hostile = Acquired(7, 0.0f, "int16");
    hostile.series = "../../escape"; // an IGTL device name, a DICOM SeriesInstanceUID
    hostile.origin = "/etc/passwd";
    recorder.Deliver(hostile);
    AcquiredVolume stray = Acquired(8, 1.0f, "int16");
    stray.series = "epi\xff\xfe\"}\n";  // not UTF-8, quotes and a newline
    stray.origin = "/data/vol\x80.dcm"; // Linux file names are bytes
    recorder.Deliver(stray);
    recorder.Report(LogLevel::Warning, "refused /data/\xc3(.dcm"); // a message quoting such a name
    EXPECT_EQ(recorder.Recorded(), 2u);
    EXPECT_EQ(recorder.Failed(), 0u);
  }
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(session))
  {
    names.insert(entry.path().filename().string());
  }
  EXPECT_EQ(names, (std::set<std::string>{ "vol_000007.nii", "vol_000008.nii", SessionLogName }));
  EXPECT_EQ(std::distance(fs::directory_iterator(scratch.Get()), fs::directory_iterator{}), 1); // "session" only
  const auto lines = LogLines(session);                                                         // every line valid JSON
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[1]["series"], "../../escape");
  EXPECT_EQ(lines[2]["series"].get<std::string>().rfind("epi", 0), 0u);
  EXPECT_EQ(lines[3]["event"], "log");
  std::vector<std::string> notes;
  EXPECT_EQ(ReadSessionLog(session, notes).size(), 2u); // and it replays
  EXPECT_TRUE(notes.empty()) << ::testing::PrintToString(notes);
}

TEST(ReadSessionLog, RefusesAFileNameThatLeavesTheRecording)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  ChecksFileFirst next(session);
  {
    Recorder recorder(session, "test:source", next);
    recorder.Deliver(Acquired(0, 0.0f, "int16"));
  }
  WriteNifti(scratch.File("outside.nii"), PatternVolume(9, 8, 7, 5.0f));
  const std::string logPath = (fs::path(session) / SessionLogName).string();
  std::ifstream original(logPath);
  const std::string genuine((std::istreambuf_iterator<char>(original)), {});
  original.close();
  for (const std::string& hostile :
    { std::string("../outside.nii"), scratch.File("outside.nii"), std::string("a/../../outside.nii") })
  {
    std::ofstream log(logPath, std::ios::trunc); // the genuine log, then one edited line
    log << genuine << nlohmann::json({ { "event", "volume" }, { "index", 1 }, { "file", hostile } }).dump() << "\n";
    log.close();
    std::vector<std::string> notes;
    const auto volumes = ReadSessionLog(session, notes);
    EXPECT_EQ(volumes.size(), 1u) << hostile; // the genuine one, then the log stops
    ASSERT_EQ(notes.size(), 1u) << hostile;
    EXPECT_NE(notes[0].find("not a plain name"), std::string::npos) << notes[0];
  }
}

// A crash leaves: a torn last log line, a hidden temporary file of an unfinished write, and a
// complete file whose line was not written yet. A resume repairs each, says what it did in
// its resume line, and goes on without taking a recorded volume twice.
TEST(Recorder, ResumesAKilledRecordingRepairingWhatTheKillLeft)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  ChecksFileFirst first(session);
  {
    Recorder recorder(session, "test:source", first);
    for (long i = 0; i < 3; ++i)
    {
      recorder.Deliver(Acquired(i, 10.0f * i, "int16"));
    }
  }
  // What a kill can leave: vol 3 renamed but not logged, vol 4 half written, a torn line.
  WriteNifti((fs::path(session) / "vol_000003.nii").string(), Acquired(3, 30.0f, "int16").volume, "int16");
  WriteBytes((fs::path(session) / ".tmp-vol_000004.nii").string(), "half", 4);
  const std::string torn = R"({"event":"volume","index":4,"fi)";
  WriteBytes((fs::path(session) / SessionLogName).string(), torn.data(), torn.size(), true);

  ChecksFileFirst next(session);
  {
    Recorder recorder(session, "test:source", next, RecordingStart::Resume);
    ASSERT_EQ(recorder.RecordedBefore().size(), 4u);
    EXPECT_TRUE(recorder.RecordedBefore().back().recovered);
    EXPECT_EQ(recorder.RecordedBefore().back().sha256, VoxelSha256(Acquired(3, 30.0f, "int16").volume));
    EXPECT_EQ(recorder.Recorded(), 4u);
    recorder.Deliver(Acquired(2, 20.0f, "int16")); // the source starts over: already recorded
    recorder.Deliver(Acquired(3, 30.0f, "int16"));
    recorder.Deliver(Acquired(4, 40.0f, "int16")); // new
    EXPECT_EQ(recorder.Recorded(), 5u);
  }
  ASSERT_EQ(next.Volumes.size(), 1u);
  EXPECT_EQ(next.Volumes[0].index, 4);
  EXPECT_EQ(next.Volumes[0].recordedFile, (fs::path(session) / "vol_000004.nii").string());
  EXPECT_EQ(std::count_if(next.Lines.begin(), next.Lines.end(),
              [](const std::string& l) { return l.find("not taken again") != std::string::npos; }),
    1);
  EXPECT_FALSE(fs::exists(fs::path(session) / ".tmp-vol_000004.nii"));

  const auto lines = LogLines(session); // parses every line: the torn one is gone
  const auto resume = std::find_if(lines.begin(), lines.end(), [](const auto& l) { return l["event"] == "resume"; });
  ASSERT_NE(resume, lines.end());
  EXPECT_EQ((*resume)["torn_line_cut_off"], torn);
  EXPECT_EQ((*resume)["incomplete_files_removed"], 1);
  EXPECT_EQ((*resume)["unlogged_files_recovered"], 1);
  std::vector<std::string> notes;
  const auto volumes = ReadSessionLog(session, notes);
  EXPECT_TRUE(notes.empty());
  ASSERT_EQ(volumes.size(), 5u);
  for (long i = 0; i < 5; ++i)
  {
    EXPECT_EQ(volumes[i].index, i);
    EXPECT_EQ(ReadNiftiVolume((fs::path(session) / volumes[i].file).string()).Data(),
      Acquired(i, 10.0f * i, "int16").volume.Data());
  }
}

// IGTL numbers volumes by arrival: after a restart its indices start again with new voxels.
TEST(Recorder, NumbersOnAfterTheRecordingWhenTheSourceCountsAgainFromTheStart)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  ChecksFileFirst first(session);
  {
    Recorder recorder(session, "igtl", first);
    recorder.Deliver(Acquired(1, 1.0f, "int16"));
    recorder.Deliver(Acquired(2, 2.0f, "int16"));
  }
  ChecksFileFirst next(session);
  {
    Recorder recorder(session, "igtl", next, RecordingStart::Resume);
    recorder.Deliver(Acquired(1, 3.0f, "int16"));
    recorder.Deliver(Acquired(2, 4.0f, "int16"));
  }
  ASSERT_EQ(next.Volumes.size(), 2u);
  EXPECT_EQ(next.Volumes[0].index, 3);
  EXPECT_EQ(next.Volumes[1].index, 4);
  EXPECT_EQ(
    ReadNiftiVolume((fs::path(session) / "vol_000004.nii").string()).Data(), Acquired(0, 4.0f, "int16").volume.Data());
  EXPECT_NE(next.Lines.at(0).find("from the start again"), std::string::npos) << next.Lines.at(0);
}

TEST(Recorder, RefusesToResumeNothingOrALogDamagedBeforeItsEnd)
{
  ScratchDir scratch;
  ChecksFileFirst next(scratch.File("none"));
  EXPECT_THROW(Recorder(scratch.File("none"), "x", next, RecordingStart::Resume), InputError);
  EXPECT_FALSE(fs::exists(scratch.File("none"))); // a failed resume makes no folder
  const std::string session = scratch.File("session");
  {
    Recorder recorder(session, "x", next);
    recorder.Deliver(Acquired(0, 0.0f, "int16"));
  }
  const std::string log = (fs::path(session) / SessionLogName).string();
  const std::vector<char> bytes = FileBytes(log);
  std::string text(bytes.begin(), bytes.end());
  text.insert(text.find('\n') + 1, "{broken\n"); // a broken line that is not the last
  WriteBytes(log, text.data(), text.size());
  try
  {
    Recorder recorder(session, "x", next, RecordingStart::Resume);
    FAIL() << "resumed after a damaged line";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("not resumed"), std::string::npos) << e.what();
  }
}

// Found by the session-log fuzz target (Testing/Fuzz/Regressions/session): an index of 3e61
// was converted to long with undefined behaviour. A number that is not an integer in range
// ends the log there with a note, like any damaged line (the fuzz build replays the
// fuzzer's own input under UBSan).
TEST(ReadSessionLog, StopsAtAnIndexThatIsNotAnInteger)
{
  ScratchDir scratch;
  const std::string session = scratch.File("session");
  fs::create_directories(session);
  for (const std::string& index :
    { std::string("3e61"), std::string("1.5"), std::string("18446744073709551615"), std::string("\"7\"") })
  {
    std::ofstream(fs::path(session) / SessionLogName, std::ios::trunc)
      << R"({"event":"volume","index":0,"file":"vol_000000.nii"})"
      << "\n"
      << R"({"event":"volume","index":)" << index << R"(,"file":"vol_000001.nii"})"
      << "\n";
    std::vector<std::string> notes;
    const auto volumes = ReadSessionLog(session, notes);
    EXPECT_EQ(volumes.size(), 1u) << index;
    ASSERT_EQ(notes.size(), 1u) << index;
    EXPECT_NE(notes[0].find("line 2"), std::string::npos) << notes[0];
  }
}
