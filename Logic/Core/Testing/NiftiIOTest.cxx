#include "InputError.h"
#include "NiftiIO.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace neuroglow;
using neuroglow::testing::DataFile;
using neuroglow::testing::InputErrorOf;
using neuroglow::testing::ScratchDir;

namespace
{
Volume ObliqueVolume(int components = 1)
{
  Geometry g;
  g.dims = { 7, 5, 4 };
  g.spacing = { 1.5, 2.0, 3.5 };
  g.origin = { 12.5, -40.0, 7.25 };
  g.direction = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, -1, 0.5).normalized()).toRotationMatrix();
  Volume v(g, components);
  for (std::size_t i = 0; i < v.Data().size(); ++i)
  {
    v.Data()[i] = static_cast<float>(std::sin(0.37 * i) * 100.0);
  }
  return v;
}

void Truncate(const std::string& path, std::uintmax_t bytes)
{
  std::filesystem::resize_file(path, bytes);
}
} // namespace

TEST(Nifti, RoundTripKeepsObliqueGeometryAndVoxels)
{
  ScratchDir dir;
  const Volume v = ObliqueVolume();
  for (const char* name : { "v.nii", "v.nii.gz" })
  {
    WriteNifti(dir.File(name), v);
    const NiftiFile back = ReadNifti(dir.File(name));
    ASSERT_EQ(back.series.volumes.size(), 1u);
    EXPECT_TRUE(back.series.geometry.SameGrid(v.GetGeometry(), 1e-4)) << name;
    EXPECT_EQ(back.series.volumes[0].Data(), v.Data()) << name;
    EXPECT_EQ(back.storedType, "float32");
    EXPECT_EQ(back.series.trSeconds, 0.0);
  }
}

TEST(Nifti, SeriesRoundTripKeepsVolumesAndTr)
{
  ScratchDir dir;
  VolumeSeries s;
  s.geometry = ObliqueVolume().GetGeometry();
  s.trSeconds = 1.35;
  for (int t = 0; t < 3; ++t)
  {
    Volume v = ObliqueVolume();
    for (auto& x : v.Data())
    {
      x += 1000.0f * t;
    }
    s.volumes.push_back(v);
  }
  WriteNifti(dir.File("run.nii.gz"), s);
  const NiftiFile back = ReadNifti(dir.File("run.nii.gz"));
  ASSERT_EQ(back.series.volumes.size(), 3u);
  EXPECT_DOUBLE_EQ(back.series.trSeconds, 1.35);
  EXPECT_TRUE(back.series.geometry.SameGrid(s.geometry, 1e-4));
  for (int t = 0; t < 3; ++t)
  {
    EXPECT_EQ(back.series.volumes[t].Data(), s.volumes[t].Data());
  }
}

TEST(Nifti, VectorVolumeRoundTripKeepsComponents)
{
  ScratchDir dir;
  const Volume rgb = ObliqueVolume(3);
  WriteNifti(dir.File("rgb.nii.gz"), rgb);
  const Volume back = ReadNiftiVolume(dir.File("rgb.nii.gz"));
  EXPECT_EQ(back.GetComponents(), 3);
  EXPECT_EQ(back.Data(), rgb.Data());
}

