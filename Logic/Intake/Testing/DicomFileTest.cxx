// DICOM decoding on real files: the Siemens mosaic, Philips enhanced multi-frame, one MR slice
// in many transfer syntaxes, and broken files.
#include "DicomFile.h"
#include "InputError.h"
#include "SiemensCsaHeader.h"
#include "IntakeFixtures.h"
#include "TestData.h"

#include <gdcmImageReader.h>
#include <gdcmPrivateTag.h>
#include <gdcmReader.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

using namespace neuroglow;
using namespace neuroglow::testing;
namespace fs = std::filesystem;

namespace
{
Eigen::Vector3d Vec(const std::array<double, 3>& a)
{
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

// The Philips enhanced T1 (kept gzipped in the data cache) unpacked into `scratch`; the path
// does not exist when the cache lacks it.
std::string PhilipsEnhanced(ScratchDir& scratch)
{
  const std::string gz = DataFile("philips_mprage.dcm.gz");
  const std::string path = scratch.File("philips_mprage.dcm");
  if (fs::exists(gz))
  {
    Gunzip(gz, path);
  }
  return path;
}
} // namespace

TEST(DicomFile, UnmosaicsTheSiemensMosaicIntoItsThirtyFiveSlices)
{
  const std::string path = MosaicTemplate();
  NEUROGLOW_REQUIRE_DATA(path);
  const DicomImage image = ReadDicom(path);
  ASSERT_EQ(image.layout, DicomImage::Layout::Mosaic);
  ASSERT_EQ(image.volumes.size(), 1u);
  const Volume& v = image.volumes.front();
  const Geometry& g = v.GetGeometry();
  EXPECT_EQ(g.dims, (std::array<int, 3>{ 64, 64, 35 }));
  EXPECT_NEAR(g.spacing[0], 3.25, 1e-9);
  EXPECT_NEAR(g.spacing[1], 3.25, 1e-9);
  EXPECT_NEAR(g.spacing[2], 3.6, 1e-6);
  EXPECT_EQ(image.Index(), 2);
  EXPECT_NEAR(image.trSeconds, 3.0, 1e-9);
  EXPECT_EQ(image.storedType, "uint16");
  EXPECT_EQ(image.seriesUid, "1.3.12.2.1107.5.2.32.35131.2014031012481958900586557.0.0.0");
  // k runs along the CSA SliceNormalVector (LPS 0, 0.108, 0.994), here in RAS.
  EXPECT_NEAR(g.direction(0, 2), 0.0, 1e-6);
  EXPECT_NEAR(g.direction(1, 2), -0.10799944, 1e-6);
  EXPECT_NEAR(g.direction(2, 2), 0.99415095, 1e-6);

  // Every tile is one slice: voxel (i, j, k) is the mosaic's pixel in tile k (6 tiles a row).
  gdcm::ImageReader reader;
  reader.SetFileName(path.c_str());
  ASSERT_TRUE(reader.Read());
  std::vector<char> raw(reader.GetImage().GetBufferLength());
  ASSERT_TRUE(reader.GetImage().GetBuffer(raw.data()));
  const auto* mosaic = reinterpret_cast<const std::uint16_t*>(raw.data());
  for (int k : { 0, 7, 34 })
    for (int j : { 0, 31, 63 })
      for (int i : { 0, 20, 63 })
      {
        const int row = (k / 6) * 64 + j, column = (k % 6) * 64 + i;
        ASSERT_EQ(v.At(i, j, k), mosaic[row * 384 + column]) << i << "," << j << "," << k;
      }
  // The in-plane centre of the first slice is the centre of the mosaic image: a tile is
  // centred where the whole mosaic is, which is what moves the origin off the IPP corner.
  const Eigen::Vector3d ippRas(624.0, 661.82658862211, -6.5255017698948);
  const Eigen::Vector3d rowRas = g.direction.col(0), columnRas = g.direction.col(1);
  const Eigen::Vector3d mosaicCentre = ippRas + rowRas * 3.25 * 383 / 2 + columnRas * 3.25 * 383 / 2;
  const Eigen::Vector3d sliceCentre = g.IndexToWorld(Eigen::Vector3d(31.5, 31.5, 0.0));
  EXPECT_LT((mosaicCentre - sliceCentre).norm(), 1e-6);
}

TEST(DicomFile, PlacesEveryFrameOfAnEnhancedMultiFrameImage)
{
  ScratchDir scratch;
  const std::string path = PhilipsEnhanced(scratch);
  NEUROGLOW_REQUIRE_DATA(path);
  const DicomImage image = ReadDicom(path);
  ASSERT_EQ(image.layout, DicomImage::Layout::MultiFrame);
  ASSERT_EQ(image.volumes.size(), 1u);
  const Geometry& g = image.volumes.front().GetGeometry();
  EXPECT_EQ(g.dims[2], 176);
  EXPECT_GT(g.spacing[2], 0.5);
  EXPECT_NEAR(g.direction.col(2).norm(), 1.0, 1e-9);
  EXPECT_NEAR(g.direction.col(0).dot(g.direction.col(2)), 0.0, 1e-6);
  // The last slice lies where the first one plus 175 slice steps along the normal puts it.
  const Eigen::Vector3d last = g.IndexToWorld(Eigen::Vector3d(0, 0, 175));
  EXPECT_LT((last - (Vec(g.origin) + 175 * g.spacing[2] * g.direction.col(2))).norm(), 1e-6);
}

TEST(DicomFile, DecodesOneSliceIdenticallyInEveryLosslessTransferSyntax)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  const DicomImage base = ReadDicom(reference);
  ASSERT_EQ(base.layout, DicomImage::Layout::Slice);
  for (const char* name : { "MR_small_RLE.dcm", "MR_small_bigendian.dcm", "MR_small_expb.dcm", "MR_small_implicit.dcm",
         "MR_small_jp2klossless.dcm", "MR_small_jpeg_ls_lossless.dcm", "MR_small_padded.dcm" })
  {
    SCOPED_TRACE(name);
    const std::string path = DataFile(name);
    NEUROGLOW_REQUIRE_DATA(path);
    const DicomImage other = ReadDicom(path);
    ASSERT_EQ(other.volumes.size(), 1u);
    EXPECT_TRUE(other.volumes.front().GetGeometry().SameGrid(base.volumes.front().GetGeometry()));
    EXPECT_EQ(other.volumes.front().Data(), base.volumes.front().Data());
  }
}

