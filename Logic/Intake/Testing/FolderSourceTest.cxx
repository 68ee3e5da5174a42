// The watched folder on real DICOM (the heudiconv mosaic rewritten per acquisition) and NIfTI:
// shuffled, half-written and renamed files; bad files refused one line each; with inotify and
// with the polling fallback. Every accepted volume goes through the Recorder.
#include "DicomFile.h"
#include "FolderSource.h"
#include "InputError.h"
#include "IntakeFixtures.h"
#include "NiftiIO.h"
#include "Recorder.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

using namespace neuroglow;
using namespace neuroglow::testing;
namespace fs = std::filesystem;

namespace
{
void Pause(int ms)
{
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

// Writes a file the way a slow writer does: the first part, a pause, the rest.
void WriteInTwoParts(const std::string& from, const std::string& to, int pauseMs)
{
  const std::vector<char> bytes = FileBytes(from);
  WriteBytes(to, bytes.data(), bytes.size() / 2);
  Pause(pauseMs);
  WriteBytes(to, bytes.data() + bytes.size() / 2, bytes.size() - bytes.size() / 2, true);
}

std::size_t CountLines(const std::string& path, const std::string& text)
{
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line))
  {
    n += line.find(text) != std::string::npos ? 1 : 0;
  }
  return n;
}

class WatchedFolder : public ::testing::TestWithParam<bool>
{
protected:
  std::string Uri(const std::string& folder) const
  {
    return "folder:" + folder + "?gap_wait=1.5&settle=1" + (GetParam() ? "&poll=1" : "");
  }
};
} // namespace

TEST_P(WatchedFolder, ShuffledAndHalfWrittenMosaicsComeOutInAcquisitionOrderAllRecorded)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  ScratchDir scratch;
  const std::string incoming = scratch.File("export"), staging = scratch.File("staging");
  fs::create_directories(incoming);
  fs::create_directories(staging);
  for (long a = 1; a <= 8; ++a)
  {
    WriteMosaic((fs::path(staging) / ("mosaic" + std::to_string(a) + ".dcm")).string(), a, static_cast<int>(10 * a));
  }
  const Volume reference = ReadDicom(MosaicTemplate()).volumes.front();

  CollectingSink sink;
  Recorder recorder(scratch.File("session"), "test", sink);
  FolderSource source(SourceUri::Parse(this->Uri(incoming)));
  source.Start(recorder);
  auto staged = [&](long a) { return (fs::path(staging) / ("mosaic" + std::to_string(a) + ".dcm")).string(); };
  auto target = [&](
                  long a) { return (fs::path(incoming) / ("001_000006_00000" + std::to_string(a) + ".dcm")).string(); };
  // 3 and 1 first, 2 written slowly in two parts, 5 via a temp name and a rename, then the rest shuffled.
  fs::copy_file(staged(3), target(3));
  fs::copy_file(staged(1), target(1));
  WriteInTwoParts(staged(2), target(2), 300);
  fs::copy_file(staged(5), fs::path(incoming) / ".writing.tmp");
  fs::rename(fs::path(incoming) / ".writing.tmp", target(5));
  for (const long a : { 8, 4, 7, 6 })
  {
    fs::copy_file(staged(a), target(a));
  }
  ASSERT_TRUE(sink.WaitFor(8, 20.0)) << sink.Volumes().size() << " volumes delivered";
  source.Stop();
  const auto volumes = sink.Volumes();
  ASSERT_EQ(volumes.size(), 8u);
  for (std::size_t n = 0; n < volumes.size(); ++n)
  {
    const long a = static_cast<long>(n) + 1;
    EXPECT_EQ(volumes[n].index, a);
    EXPECT_EQ(volumes[n].missingBefore, 0);
    EXPECT_FALSE(volumes[n].late);
    ASSERT_TRUE(volumes[n].volume.GetGeometry().SameGrid(reference.GetGeometry()));
    EXPECT_EQ(volumes[n].volume.At(30, 30, 17), reference.At(30, 30, 17) + 10 * a); // its own pixels
    const std::string recorded = scratch.File("session/vol_00000" + std::to_string(a) + ".nii");
    ASSERT_TRUE(fs::exists(recorded)) << recorded;
    EXPECT_EQ(ReadNiftiVolume(recorded).Data(), volumes[n].volume.Data());
  }
  EXPECT_EQ(recorder.Recorded(), 8u);
  EXPECT_EQ(CountLines(scratch.File("session/session.jsonl"), "\"event\":\"volume\""), 8u);
  EXPECT_EQ(sink.CountMessages("refused"), 0u);
  EXPECT_EQ(sink.CountMessages("missing"), 0u);
}

