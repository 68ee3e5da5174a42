// The feedback's options: the flags' forms, their round trip through session_command.json,
// and atlas regions carried through the co-registration chain.
#include "FeedbackOptions.h"

#include "NiftiIO.h"
#include "TestData.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

namespace neuroglow
{

TEST(FeedbackOptions, ParsesTheFlagsAndRefusesMalformedOnes)
{
  EXPECT_EQ(ParseRoiSpec("/data/m1_mask.nii.gz").name, "m1_mask");
  EXPECT_EQ(ParseRoiSpec("/data/m1.nii,hand").name, "hand");
  EXPECT_EQ(ParseRoiSpec("aal:Precentral_L").name, "Precentral_L");
  EXPECT_EQ(ParseRoiSpec("aal:Precentral_L").source, "aal:Precentral_L");
  EXPECT_FALSE(testing::InputErrorOf([] { ParseRoiSpec("m.nii,"); }).empty());
  FeedbackSettings s;
  ParseSmoothing("ema:0.3", s);
  EXPECT_EQ(s.smoothing, FeedbackSmoothing::Exponential);
  EXPECT_EQ(s.smoothingParameter, 0.3);
  ParseBaseline("first:20", s);
  EXPECT_EQ(s.baselineFirstS, 20.0);
  ParseRange("-2,5", s);
  EXPECT_EQ(s.clampLow, -2.0);
  EXPECT_EQ(s.clampHigh, 5.0);
  EXPECT_FALSE(testing::InputErrorOf([&] { ParseRange("5,-2", s); }).empty());
  EXPECT_FALSE(testing::InputErrorOf([&] { ParseSmoothing("ema", s); }).empty());
  EXPECT_FALSE(testing::InputErrorOf([&] { ParseBaseline("first:0", s); }).empty());
  EXPECT_NE(
    testing::InputErrorOf([] { ParseFeedbackKind("bold"); }).find("psc, stat or difference"), std::string::npos);
}

TEST(FeedbackOptions, RoundTripsThroughJson)
{
  FeedbackOptions o;
  o.regions = { ParseRoiSpec("aal:Precentral_L"), ParseRoiSpec("/x/ref.nii.gz,ref") };
  o.destination = "udp://127.0.0.1:5005";
  o.settings.kind = FeedbackKind::Difference;
  ParseSmoothing("kalman:0.2", o.settings);
  o.settings.clampHigh = 4.0; // low stays open (-inf)
  o.topFraction = 0.25;
  const FeedbackOptions back = FeedbackOptionsFromJson(nlohmann::json::parse(FeedbackOptionsJson(o).dump()), "test");
  ASSERT_EQ(back.regions.size(), 2u);
  EXPECT_EQ(back.regions[1].name, "ref");
  EXPECT_EQ(back.destination, o.destination);
  EXPECT_EQ(back.settings.kind, FeedbackKind::Difference);
  EXPECT_EQ(back.settings.smoothing, FeedbackSmoothing::Kalman);
  EXPECT_NEAR(back.settings.smoothingParameter, 0.2, 1e-6);
  EXPECT_TRUE(std::isinf(back.settings.clampLow));
  EXPECT_EQ(back.settings.clampHigh, 4.0);
  EXPECT_EQ(back.topFraction, 0.25);
}

TEST(FeedbackOptions, AtlasRegionsFollowTheRegistrationToTheTemplate)
{
  FeedbackOptions o;
  o.regions = { ParseRoiSpec("aal:Precentral_L") };
  const std::string atlasFolder = std::string(NEUROGLOW_DATA_DIR);
  const Volume atlas = ReadNiftiVolume(testing::DataFile("aal.nii.gz"));
  // A 4 mm fMRI grid over the template's world.
  Geometry fmri;
  fmri.dims = { 46, 55, 46 };
  fmri.spacing = { 4.0, 4.0, 4.0 };
  const auto bounds = atlas.GetGeometry().WorldBounds();
  fmri.origin = { bounds[0], bounds[2], bounds[4] };
  const auto regions = ResolveRegions(o, fmri, Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity(), atlasFolder);
  ASSERT_EQ(regions.size(), 1u);
  // Most of the region's voxel centres carry the label; the region is left (x < 0 in RAS).
  long labelled = 0;
  double meanX = 0.0;
  for (const std::size_t v : regions[0].voxels)
  {
    const Eigen::Vector3d ijk(double(v % 46), double(v / 46 % 55), double(v / (46 * 55)));
    const Eigen::Vector3d world = fmri.IndexToWorld(ijk);
    const Eigen::Vector4d a = atlas.GetGeometry().WorldToIndex() * world.homogeneous();
    labelled += atlas.NearestIndex(a.head<3>()) == 1.0f ? 1 : 0;
    meanX += world.x() / regions[0].voxels.size();
  }
  EXPECT_GT(regions[0].voxels.size(), 100u);
  EXPECT_GT(labelled, static_cast<long>(0.8 * regions[0].voxels.size()));
  EXPECT_LT(meanX, -20.0);
  // A T1 whose world is the template's moved 12 mm to the right: the region moves 12 mm left
  // in T1 (= fMRI) world, 3 voxels.
  Eigen::Matrix4d t1ToTemplate = Eigen::Matrix4d::Identity();
  t1ToTemplate(0, 3) = 12.0;
  const auto moved = ResolveRegions(o, fmri, Eigen::Matrix4d::Identity(), t1ToTemplate, atlasFolder);
  ASSERT_EQ(moved[0].voxels.size(), regions[0].voxels.size());
  EXPECT_EQ(moved[0].voxels.front() + 3, regions[0].voxels.front());
  EXPECT_NE(testing::InputErrorOf([&] {
    ResolveRegions(o, fmri, Eigen::Matrix4d::Identity(), std::nullopt, atlasFolder);
  }).find("registration to the Colin27 template"),
    std::string::npos);
}

} // namespace neuroglow