TEST(DicomFile, RefusesTruncatedAndJunkFilesWithAReason)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  ScratchDir scratch;
  const std::vector<char> bytes = FileBytes(MosaicTemplate());
  for (const double fraction : { 0.05, 0.5, 0.999 })
  {
    const std::string path = scratch.File("cut.dcm");
    WriteBytes(path, bytes.data(), static_cast<std::size_t>(bytes.size() * fraction));
    try
    {
      ReadDicom(path);
      FAIL() << "a mosaic cut at " << fraction << " was accepted";
    }
    catch (const InputError& e)
    {
      EXPECT_NE(std::string(e.what()).find("cut.dcm"), std::string::npos) << e.what();
    }
  }
  const std::string junk = scratch.File("junk.dcm");
  WriteBytes(junk, std::string(1000, 'x').data(), 1000);
  EXPECT_THROW(ReadDicom(junk), InputError);
  EXPECT_FALSE(LooksLikeDicom(junk));
  EXPECT_THROW(ReadDicom(scratch.File("missing.dcm")), InputError);
}

// Every input the DICOM fuzz target found a fault with (Testing/Fuzz/Regressions/dicom, each
// named in its README) is refused with one line naming the file, or read when it is still an
// image, and GDCM prints nothing of its own. The fuzz build replays them too, under ASan with its memory limit.
TEST(DicomFile, RefusesEachFileTheFuzzerFoundAFaultWithInOneLine)
{
  const fs::path kept = fs::path(NEUROGLOW_SOURCE_DIR) / "Testing/Fuzz/Regressions/dicom";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kept))
  {
    if (entry.path().extension() != ".dcm")
    {
      continue;
    }
    ++files;
    std::string message;
    try
    {
      ReadDicom(entry.path().string());
    }
    catch (const InputError& e)
    {
      message = e.what();
    }
    // The same decode in this process, where GDCM's own error lines would reach std::cerr
    // (the worker's go to /dev/null): there must be none, and the same verdict. Not for the
    // files that kill the decoder: they would end this test.
    if (message.find("crashes on this file") == std::string::npos)
    {
      std::ostringstream printed;
      std::streambuf* const console = std::cerr.rdbuf(printed.rdbuf());
      std::string here;
      try
      {
        ReadDicomInThisProcess(entry.path().string());
      }
      catch (const InputError& e)
      {
        here = e.what();
      }
      std::cerr.rdbuf(console);
      EXPECT_EQ(here, message) << entry.path();
      EXPECT_EQ(printed.str(), "") << entry.path();
    }
    // The CSA one is a readable slice once its header is read with bounds (ours): read.
    if (entry.path().filename() == "csa_header_assert.dcm")
    {
      EXPECT_EQ(message, "") << entry.path();
      continue;
    }
    EXPECT_NE(message.find(entry.path().filename().string()), std::string::npos) << entry.path() << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_GE(files, 4);
}

TEST(StackSlices, OrdersSlicesAlongTheNormalAndRefusesAMissingOne)
{
  std::vector<Volume> slices;
  for (const int k : { 2, 0, 3, 1 })
  {
    Geometry g;
    g.dims = { 4, 3, 1 };
    g.spacing = { 2.0, 2.0, 5.0 };
    g.origin = { 0.0, 0.0, 4.0 * k };
    Volume s(g);
    std::fill(s.Data().begin(), s.Data().end(), static_cast<float>(k));
    slices.push_back(s);
  }
  std::vector<Volume> withGap = { slices[0], slices[1], slices[2] }; // k = 2, 0, 3: 1 missing
  const Volume v = StackSlices(slices, "test");
  EXPECT_EQ(v.GetGeometry().dims[2], 4);
  EXPECT_NEAR(v.GetGeometry().spacing[2], 4.0, 1e-12);
  for (int k = 0; k < 4; ++k)
  {
    EXPECT_EQ(v.At(1, 1, k), static_cast<float>(k));
  }
  EXPECT_THROW(StackSlices(withGap, "test"), InputError);
}