TEST_P(WatchedFolder, ShuffledAndHalfWrittenNiftiComeOutInOrder)
{
  ScratchDir scratch;
  const std::string incoming = scratch.File("export");
  fs::create_directories(incoming);
  std::vector<std::string> staged;
  for (int t = 0; t < 5; ++t)
  {
    staged.push_back(scratch.File("vol" + std::to_string(t) + ".nii.gz"));
    WriteNifti(staged.back(), PatternVolume(8, 7, 6, 100.0f * t), "int16");
  }
  CollectingSink sink;
  FolderSource source(SourceUri::Parse(this->Uri(incoming)));
  source.Start(sink);
  for (const int t : { 4, 2, 0 })
  {
    fs::copy_file(staged[t], fs::path(incoming) / ("run1_vol000" + std::to_string(t) + ".nii.gz"));
  }
  WriteInTwoParts(staged[1], (fs::path(incoming) / "run1_vol0001.nii.gz").string(), 300);
  WriteInTwoParts(staged[3], (fs::path(incoming) / "run1_vol0003.nii.gz").string(), 300);
  ASSERT_TRUE(sink.WaitFor(5, 20.0));
  source.Stop();
  const auto volumes = sink.Volumes();
  ASSERT_EQ(volumes.size(), 5u);
  for (int t = 0; t < 5; ++t)
  {
    EXPECT_EQ(volumes[t].index, t);
    EXPECT_EQ(volumes[t].storedType, "int16");
    EXPECT_EQ(volumes[t].volume.Data(), PatternVolume(8, 7, 6, 100.0f * t).Data());
  }
  EXPECT_EQ(sink.CountMessages("refused"), 0u);
}

TEST_P(WatchedFolder, RefusesEachBadFileOnceAndLosesNoValidVolume)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  ScratchDir scratch;
  const std::string incoming = scratch.File("export");
  fs::create_directories(incoming);
  auto in = [&](const std::string& name) { return (fs::path(incoming) / name).string(); };
  CollectingSink sink;
  FolderSource source(SourceUri::Parse(this->Uri(incoming)));
  source.Start(sink);

  WriteMosaic(in("a1.dcm"), 1);
  ASSERT_TRUE(sink.WaitFor(1, 10.0));
  WriteMosaic(in("a2.dcm"), 2);
  // A file cut short for good, junk, another series, a duplicate, a dimension change, a gap.
  const std::vector<char> bytes = FileBytes(in("a2.dcm"));
  WriteBytes(in("cut.dcm"), bytes.data(), bytes.size() / 3);
  WriteBytes(in("junk.dcm"), std::string(5000, 'j').data(), 5000);
  WriteNifti(scratch.File("whole.nii.gz"), PatternVolume(8, 8, 8, 0.0f));
  const std::vector<char> nifti = FileBytes(scratch.File("whole.nii.gz"));
  WriteBytes(in("vol_0009.nii.gz"), nifti.data(), nifti.size() / 2);
  WriteMosaic(in("other.dcm"), 3, 0, "1.2.3.4.5.6.7");
  WriteMosaic(in("a2-again.dcm"), 2);
  WriteNifti(in("vol_0003.nii"), PatternVolume(8, 8, 8, 0.0f));
  WriteMosaic(in("a5.dcm"), 5); // 3 and 4 never come
  ASSERT_TRUE(sink.WaitFor(3, 10.0));
  ASSERT_TRUE(sink.WaitForMessage("cut.dcm", 10.0));
  ASSERT_TRUE(sink.WaitForMessage("junk.dcm", 10.0));
  ASSERT_TRUE(sink.WaitForMessage("vol_0009.nii.gz", 10.0));
  Pause(1500); // long enough for any second report to appear
  source.Stop();

  const auto volumes = sink.Volumes();
  ASSERT_EQ(volumes.size(), 3u);
  EXPECT_EQ(volumes[0].index, 1);
  EXPECT_EQ(volumes[1].index, 2);
  EXPECT_EQ(volumes[2].index, 5);
  EXPECT_EQ(volumes[2].missingBefore, 2);
  EXPECT_EQ(sink.CountMessages("cut.dcm"), 1u);
  EXPECT_EQ(sink.CountMessages("junk.dcm: not a DICOM"), 1u);
  EXPECT_EQ(sink.CountMessages("vol_0009.nii.gz"), 1u); // a truncated NIfTI: refused once
  EXPECT_EQ(sink.CountMessages("other.dcm: another series"), 1u);
  EXPECT_EQ(sink.CountMessages("duplicate of acquisition 2"), 1u);
  EXPECT_EQ(sink.CountMessages("vol_0003.nii: another series"), 1u);
  EXPECT_EQ(sink.CountMessages("missing before 5"), 1u);
}

