// The subject's T1 from NIfTI, an enhanced DICOM file, or a folder holding a classic series
// (copies of a real MR slice moved along its normal with GDCM), and the folders refused.
#include "AnatomyReader.h"
#include "DicomFile.h"
#include "DicomIdentity.h"
#include "InputError.h"
#include "IntakeFixtures.h"
#include "NiftiIO.h"
#include "TestData.h"

#include <gdcmReader.h>
#include <gdcmWriter.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace neuroglow;
using namespace neuroglow::testing;
namespace fs = std::filesystem;

namespace
{
// MR_small.dcm as slice `k` of a series: its ImagePositionPatient moved k x `stepMm` along
// the slice normal (LPS), InstanceNumber `instance`, SeriesInstanceUID `seriesUid`.
void WriteMovedSlice(const std::string& path, int k, double stepMm, long instance, const std::string& seriesUid)
{
  const DicomImage reference = ReadDicom(DataFile("MR_small.dcm"));
  const Geometry& g = reference.volumes.front().GetGeometry();
  const Eigen::Vector3d ras = Eigen::Vector3d(g.origin[0], g.origin[1], g.origin[2]) + k * stepMm * g.direction.col(2);
  gdcm::Reader reader;
  reader.SetFileName(DataFile("MR_small.dcm").c_str());
  ASSERT_TRUE(reader.Read());
  gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  auto set = [&](std::uint16_t group, std::uint16_t element, const gdcm::VR& vr, std::string value) {
    value += value.size() % 2 ? (vr == gdcm::VR::UI ? std::string(1, '\0') : std::string(" ")) : std::string();
    gdcm::DataElement de(gdcm::Tag(group, element));
    de.SetVR(vr);
    de.SetByteValue(value.data(), static_cast<std::uint32_t>(value.size()));
    ds.Replace(de);
  };
  std::ostringstream lps;
  lps.precision(10);
  lps << -ras[0] << "\\" << -ras[1] << "\\" << ras[2]; // RAS mm -> DICOM's LPS
  set(0x0020, 0x0032, gdcm::VR::DS, lps.str());
  set(0x0020, 0x0013, gdcm::VR::IS, std::to_string(instance));
  set(0x0020, 0x000e, gdcm::VR::UI, seriesUid);
  gdcm::Writer writer;
  writer.SetFile(reader.GetFile());
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write());
}

std::string RefusalOf(const std::string& path)
{
  try
  {
    ReadAnatomy(path);
  }
  catch (const InputError& e)
  {
    return e.what();
  }
  return "(not refused)";
}
} // namespace

TEST(ReadAnatomy, ReadsANiftiFileExactlyAsReadNiftiVolumeDoes)
{
  const std::string path = DataFile("ch2.nii.gz");
  NEUROGLOW_REQUIRE_DATA(path);
  const Volume expected = ReadNiftiVolume(path);
  const Volume got = ReadAnatomy(path);
  EXPECT_TRUE(got.GetGeometry().SameGrid(expected.GetGeometry(), 0.0));
  EXPECT_EQ(got.Data(), expected.Data());
  EXPECT_NE(RefusalOf(DataFile("absent.nii.gz")).find("no such file"), std::string::npos);
}

TEST(ReadAnatomy, ReadsAnEnhancedMultiFrameT1AsAFileAndAsItsFolder)
{
  ScratchDir scratch;
  const std::string gz = DataFile("philips_mprage.dcm.gz");
  NEUROGLOW_REQUIRE_DATA(gz);
  fs::create_directories(scratch.File("series"));
  const std::string path = scratch.File("series/philips_mprage.dcm");
  Gunzip(gz, path);
  std::ofstream(scratch.File("series/notes.txt")) << "not DICOM\n";
  const Volume expected = ReadDicom(path).volumes.front();
  for (const std::string& given : { path, scratch.File("series") })
  {
    const Volume got = ReadAnatomy(given);
    EXPECT_TRUE(got.GetGeometry().SameGrid(expected.GetGeometry(), 0.0)) << given;
    EXPECT_EQ(got.Data(), expected.Data()) << given;
  }
}

TEST(ReadAnatomy, StacksAClassicSeriesInAnyFileOrderAlongItsNormal)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  ScratchDir scratch;
  const Volume slice = ReadDicom(reference).volumes.front();
  const int order[] = { 3, 0, 4, 1, 2 }; // file n holds slice order[n]
  for (int n = 0; n < 5; ++n)
  {
    ASSERT_NO_FATAL_FAILURE(WriteMovedSlice(scratch.File("f" + std::to_string(n)), order[n], 2.5, 10 - n, "1.2.3.4"));
  }
  const Volume t1 = ReadAnatomy(scratch.File(""));
  const Geometry& g = t1.GetGeometry();
  ASSERT_EQ(g.dims, (std::array<int, 3>{ slice.GetGeometry().dims[0], slice.GetGeometry().dims[1], 5 }));
  EXPECT_NEAR(g.spacing[2], 2.5, 1e-6);
  EXPECT_TRUE(g.direction.isApprox(slice.GetGeometry().direction, 1e-9));
  for (int d = 0; d < 3; ++d)
  {
    EXPECT_NEAR(g.origin[d], slice.GetGeometry().origin[d], 1e-4); // slice 0 first, whatever its file
  }
  const std::size_t perSlice = slice.Data().size();
  EXPECT_TRUE(std::equal(slice.Data().begin(), slice.Data().end(), t1.Data().begin() + 4 * perSlice));
  // One file of the series stands for the series.
  EXPECT_TRUE(ReadAnatomy(scratch.File("f2")).GetGeometry().SameGrid(g));
}