namespace
{
// The real mosaic's CSA image header bytes, through GDCM's data set (not its CSA reader).
std::vector<unsigned char> MosaicCsaBytes()
{
  gdcm::Reader reader;
  reader.SetFileName(MosaicTemplate().c_str());
  EXPECT_TRUE(reader.Read());
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::PrivateTag tag(0x0029, 0x0010, "SIEMENS CSA HEADER");
  EXPECT_TRUE(ds.FindDataElement(tag));
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  return std::vector<unsigned char>(bv->GetPointer(), bv->GetPointer() + bv->GetLength());
}
} // namespace

TEST(SiemensCsaHeader, ReadsTheMosaicsSliceCountAndNormal)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  const std::vector<unsigned char> bytes = MosaicCsaBytes();
  const CsaElements csa = ReadSiemensCsaHeader(bytes.data(), bytes.size(), "mosaic");
  ASSERT_EQ(csa.count("NumberOfImagesInMosaic"), 1u);
  EXPECT_EQ(csa.at("NumberOfImagesInMosaic"), std::vector<std::string>{ "35" });
  ASSERT_EQ(csa.at("SliceNormalVector").size(), 3u);
  EXPECT_GT(csa.size(), 50u);
}

// GDCM's own CSA reader asserted (aborting the process) on a header the DICOM fuzz target
// made (Regressions/dicom/csa_header_assert.dcm). Ours is given the real header cut at
// every length and with its counts and lengths made hostile: each is read or refused with
// InputError, never read past its bytes (the fuzz build checks that under ASan).
TEST(SiemensCsaHeader, RefusesEveryCutAndHostileCountWithoutReadingPastTheBytes)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  const std::vector<unsigned char> bytes = MosaicCsaBytes();
  int refused = 0;
  for (std::size_t cut = 0; cut < bytes.size(); cut += 7)
  {
    const std::vector<unsigned char> part(bytes.begin(), bytes.begin() + static_cast<long>(cut));
    try
    {
      ReadSiemensCsaHeader(part.data(), part.size(), "cut");
    }
    catch (const InputError& e)
    {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("cut"), std::string::npos);
    }
  }
  EXPECT_EQ(refused, static_cast<int>((bytes.size() + 6) / 7)) << "every cut header is refused";
  for (const std::size_t at : { std::size_t(8), std::size_t(16 + 64 + 12), std::size_t(16 + 84 + 4) })
  {
    std::vector<unsigned char> hostile = bytes;
    hostile[at] = hostile[at + 1] = hostile[at + 2] = hostile[at + 3] = 0xFF; // a count or length of 4 G
    EXPECT_THROW(ReadSiemensCsaHeader(hostile.data(), hostile.size(), "hostile"), InputError) << "byte " << at;
  }
}

// ReadDicom decodes in a worker process and gets the image back as bytes: what comes back is
// the image the same decode gives in this process, field for field and voxel for voxel, for
// each layout (mosaic, enhanced multi-frame, classic slice).
TEST(DicomFile, ReadsInItsWorkerProcessExactlyWhatTheDecodeGivesInThisProcess)
{
  NEUROGLOW_REQUIRE_DATA(MosaicTemplate());
  ScratchDir scratch;
  const std::string enhanced = PhilipsEnhanced(scratch);
  NEUROGLOW_REQUIRE_DATA(enhanced);
  const std::string slice = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(slice);
  for (const std::string& path : { MosaicTemplate(), enhanced, slice })
  {
    SCOPED_TRACE(path);
    const DicomImage worker = ReadDicom(path);
    const DicomImage here = ReadDicomInThisProcess(path);
    EXPECT_FALSE(here.seriesUid.empty());
    ASSERT_FALSE(here.volumes.empty());
    ASSERT_NO_FATAL_FAILURE(ExpectSameDicomImage(worker, here));
  }
}

// A decode that runs past its limit is refused with one line (a file that made GDCM loop
// would otherwise stop the whole intake), and the next file is decoded as usual.
TEST(DicomFile, RefusesAFileWhoseDecodeRunsPastItsLimitAndReadsTheNext)
{
  ScratchDir scratch;
  const std::string path = PhilipsEnhanced(scratch);
  NEUROGLOW_REQUIRE_DATA(path);
  try
  {
    ReadDicom(path, 0.05); // 23 MB in, 46 MB of voxels back: far more than 50 ms
    FAIL() << "a decode past its limit was accepted";
  }
  catch (const InputError& e)
  {
    EXPECT_EQ(std::string(e.what()), path + ": the DICOM decoder (GDCM) ran for more than 0.05 s on this file");
  }
  EXPECT_EQ(ReadDicom(path).volumes.size(), 1u) << "within the default limit (33 s for this file)";
}