INSTANTIATE_TEST_SUITE_P(InotifyAndPolling, WatchedFolder, ::testing::Values(false, true),
  [](const ::testing::TestParamInfo<bool>& info) { return info.param ? "Polling" : "Inotify"; });

TEST(FolderSource, RefusesAVolumeWhoseGridChangesMidRun)
{
  ScratchDir scratch;
  CollectingSink sink;
  FolderSource source(SourceUri::Parse("folder:" + scratch.Get().string() + "?gap_wait=0.3"));
  source.Start(sink);
  WriteNifti(scratch.File("v1.nii"), PatternVolume(8, 8, 6, 0.0f));
  ASSERT_TRUE(sink.WaitFor(1, 10.0));
  WriteNifti(scratch.File("v2.nii"), PatternVolume(8, 8, 7, 0.0f)); // one more slice
  WriteNifti(scratch.File("v3.nii"), PatternVolume(8, 8, 6, 1.0f));
  ASSERT_TRUE(sink.WaitFor(2, 10.0));
  ASSERT_TRUE(sink.WaitForMessage("v2.nii: grid 8x8x7", 5.0));
  source.Stop();
  EXPECT_EQ(sink.Volumes().size(), 2u);
  EXPECT_EQ(sink.Volumes()[1].index, 3);
}

TEST(FolderSource, SaysSoWhenTheFolderGoesAndTakesFilesAgainWhenItComesBack)
{
  ScratchDir scratch;
  const std::string folder = scratch.File("export");
  fs::create_directories(folder);
  CollectingSink sink;
  FolderSource source(SourceUri::Parse("folder:" + folder + "?gap_wait=0.2"));
  source.Start(sink);
  WriteNifti(folder + "/v1.nii", PatternVolume(8, 8, 6, 0.0f));
  ASSERT_TRUE(sink.WaitFor(1, 10.0));
  fs::remove_all(folder);
  ASSERT_TRUE(sink.WaitForMessage("the folder was removed", 10.0));
  fs::create_directories(folder);
  WriteNifti(folder + "/v2.nii", PatternVolume(8, 8, 6, 1.0f));
  ASSERT_TRUE(sink.WaitFor(2, 10.0));
  source.Stop();
  EXPECT_EQ(sink.Volumes()[1].index, 2);
  EXPECT_EQ(sink.CountMessages("the folder was removed"), 1u);
}

TEST(FolderSource, RefusesAMissingFolderAndUnknownOptions)
{
  EXPECT_THROW(FolderSource(SourceUri::Parse("folder:/tmp?colour=red")), InputError);
  FolderSource missing(SourceUri::Parse("folder:/no/such/folder"));
  CollectingSink sink;
  EXPECT_THROW(missing.Start(sink), InputError);
}

TEST(FolderSource, TakesTheAcquisitionNumberFromTheFileName)
{
  EXPECT_EQ(IndexFromFileName("run1_vol0042.nii.gz"), 42);
  EXPECT_EQ(IndexFromFileName("001_000007_000042.dcm"), 42);
  EXPECT_EQ(IndexFromFileName("vol7.nii"), 7);
  EXPECT_EQ(IndexFromFileName("volume.nii"), -1);
}