TEST(ReadAnatomy, RefusesAnEmptyFolderAMissingSliceAndTwoSeriesNamingEach)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  ScratchDir scratch;
  std::ofstream(scratch.File("README")) << "not DICOM\n";
  EXPECT_NE(RefusalOf(scratch.File("")).find("no DICOM files in this folder"), std::string::npos);
  for (const int k : { 0, 1, 3, 4 }) // slice 2 missing
  {
    ASSERT_NO_FATAL_FAILURE(WriteMovedSlice(scratch.File("s" + std::to_string(k)), k, 2.0, k + 1, "1.2.3.4"));
  }
  const std::string gap = RefusalOf(scratch.File(""));
  EXPECT_NE(gap.find("4.00 mm between slices 2 and 3 of 4"), std::string::npos) << gap;
  EXPECT_NE(gap.find("the others 2.00 mm apart (a missing slice)"), std::string::npos) << gap;
  ASSERT_NO_FATAL_FAILURE(WriteMovedSlice(scratch.File("other"), 0, 2.0, 1, "1.2.3.5"));
  const std::string two = RefusalOf(scratch.File(""));
  EXPECT_NE(two.find("2 DICOM series in this folder: series "), std::string::npos) << two;
  EXPECT_NE(two.find("series 1: 1.2.3.4 (4 files)"), std::string::npos) << two;
  EXPECT_NE(two.find("(4 files), series 1: 1.2.3.5"), std::string::npos) << two;
  EXPECT_NE(two.find("(1 file); give a folder holding one series"), std::string::npos) << two;
  // Named by one of its files, a series is read without the other series in its folder.
  EXPECT_NE(RefusalOf(scratch.File("other")).find("the series has one slice"), std::string::npos);
}

TEST(ReadAnatomy, ReadsTheOneSeriesADicomdirListsFromItsSubfoldersAsItsFolderReadsIt)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  ScratchDir scratch;
  // A copied CD: lower-case names on disk, the DICOMDIR's ISO 9660 IDs in upper case.
  fs::create_directories(scratch.File("images/s0"));
  std::vector<std::string> ids;
  for (int k = 0; k < 4; ++k)
  {
    ASSERT_NO_FATAL_FAILURE(WriteMovedSlice(scratch.File("images/s0/f" + std::to_string(k)), k, 2.0, k + 1, "1.2.3.4"));
    ids.push_back("IMAGES\\S0\\F" + std::to_string(k));
  }
  WriteDicomDirectory(scratch.File("DICOMDIR"), ids);
  const Volume expected = ReadAnatomy(scratch.File("images/s0"));
  for (const std::string& given : { scratch.File("DICOMDIR"), scratch.File("") })
  {
    const Volume got = ReadAnatomy(given);
    EXPECT_TRUE(got.GetGeometry().SameGrid(expected.GetGeometry(), 0.0)) << given;
    EXPECT_EQ(got.Data(), expected.Data()) << given;
    const std::optional<DicomIdentity> id = AnatomyIdentity(given);
    ASSERT_TRUE(id.has_value()) << given;
    EXPECT_EQ(id->seriesInstanceUid, "1.2.3.4") << given;
    EXPECT_EQ(id->patientId, "4MR1") << given;
  }
}

TEST(ReadAnatomy, RefusesADicomdirOfTwoSeriesNamingEachAndOneWithFilesMissing)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  ScratchDir scratch;
  fs::create_directories(scratch.File("a"));
  fs::create_directories(scratch.File("b"));
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k)
  {
    ASSERT_NO_FATAL_FAILURE(WriteMovedSlice(scratch.File("a/" + std::to_string(k)), k, 2.0, k + 1, "1.2.3.4"));
    ids.push_back("A\\" + std::to_string(k));
  }
  ASSERT_NO_FATAL_FAILURE(WriteMovedSlice(scratch.File("b/0"), 0, 2.0, 1, "1.2.3.5"));
  ids.push_back("B\\0");
  WriteDicomDirectory(scratch.File("DICOMDIR"), ids);
  const std::string two = RefusalOf(scratch.File("DICOMDIR"));
  EXPECT_NE(two.find("2 DICOM series in this DICOMDIR: series 1: 1.2.3.4 (3 files), series 1: 1.2.3.5 (1 file)"),
    std::string::npos)
    << two;
  EXPECT_THROW(AnatomyIdentity(scratch.File("DICOMDIR")), InputError);
  // Named by one of its files, the second series is the T1 and its identity.
  EXPECT_EQ(AnatomyIdentity(scratch.File("b/0"))->seriesInstanceUid, "1.2.3.5");

  ids.pop_back();
  ids.push_back("A\\9"); // not on the medium
  WriteDicomDirectory(scratch.File("DICOMDIR"), ids);
  const std::string missing = RefusalOf(scratch.File("DICOMDIR"));
  EXPECT_NE(missing.find("1 of the 4 image files it lists are missing (the first: "), std::string::npos) << missing;
  EXPECT_NE(missing.find("9); copy the whole medium"), std::string::npos) << missing;
}
