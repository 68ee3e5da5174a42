// The parts DicomFile is built from, each alone with small synthetic inputs of known answer:
// the value parsing every DICOM number goes through, and the bytes between ReadDicom and its
// decoder process (the files themselves are in DicomFileTest).
#include "DicomTags.h"
#include "DicomValues.h"
#include "DicomWorkerWire.h"
#include "IntakeFixtures.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <stdexcept>

using namespace neuroglow;

namespace
{
// Two volumes of different grids, voxels and geometry that a byte swap or a skipped field
// would change.
DicomImage TwoVolumeImage()
{
  DicomImage image;
  image.layout = DicomImage::Layout::MultiFrame;
  image.seriesUid = "1.2.3.4";
  image.acquisitionNumber = 7;
  image.instanceNumber = -1;
  image.temporalPosition = 3;
  image.imagesInAcquisition = 35;
  image.trSeconds = 2.5;
  image.storedType = "int16";
  for (int n = 0; n < 2; ++n)
  {
    Geometry g;
    g.dims = { 3 + n, 2, 2 };
    g.spacing = { 1.5, 2.0, 3.25 };
    g.origin = { -10.0 * n, 4.5, 0.125 };
    g.direction = Eigen::AngleAxisd(0.3 + n, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    Volume v(g);
    for (std::size_t i = 0; i < v.Data().size(); ++i)
    {
      v.Data()[i] = float(i) * 0.5f - float(n);
    }
    image.volumes.push_back(std::move(v));
    image.temporalIndices.push_back(10 + n);
  }
  return image;
}
} // namespace

TEST(DicomWorkerWire, CarriesAnImageBackBitForBit)
{
  const DicomImage sent = TwoVolumeImage();
  const DicomImage got = DicomImageFromWire(DicomImageToWire(sent));
  ASSERT_NO_FATAL_FAILURE(neuroglow::testing::ExpectSameDicomImage(got, sent));
}

TEST(DicomWorkerWire, CallsAShortOrOverlongReplyOurFaultNotTheFiles)
{
  const std::vector<char> bytes = DicomImageToWire(TwoVolumeImage());
  for (const std::size_t cut : { std::size_t(0), std::size_t(3), bytes.size() / 2, bytes.size() - 1 })
  {
    EXPECT_THROW(DicomImageFromWire(std::vector<char>(bytes.begin(), bytes.begin() + cut)), std::logic_error) << cut;
  }
  std::vector<char> overlong = bytes;
  overlong.push_back('\0');
  EXPECT_THROW(DicomImageFromWire(overlong), std::logic_error);
}

TEST(DicomWorkerWire, PassesARequestsPathAndFileBytesOnUntouched)
{
  const std::vector<char> file = { 'D', 'I', 'C', 'M', '\0', '\\', char(0xFF) };
  const std::vector<char> request = DecodeRequestToWire(file, "/scans/a b.dcm");
  const DicomDecodeRequest got = DecodeRequestFromWire(request);
  EXPECT_EQ(got.path, "/scans/a b.dcm");
  ASSERT_EQ(got.size, file.size());
  EXPECT_EQ(std::memcmp(got.bytes, file.data(), file.size()), 0);
  EXPECT_THROW(DecodeRequestFromWire(std::vector<char>(request.begin(), request.begin() + 4)), std::logic_error);
}

TEST(DicomValues, TrimsOnlyDicomPaddingFromText)
{
  EXPECT_EQ(TrimPadding("  1.2.840 "), "1.2.840");
  EXPECT_EQ(TrimPadding(std::string("1.2.840\0", 8)), "1.2.840");
  EXPECT_EQ(TrimPadding(std::string("a b \0 \0", 7)), "a b");
  EXPECT_EQ(TrimPadding("   "), "");
  EXPECT_EQ(TrimPadding(""), "");
}

TEST(DicomValues, ParsesDecimalStringsAndRefusesAllIfOneIsNotAFiniteNumber)
{
  EXPECT_EQ(ParseDecimals("1.5\\ -2 \\3e1"), (std::vector<double>{ 1.5, -2.0, 30.0 }));
  EXPECT_EQ(ParseDecimals(" 0.9375\\\\0.9375 "), (std::vector<double>{ 0.9375, 0.9375 })); // an empty value skipped
  EXPECT_TRUE(ParseDecimals("").empty());
  EXPECT_TRUE(ParseDecimals("1\\abc").empty());
  EXPECT_TRUE(ParseDecimals("1\\inf").empty());
  EXPECT_TRUE(ParseDecimals("nan").empty());
}

TEST(DicomTags, NamesEachTagByItsGroupAndElement)
{
  static_assert(Tags::ImagePositionPatient == DicomTag{ 0x0020, 0x0032 });
  static_assert(Tags::PixelData != Tags::PixelSpacing);
  static_assert(Tags::Item.group == Tags::SequenceDelimitationItem.group);
  EXPECT_EQ(Tags::PerFrameFunctionalGroupsSequence.element, 0x9230);
}
