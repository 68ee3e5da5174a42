// The slice mosaic: orientation as at the console, the overlay exactly where the shown map
// is (against a per-pixel nearest-voxel reference), pixels and world points round-trip, PNG.
#include "InputError.h"
#include "SliceMosaic.h"
#include "TestData.h"

#include <Eigen/Geometry>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace neuroglow;
using namespace neuroglow::testing;

namespace
{
// A 2 mm T1 with a 60 x 80 x 40 mm head at its centre, brighter in the patient's right half.
Volume BoxHead()
{
  Geometry g;
  g.dims = { 40, 50, 30 };
  g.spacing = { 2.0, 2.0, 2.0 };
  g.origin = { -40.0, -50.0, -30.0 };
  Volume t1(g);
  for (int k = 5; k < 25; ++k)
  {
    for (int j = 5; j < 45; ++j)
    {
      for (int i = 5; i < 35; ++i)
      {
        t1.At(i, j, k) = g.origin[0] + 2.0 * i > 0.0 ? 200.0f : 100.0f; // x > 0: the right
      }
    }
  }
  return t1;
}

const std::uint8_t* Pixel(const MosaicImage& image, int x, int y)
{
  return &image.rgb[3 * (static_cast<std::size_t>(y) * image.width + x)];
}
} // namespace

TEST(SliceMosaic, ShowsThePatientsRightOnTheLeftAnteriorUpAndInferiorSlicesFirst)
{
  const SliceMosaic mosaic(BoxHead(), 8, 4);
  EXPECT_EQ(mosaic.Slices(), 8);
  const auto topLeft = mosaic.WorldAt(0, 0);
  const auto right = mosaic.WorldAt(5, 0);
  const auto below = mosaic.WorldAt(0, 5);
  ASSERT_TRUE(topLeft && right && below);
  EXPECT_LT(right->x(), topLeft->x());   // moving right on screen goes to the patient's left
  EXPECT_LT(below->y(), topLeft->y());   // moving down goes posterior
  EXPECT_NEAR(topLeft->x(), 28.0, 1e-9); // the head's right edge: voxel 34's centre
  EXPECT_NEAR(topLeft->y(), 38.0, 1e-9); // its anterior edge
  EXPECT_LT(mosaic.SliceZMm(0), mosaic.SliceZMm(7));
  const MosaicImage image = mosaic.Compose(nullptr, Eigen::Matrix4d::Identity());
  const auto rightSide = mosaic.PixelAt({ 15.0, 0.0, mosaic.SliceZMm(3) });
  const auto leftSide = mosaic.PixelAt({ -15.0, 0.0, mosaic.SliceZMm(3) });
  ASSERT_TRUE(rightSide && leftSide);
  EXPECT_LT((*rightSide)[0], (*leftSide)[0]);
  EXPECT_EQ(Pixel(image, (*rightSide)[0], (*rightSide)[1])[0], 255); // 200 is the 98th percentile: white
  EXPECT_NEAR(Pixel(image, (*leftSide)[0], (*leftSide)[1])[0], 128, 1);
}

TEST(SliceMosaic, PixelsAndWorldPointsRoundTrip)
{
  const SliceMosaic mosaic(BoxHead(), 6, 3);
  int inside = 0;
  for (int y = 0; y < mosaic.Height(); y += 3)
  {
    for (int x = 0; x < mosaic.Width(); x += 3)
    {
      if (const auto w = mosaic.WorldAt(x, y))
      {
        ++inside;
        const auto back = mosaic.PixelAt(*w);
        ASSERT_TRUE(back) << x << "," << y;
        EXPECT_EQ((*back)[0], x);
        EXPECT_EQ((*back)[1], y);
      }
    }
  }
  EXPECT_GT(inside, 100);
  EXPECT_FALSE(mosaic.PixelAt({ 500.0, 0.0, 0.0 }));
  EXPECT_FALSE(mosaic.WorldAt(-1, 0));
}

TEST(SliceMosaic, ColoursExactlyThePixelsWhoseNearestFmriVoxelIsShown)
{
  const SliceMosaic mosaic(BoxHead(), 10, 5);
  Geometry fmri;
  fmri.dims = { 16, 20, 10 };
  fmri.spacing = { 4.0, 4.0, 4.0 };
  fmri.origin = { -30.3, -38.7, -18.1 };
  Volume shown(fmri);
  shown.At(4, 6, 3) = 0.95f;
  shown.At(5, 6, 3) = 0.92f;
  shown.At(10, 12, 6) = -0.97f;
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  fmriToT1.block<3, 1>(0, 3) = Eigen::Vector3d(1.3, -2.1, 0.7);
  const MosaicImage image = mosaic.Compose(&shown, fmriToT1);
  ASSERT_EQ(image.width, mosaic.Width());
  // The reference: each pixel's world point into the fMRI grid by hand, nearest voxel by rounding.
  int red = 0, blue = 0, wrong = 0;
  for (int y = 0; y < image.height; ++y)
  {
    for (int x = 0; x < image.width; ++x)
    {
      const auto w = mosaic.WorldAt(x, y);
      float expected = 0.0f;
      if (w)
      {
        const Eigen::Vector3d f = *w - fmriToT1.block<3, 1>(0, 3);
        int ijk[3];
        bool on = true;
        for (int a = 0; a < 3; ++a)
        {
          ijk[a] = static_cast<int>(std::lround((f[a] - fmri.origin[a]) / fmri.spacing[a]));
          on = on && ijk[a] >= 0 && ijk[a] < fmri.dims[a];
        }
        expected = on ? shown.At(ijk[0], ijk[1], ijk[2]) : 0.0f;
      }
      const std::uint8_t* p = Pixel(image, x, y);
      const bool grey = p[0] == p[1] && p[1] == p[2];
      if (expected > 0.0f)
      {
        ++red;
        wrong += !(p[0] == 255 && p[2] == 0);
      }
      else if (expected < 0.0f)
      {
        ++blue;
        wrong += !(p[0] == 0 && p[2] == 255);
      }
      else
      {
        wrong += !grey;
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(red, 4);
  EXPECT_GT(blue, 4);
}

TEST(SliceMosaic, WritesAPngThatReadsBackAndSaysWhyItCannot)
{
  ScratchDir scratch;
  const SliceMosaic mosaic(BoxHead(), 4, 2);
  const MosaicImage image = mosaic.Compose(nullptr, Eigen::Matrix4d::Identity());
  const std::string path = scratch.File("mosaic.png");
  WritePng(path, image);
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* read = reader->GetOutput();
  ASSERT_EQ(read->GetDimensions()[0], image.width);
  ASSERT_EQ(read->GetDimensions()[1], image.height);
  // VTK's first row is the bottom one.
  const int x = image.width / 3, y = image.height / 4;
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_EQ(read->GetScalarComponentAsDouble(x, image.height - 1 - y, 0, c), Pixel(image, x, y)[c]);
  }
  try
  {
    WritePng(scratch.File("no/such/folder/m.png"), image);
    FAIL() << "an unwritable path was accepted";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("no/such/folder/m.png"), std::string::npos);
  }
}

TEST(SliceMosaic, RefusesAnEmptyT1)
{
  Geometry g;
  g.dims = { 8, 8, 8 };
  EXPECT_THROW(SliceMosaic{ Volume(g) }, InputError);
  EXPECT_THROW(SliceMosaic{ Volume() }, InputError);
}
