// The DICOM files written by DCMTK, read back by GDCM (an independent library) and by the
// intake's own reader (ReadAnatomy, GDCM underneath): the identity shared and new, the
// rescale exact to its quantisation, the geometry the same grid, the RGB pixels as written.
#include "AnatomyReader.h"
#include "DicomIdentity.h"
#include "DicomSeriesWriter.h"
#include "ExportFixtures.h"

#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmStringFilter.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

namespace neuroglow
{
namespace
{
std::string Tag(const std::string& file, uint16_t group, uint16_t element)
{
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  EXPECT_TRUE(reader.Read()) << file;
  gdcm::StringFilter filter;
  filter.SetFile(reader.GetFile());
  std::string value = filter.ToString(gdcm::Tag(group, element));
  while (!value.empty() && (value.back() == ' ' || value.back() == '\0'))
  {
    value.pop_back();
  }
  return value;
}

DerivedSeries SeriesOfStudy(const std::string& study, const std::string& frame)
{
  DicomIdentity identity;
  identity.patientName = "Doe^Jane";
  identity.patientId = "P-1";
  identity.studyInstanceUid = study;
  identity.frameOfReferenceUid = frame;
  return { identity, NewDicomUid(), 301, "NeuroGlow CCA test - not for diagnosis alone", "a test" };
}
} // namespace

TEST(DicomSeriesWriter, Int16RescaleHoldsEveryValueToItsQuantisationAndZeroExactly)
{
  std::mt19937 random(3);
  std::normal_distribution<float> normal(0.0f, 2.5f);
  std::vector<float> values(5000);
  std::generate(values.begin(), values.end(), [&] { return normal(random); });
  values[17] = 0.0f;
  const Int16Rescale rescale = ChooseInt16Rescale(values);
  const double largest = std::abs(
    *std::max_element(values.begin(), values.end(), [](float a, float b) { return std::abs(a) < std::abs(b); }));
  double worst = 0.0;
  for (float v : values)
  {
    const double back = rescale.slope * rescale.Store(v) + rescale.intercept;
    worst = std::max(worst, std::abs(back - v));
  }
  EXPECT_LE(worst, 0.5 * rescale.slope + 1e-12);
  EXPECT_LT(worst / largest, 1e-3);
  EXPECT_EQ(rescale.Store(0.0f), 0);
  EXPECT_EQ(std::abs(rescale.Store(static_cast<float>(largest))), 32000);
}

TEST(DicomSeriesWriter, MapSeriesReadsBackThroughGdcmOnTheSameGridWithTheStatisticAndTheSharedUids)
{
  const std::string root = testing::TestFolder();
  const auto fixture = testing::MakeSessionFolder(root, false);
  const std::string study = NewDicomUid(), frame = NewDicomUid();
  const DerivedSeries series = SeriesOfStudy(study, frame);
  const auto written = DicomSeriesWriter(series, root + "/map").WriteMap(fixture.t1);
  ASSERT_EQ(written.size(), static_cast<std::size_t>(fixture.t1.GetGeometry().dims[2]));
  // Every voxel read back lies on a voxel centre of the volume written, one to one, and holds
  // its value to the rescale's quantisation (the writer may reverse i or j: DisplayOriented).
  const Volume back = ReadAnatomy(root + "/map");
  ASSERT_EQ(back.Data().size(), fixture.t1.Data().size());
  const Eigen::Matrix4d backToWritten = fixture.t1.GetGeometry().WorldToIndex() * back.GetGeometry().IndexToWorld();
  const double slope = ChooseInt16Rescale(fixture.t1.Data()).slope;
  std::set<std::size_t> hit;
  const auto& d = back.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const Eigen::Vector3d ijk = (backToWritten * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
        const Eigen::Vector3d rounded = ijk.array().round();
        ASSERT_LT((ijk - rounded).cwiseAbs().maxCoeff(), 1e-3);
        const float written = fixture.t1.NearestIndex(rounded, 0, -1.0f);
        ASSERT_GE(written, 0.0f);
        ASSERT_NEAR(back.At(i, j, k), written, 0.5 * slope + 1e-4);
        hit.insert(fixture.t1.Offset(
          static_cast<int>(rounded.x()), static_cast<int>(rounded.y()), static_cast<int>(rounded.z())));
      }
  EXPECT_EQ(hit.size(), back.Data().size());
  for (const WrittenInstance& w : written)
  {
    EXPECT_EQ(Tag(w.file, 0x0020, 0x000d), study);
    EXPECT_EQ(Tag(w.file, 0x0020, 0x0052), frame);
    EXPECT_EQ(Tag(w.file, 0x0020, 0x000e), series.seriesInstanceUid);
    EXPECT_EQ(Tag(w.file, 0x0008, 0x0018), w.sopInstanceUid);
    EXPECT_EQ(Tag(w.file, 0x0008, 0x0008), "DERIVED\\SECONDARY");
    EXPECT_EQ(Tag(w.file, 0x0008, 0x103e), series.seriesDescription);
    EXPECT_EQ(Tag(w.file, 0x0010, 0x0020), "P-1");
  }
  const DicomIdentity identity = ReadDicomIdentity(written.front().file);
  EXPECT_EQ(identity.studyInstanceUid, study);
  EXPECT_EQ(identity.seriesNumber, 301);
}

TEST(DicomSeriesWriter, ANiftiGridIsWrittenAsAScannerWritesAxialSlicesOnTheSameWorldPoints)
{
  const std::string root = testing::TestFolder();
  Geometry g; // RAS: i toward the patient's right, j anterior (NIfTI's usual grid)
  g.dims = { 4, 3, 2 };
  g.origin = { -10.0, -20.0, 5.0 };
  Volume ras(g);
  for (std::size_t v = 0; v < ras.Data().size(); ++v)
  {
    ras.Data()[v] = static_cast<float>(v);
  }
  const auto written = DicomSeriesWriter(SeriesOfStudy(NewDicomUid(), NewDicomUid()), root + "/ras").WriteMap(ras);
  EXPECT_EQ(Tag(written[0].file, 0x0020, 0x0037), "1\\0\\0\\0\\1\\0"); // rows to the left, columns posterior
  EXPECT_EQ(Tag(written[0].file, 0x0020, 0x0032), "7\\18\\5");         // LPS of RAS (-7, -18, 5): voxel (3, 2, 0)
  const Volume oriented = DisplayOriented(ras);
  EXPECT_EQ(oriented.At(0, 0, 1), ras.At(3, 2, 1));
  EXPECT_EQ(DisplayOriented(oriented).GetGeometry().direction, oriented.GetGeometry().direction);
}

TEST(DicomSeriesWriter, ColourSeriesAndCaptureHoldTheirRgbPixelsInRowOrder)
{
  const std::string root = testing::TestFolder();
  Geometry g;
  g.dims = { 5, 4, 3 };
  g.direction = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal(); // already as a scanner writes it: kept
  Volume rgb(g, 3);
  for (std::size_t v = 0; v < rgb.Data().size(); ++v)
  {
    rgb.Data()[v] = static_cast<float>((v * 37) % 256);
  }
  const DicomSeriesWriter writer(SeriesOfStudy(NewDicomUid(), NewDicomUid()), root + "/rgb");
  const auto slices = writer.WriteColour(rgb);
  ASSERT_EQ(slices.size(), 3u);
  for (int k = 0; k < 3; ++k)
  {
    gdcm::ImageReader reader;
    reader.SetFileName(slices[static_cast<std::size_t>(k)].file.c_str());
    ASSERT_TRUE(reader.Read());
    const gdcm::Image& image = reader.GetImage();
    EXPECT_EQ(image.GetDimension(0), 5u); // columns: i
    EXPECT_EQ(image.GetDimension(1), 4u); // rows: j
    std::vector<char> buffer(image.GetBufferLength());
    ASSERT_TRUE(image.GetBuffer(buffer.data()));
    ASSERT_EQ(buffer.size(), 5u * 4u * 3u);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i)
        for (int c = 0; c < 3; ++c)
          EXPECT_EQ(static_cast<unsigned char>(buffer[static_cast<std::size_t>(3 * (i + 5 * j) + c)]),
            static_cast<unsigned char>(rgb.At(i, j, k, c)));
  }
  MosaicImage picture;
  picture.width = 6;
  picture.height = 2;
  for (int p = 0; p < 36; ++p)
  {
    picture.rgb.push_back(static_cast<std::uint8_t>(7 * p));
  }
  const WrittenInstance capture = writer.WriteCapture(picture, "capture.dcm");
  gdcm::ImageReader reader;
  reader.SetFileName(capture.file.c_str());
  ASSERT_TRUE(reader.Read());
  std::vector<char> buffer(reader.GetImage().GetBufferLength());
  ASSERT_TRUE(reader.GetImage().GetBuffer(buffer.data()));
  EXPECT_TRUE(std::equal(picture.rgb.begin(), picture.rgb.end(), buffer.begin(),
    [](std::uint8_t a, char b) { return a == static_cast<unsigned char>(b); }));
  EXPECT_EQ(Tag(capture.file, 0x0008, 0x0016), "1.2.840.10008.5.1.4.1.1.7");
}

} // namespace neuroglow