TEST(Nifti, RefusesATruncatedGzipWithOneClearLine)
{
  ScratchDir dir;
  Volume big(ObliqueVolume().GetGeometry());
  for (std::size_t i = 0; i < big.Data().size(); ++i)
  {
    big.Data()[i] = static_cast<float>((i * 7919) % 1000); // poorly compressible
  }
  WriteNifti(dir.File("t.nii.gz"), big);
  Truncate(dir.File("t.nii.gz"), std::filesystem::file_size(dir.File("t.nii.gz")) / 2);
  const std::string message = InputErrorOf([&] { ReadNifti(dir.File("t.nii.gz")); });
  EXPECT_NE(message.find("t.nii.gz"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_FALSE(message.empty());
}

TEST(Nifti, RefusesAnUncompressedFileMissingVoxels)
{
  ScratchDir dir;
  WriteNifti(dir.File("t.nii"), ObliqueVolume());
  Truncate(dir.File("t.nii"), 352 + 100);
  EXPECT_NE(InputErrorOf([&] { ReadNifti(dir.File("t.nii")); }).find("truncated"), std::string::npos);
  Truncate(dir.File("t.nii"), 200);
  EXPECT_NE(InputErrorOf([&] { ReadNifti(dir.File("t.nii")); }).find("truncated NIfTI header"), std::string::npos);
}

TEST(Nifti, RefusesMissingAndForeignFiles)
{
  ScratchDir dir;
  EXPECT_NE(InputErrorOf([&] { ReadNifti(dir.File("absent.nii")); }).find("no such file"), std::string::npos);
  std::ofstream(dir.File("junk.nii.gz")) << "this is not an image";
  EXPECT_NE(InputErrorOf([&] { ReadNifti(dir.File("junk.nii.gz")); }).find("not a NIfTI-1 file"), std::string::npos);
}

TEST(Nifti, RefusesAHeaderClaimingAbsurdDimensions)
{
  ScratchDir dir;
  WriteNifti(dir.File("h.nii"), ObliqueVolume());
  {
    std::fstream f(dir.File("h.nii"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(42); // dim[1]
    const std::int16_t hostile = -5;
    f.write(reinterpret_cast<const char*>(&hostile), 2);
  }
  EXPECT_NE(InputErrorOf([&] { ReadNifti(dir.File("h.nii")); }).find("dim[1]"), std::string::npos);
}

// Found by the NIfTI fuzz target (Testing/Fuzz/Regressions/nifti/): a NaN in srow_x made
// ITK's SVD of the orientation abort the process, and an sform of values from 1e-40 to 4e34
// kept it busy for more than 10 s. The orientation is checked first: finite, within 100 m,
// not degenerate, a rotation quaternion.
TEST(Nifti, RefusesAnOrientationNoScannerWritesBeforeItkSeesIt)
{
  ScratchDir dir;
  const struct
  {
    int offset;
    float value;
    const char* said;
  } hostile[] = { { 292, std::nanf(""), "sform" }, { 260, INFINITY, "qform" }, { 268, -INFINITY, "qform" },
    { 76, std::nanf(""), "pixdim[0]" }, { 284, 4e34f, "sform" }, { 80, 1e30f, "pixdim[1]" },
    { 256, 1.5f, "quaternion" } };
  for (const auto& h : hostile)
  {
    WriteNifti(dir.File("h.nii"), ObliqueVolume());
    {
      std::fstream f(dir.File("h.nii"), std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(h.offset);
      f.write(reinterpret_cast<const char*>(&h.value), 4);
    }
    const std::string said = InputErrorOf([&] { ReadNifti(dir.File("h.nii")); });
    EXPECT_NE(said.find(h.said), std::string::npos) << "offset " << h.offset << ": " << said;
  }
  // A degenerate sform: its first voxel axis of no length (a zero column).
  WriteNifti(dir.File("h.nii"), ObliqueVolume());
  {
    std::fstream f(dir.File("h.nii"), std::ios::in | std::ios::out | std::ios::binary);
    const float zero = 0.0f;
    for (const int offset : { 280, 296, 312 })
    {
      f.seekp(offset);
      f.write(reinterpret_cast<const char*>(&zero), 4);
    }
  }
  EXPECT_NE(InputErrorOf([&] { ReadNifti(dir.File("h.nii")); }).find("degenerate"), std::string::npos);
  // And the fuzzer's own inputs (Testing/Fuzz/Regressions/nifti, named in its README).
  const std::filesystem::path kept = std::filesystem::path(NEUROGLOW_SOURCE_DIR) / "Testing/Fuzz/Regressions/nifti";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kept))
  {
    if (entry.path().extension() == ".nii")
    {
      ++files;
      EXPECT_NE(InputErrorOf([&] { ReadNifti(entry.path().string()); }), "") << entry.path();
    }
  }
  EXPECT_GE(files, 1);
}

TEST(Nifti, RefusesA4DFileWhereA3DVolumeIsNeeded)
{
  ScratchDir dir;
  VolumeSeries s;
  s.geometry = ObliqueVolume().GetGeometry();
  s.trSeconds = 2.0;
  s.volumes = { ObliqueVolume(), ObliqueVolume() };
  WriteNifti(dir.File("run.nii"), s);
  EXPECT_NE(InputErrorOf([&] { ReadNiftiVolume(dir.File("run.nii")); }).find("3D volume is needed"), std::string::npos);
}

TEST(NiftiRealData, Colin27IsA1mmGridOf181x217x181InMniSpace)
{
  const std::string path = DataFile("ch2.nii.gz");
  NEUROGLOW_REQUIRE_DATA(path);
  const NiftiFile f = ReadNifti(path);
  const Geometry& g = f.series.geometry;
  EXPECT_EQ(g.dims, (std::array<int, 3>{ 181, 217, 181 }));
  for (double s : g.spacing)
  {
    EXPECT_DOUBLE_EQ(s, 1.0);
  }
  EXPECT_EQ(f.storedType, "uint8");
  // Colin27 in MNI space: the anterior commissure (world 0,0,0) lies inside the grid, and
  // the grid spans the whole head (about 180 mm left-right).
  const auto b = g.WorldBounds();
  EXPECT_NEAR(b[1] - b[0], 180.0, 1e-6);
  EXPECT_LT(b[0], 0.0);
  EXPECT_GT(b[1], 0.0);
  EXPECT_LT(b[2], 0.0);
  EXPECT_GT(b[3], 0.0);
  EXPECT_TRUE(g.direction.isApprox(Eigen::Matrix3d::Identity()));
}

TEST(NiftiRealData, NitimeRunHas40VolumesAtATrOf1_35Seconds)
{
  const std::string path = DataFile("fmri1.nii.gz");
  NEUROGLOW_REQUIRE_DATA(path);
  const NiftiFile f = ReadNifti(path);
  EXPECT_EQ(f.series.volumes.size(), 40u);
  EXPECT_DOUBLE_EQ(f.series.trSeconds, 1.35);
  EXPECT_EQ(f.series.geometry.dims, (std::array<int, 3>{ 10, 10, 18 }));
  // Its qform is oblique: the direction is a rotation, not the identity.
  EXPECT_NEAR(std::abs(f.series.geometry.direction.determinant()), 1.0, 1e-5);
  EXPECT_FALSE(f.series.geometry.direction.isApprox(Eigen::Matrix3d::Identity(), 1e-2));
}

TEST(NiftiRealData, SclSlopeAndInterceptAreApplied)
{
  const std::string path = DataFile("functional.nii");
  NEUROGLOW_REQUIRE_DATA(path);
  const NiftiFile f = ReadNifti(path);
  EXPECT_EQ(f.storedType, "int16");
  // Stored as integers; with scl_slope applied the values are no longer all integers.
  bool fractional = false;
  for (float x : f.series.volumes[0].Data())
  {
    fractional = fractional || std::abs(x - std::round(x)) > 1e-3;
  }
  EXPECT_TRUE(fractional);
  EXPECT_EQ(f.series.volumes.size(), 20u);
  EXPECT_DOUBLE_EQ(f.series.trSeconds, 2.0);
}

TEST(NiftiRealData, PixdimInMillisecondsLabelledSecondsIsReadAsMilliseconds)
{
  const std::string path = DataFile("example4d.nii.gz");
  NEUROGLOW_REQUIRE_DATA(path);
  const NiftiFile f = ReadNifti(path);
  EXPECT_DOUBLE_EQ(f.series.trSeconds, 2.0);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_NE(f.notes[0].find("ms"), std::string::npos);
}
