// Regions of interest: the half-voxel rule against a brute count, clusters, the top fraction,
// and the AAL label list as MRIcron ships it.
#include "RegionOfInterest.h"

#include "TestData.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace neuroglow
{
namespace
{
Geometry Grid(std::array<int, 3> dims, double spacing, std::array<double, 3> origin = { 0.0, 0.0, 0.0 })
{
  Geometry g;
  g.dims = dims;
  g.spacing = { spacing, spacing, spacing };
  g.origin = origin;
  return g;
}

// A 0.25 mm mask of the box [lo, hi) (mm, each axis).
Volume BoxMask(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
{
  Volume mask(Grid({ 120, 120, 120 }, 0.25, { 0.125, 0.125, 0.125 }));
  for (int k = 0; k < 120; ++k)
    for (int j = 0; j < 120; ++j)
      for (int i = 0; i < 120; ++i)
      {
        const Eigen::Vector3d p = mask.GetGeometry().IndexToWorld(Eigen::Vector3d(i, j, k));
        mask.At(i, j, k) = (p.array() >= lo.array()).all() && (p.array() < hi.array()).all() ? 1.0f : 0.0f;
      }
  return mask;
}
} // namespace

TEST(RegionOfInterest, TakesTheFmriVoxelsAtLeastHalfInsideAMaskInAnotherWorld)
{
  // fMRI: 3 mm voxels whose faces lie at 0, 3, 6, ... mm (centres at 1.5 + 3 n).
  const Geometry fmri = Grid({ 10, 10, 10 }, 3.0, { 1.5, 1.5, 1.5 });
  // The box covers voxels 2..4 whole on each axis, and 2/3 of voxel 5 in x only.
  const Volume mask = BoxMask({ 6.0, 6.0, 6.0 }, { 17.0, 15.0, 15.0 });
  const RegionOfInterest whole = RegionFromMask("box", mask, fmri, Eigen::Matrix4d::Identity());
  // Brute force: the voxels whose fraction inside (product of the axis overlaps) is >= 1/2.
  std::vector<std::size_t> expected;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i)
      {
        const auto overlap = [](int n, double lo, double hi) {
          return std::max(0.0, std::min(hi, 3.0 * (n + 1)) - std::max(lo, 3.0 * n)) / 3.0;
        };
        if (overlap(i, 6, 17) * overlap(j, 6, 15) * overlap(k, 6, 15) >= 0.5)
          expected.push_back(static_cast<std::size_t>(i + 10 * (j + 10 * k)));
      }
  EXPECT_EQ(whole.voxels, expected);
  EXPECT_EQ(whole.voxels.size(), 4u * 3u * 3u);

  // The same mask in a world shifted by 3 mm in y (a T1 world): one voxel row further.
  Eigen::Matrix4d fmriToMask = Eigen::Matrix4d::Identity();
  fmriToMask(1, 3) = -3.0;
  const RegionOfInterest moved = RegionFromMask("box", mask, fmri, fmriToMask);
  ASSERT_EQ(moved.voxels.size(), whole.voxels.size());
  EXPECT_EQ(moved.voxels.front(), whole.voxels.front() + 10);
}

TEST(RegionOfInterest, RefusesAMaskOutsideTheFieldOfView)
{
  const Geometry fmri = Grid({ 4, 4, 4 }, 3.0, { 1.5, 1.5, 1.5 });
  const Volume mask = BoxMask({ 20.0, 20.0, 20.0 }, { 29.0, 29.0, 29.0 });
  EXPECT_NE(testing::InputErrorOf([&] {
    RegionFromMask("motor", mask, fmri, Eigen::Matrix4d::Identity());
  }).find("region motor: no fMRI voxel"),
    std::string::npos);
}

TEST(RegionOfInterest, ClusterAtHoldsOnlyTheConnectedVoxelsAboveThreshold)
{
  Volume map(Grid({ 8, 8, 8 }, 2.0));
  map.At(1, 1, 1) = 0.8f;
  map.At(2, 1, 1) = -0.9f; // |map| counts
  map.At(2, 2, 1) = 0.7f;
  map.At(3, 3, 3) = 0.9f; // diagonal to (2, 2, 1)'s neighbours only: another cluster
  map.At(1, 2, 1) = 0.2f; // below
  const RegionOfInterest c = ClusterAt("click", map, 0.5f, { 2, 1, 1 });
  const std::vector<std::size_t> expected{ map.Offset(1, 1, 1), map.Offset(2, 1, 1), map.Offset(2, 2, 1) };
  EXPECT_EQ(c.voxels, expected);
  EXPECT_FALSE(testing::InputErrorOf([&] { ClusterAt("click", map, 0.5f, { 1, 2, 1 }); }).empty());
}

TEST(RegionOfInterest, TopFractionKeepsTheHighestMapValues)
{
  Volume map(Grid({ 10, 1, 1 }, 2.0));
  RegionOfInterest region{ "all", {} };
  for (int i = 0; i < 10; ++i)
  {
    map.At(i, 0, 0) = static_cast<float>((i * 7) % 10); // 0 7 4 1 8 5 2 9 6 3
    region.voxels.push_back(static_cast<std::size_t>(i));
  }
  const RegionOfInterest top = TopFraction(region, map, 0.3);
  EXPECT_EQ(top.voxels, (std::vector<std::size_t>{ 1, 4, 7 })); // values 7, 8, 9
  EXPECT_EQ(TopFraction(region, map, 0.01).voxels, (std::vector<std::size_t>{ 7 }));
}

TEST(RegionOfInterest, FindsAalLabelsByNameAndSuggestsCloseOnes)
{
  const std::string labels = testing::DataFile("aal.nii.txt");
  EXPECT_EQ(AtlasLabelNumber(labels, "Precentral_L"), 1);
  EXPECT_EQ(AtlasLabelNumber(labels, "precentral_r"), 2);
  const std::string why = testing::InputErrorOf([&] { AtlasLabelNumber(labels, "Precentral"); });
  EXPECT_NE(why.find("no region named Precentral"), std::string::npos);
  EXPECT_NE(why.find("Precentral_L"), std::string::npos);
}

TEST(RegionOfInterest, LabelMaskMarksExactlyTheLabelsVoxels)
{
  Volume atlas(Grid({ 3, 1, 1 }, 1.0));
  atlas.At(0, 0, 0) = 1.0f;
  atlas.At(1, 0, 0) = 2.0f;
  atlas.At(2, 0, 0) = 1.0f;
  const Volume mask = LabelMask(atlas, 1);
  EXPECT_EQ(mask.Data(), (std::vector<float>{ 1.0f, 0.0f, 1.0f }));
  EXPECT_FALSE(testing::InputErrorOf([&] { LabelMask(atlas, 7); }).empty());
}

} // namespace neuroglow
