// The study's patterns on a synthetic grid: the sets' shifts exactly, the noise within its
// bounds, the clusters where the masks allow, the same patterns for the same seed.
#include "StudyPatterns.h"

#include "InputError.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace neuroglow;
using neuroglow::testing::InputErrorOf;

namespace
{
Geometry Grid()
{
  Geometry g;
  g.dims = { 40, 40, 30 };
  g.spacing = { 3.75, 3.75, 3.75 };
  return g;
}

// A ball of "brain" (value 1) of `radiusMm` around the grid's centre, on a 1 mm grid.
Volume Ball(double radiusMm)
{
  Geometry g;
  g.dims = { 150, 150, 112 };
  Volume v(g);
  const Eigen::Vector3d centre(0.5 * 39 * 3.75, 0.5 * 39 * 3.75, 0.5 * 29 * 3.75);
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i)
        v.At(i, j, k) = (Eigen::Vector3d(i, j, k) - centre).norm() <= radiusMm ? 1.0f : 0.0f;
  return v;
}

std::vector<std::vector<char>> Everywhere()
{
  return { std::vector<char>(Grid().VoxelCount(), 1), std::vector<char>(Grid().VoxelCount(), 1) };
}
} // namespace

TEST(StudyPatterns, DifferentPairsDifferByTheirSetsShiftAndSamePairsByTheNoiseAlone)
{
  PatternSettings s;
  s.pairs = 20;
  const std::vector<PatternPair> pairs = MakePatternPairs(Grid(), Everywhere(), s);
  ASSERT_EQ(pairs.size(), 20u);
  int perSet[2] = { 0, 0 }, different = 0;
  for (const PatternPair& p : pairs)
  {
    const bool a = p.pair.set == "A";
    perSet[a ? 0 : 1] += 1;
    different += p.pair.truth == PairTruth::Different;
    const double size[3] = { a ? 4.0 : 10.0, a ? 4.0 : 10.0, a ? 1.0 : 1.5 };
    for (int axis = 0; axis < 3; ++axis)
    {
      const double shift = p.pair.shiftVoxels[axis];
      EXPECT_DOUBLE_EQ(std::fabs(shift), p.pair.truth == PairTruth::Different ? size[axis] : 0.0) << p.pair.id;
      // The drawn centres: the shift plus each pattern's jitter (at most 0.25 voxel per axis).
      EXPECT_LE(std::fabs(p.planned[1][axis] - p.planned[0][axis] - shift), 2 * s.jitterVoxels + 1e-12) << p.pair.id;
      // The maps' centroids: that, and what the shape's noise and the voxels move them by.
      const double seen = p.pair.centreVoxels[1][axis] - p.pair.centreVoxels[0][axis];
      EXPECT_LE(std::fabs(seen - shift), 1.0) << p.pair.id << " axis " << axis;
    }
    EXPECT_EQ(MapCentroid(p.first)[0], p.pair.centreVoxels[0][0]);
    EXPECT_NE(p.first.Data(), p.second.Data()) << p.pair.id << ": even a same pair differs by its noise";
  }
  EXPECT_EQ(perSet[0], 10);
  EXPECT_EQ(perSet[1], 10);
  EXPECT_EQ(different, 10);
}

TEST(StudyPatterns, FiftyPairsAreTwentyFiveSameAndTwentyFiveDifferent)
{
  PatternSettings s; // the paper's 50
  s.radiusVoxels = 1.0;
  const std::vector<PatternPair> pairs = MakePatternPairs(Grid(), Everywhere(), s);
  int a = 0, different = 0;
  for (const PatternPair& p : pairs)
  {
    a += p.pair.set == "A";
    different += p.pair.truth == PairTruth::Different;
  }
  EXPECT_EQ(a, 25);
  EXPECT_EQ(different, 25);
  EXPECT_EQ(pairs.front().pair.id, "p001");
  EXPECT_EQ(pairs.back().pair.id, "p050");
}

TEST(StudyPatterns, BothCentresOfAPairLieInTheMaskOfItsView)
{
  std::vector<std::vector<char>> where = Everywhere();
  const Geometry g = Grid();
  for (std::size_t v = 0; v < where[0].size(); ++v) // view 0: the half i < 20 only; view 1: i >= 20
  {
    where[0][v] = static_cast<int>(v % 40) < 20;
    where[1][v] = !where[0][v];
  }
  PatternSettings s;
  s.pairs = 10;
  for (const PatternPair& p : MakePatternPairs(g, where, s))
  {
    const double shifted = p.base[0] + p.pair.shiftVoxels[0];
    EXPECT_TRUE(p.view == 0 ? p.base[0] < 20 && shifted < 20 : p.base[0] >= 20) << p.pair.id;
  }
}

TEST(StudyPatterns, TheSameSeedGivesTheSamePatterns)
{
  PatternSettings s;
  s.pairs = 4;
  const auto a = MakePatternPairs(Grid(), Everywhere(), s), b = MakePatternPairs(Grid(), Everywhere(), s);
  s.seed = 2;
  const auto c = MakePatternPairs(Grid(), Everywhere(), s);
  EXPECT_EQ(a[3].second.Data(), b[3].second.Data());
  EXPECT_NE(a[3].second.Data(), c[3].second.Data());
}

TEST(StudyPatterns, NoRoomOrAnOddCountIsOneClearLine)
{
  PatternSettings s;
  s.pairs = 3;
  EXPECT_NE(
    InputErrorOf([&] { MakePatternPairs(Grid(), Everywhere(), s); }).find("positive even number"), std::string::npos);
  s.pairs = 2;
  const std::vector<std::vector<char>> nowhere(2, std::vector<char>(Grid().VoxelCount(), 0));
  EXPECT_NE(InputErrorOf([&] { MakePatternPairs(Grid(), nowhere, s); }).find("no room"), std::string::npos);
}

TEST(StudyPatterns, OnlyTheOuterShellOfTheBrainIsVisibleFromOutside)
{
  const Volume ball = Ball(50.0);
  const Geometry g = Grid();
  const std::vector<char> left = VisibleFromOutside(ball, g, -Eigen::Vector3d::UnitX(), 12.0);
  const Eigen::Vector3d centre(0.5 * 39 * 3.75, 0.5 * 39 * 3.75, 0.5 * 29 * 3.75);
  for (int i = 0; i < g.dims[0]; ++i) // along the row through the centre
  {
    const Eigen::Vector3d world = g.IndexToWorld(Eigen::Vector3d(i, 19, 14));
    const double x = world.x() - centre.x(); // mm from the centre, along the view's axis
    const std::size_t v = static_cast<std::size_t>(i) + 40 * (19 + 40 * 14);
    // Outside the ball: visible (nothing in front). Inside, walking to the patient's left
    // (-x) leaves the ball after x + 50 mm: visible within 12 mm of its left surface only.
    if (std::fabs(x) > 52.0 || (x < -40.0 && x > -49.0))
    {
      EXPECT_TRUE(left[v]) << "x " << x;
    }
    else if (x > -36.0 && x < 49.0)
    {
      EXPECT_FALSE(left[v]) << "x " << x;
    }
  }
}
