#include "MaskMorphology.h"

#include <gtest/gtest.h>

#include <random>

using namespace neuroglow;

namespace
{
// A random mask of `fraction` inside on a small grid.
VoxelMask RandomMask(const std::array<int, 3>& dims, double fraction, unsigned seed)
{
  std::mt19937 random(seed);
  std::bernoulli_distribution inside(fraction);
  VoxelMask mask(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  for (auto& m : mask)
  {
    m = inside(random) ? 1 : 0;
  }
  return mask;
}

std::size_t At(const std::array<int, 3>& d, int i, int j, int k)
{
  return static_cast<std::size_t>(i) + static_cast<std::size_t>(d[0]) * (j + static_cast<std::size_t>(d[1]) * k);
}
} // namespace

TEST(MaskMorphology, LargestComponentAgreesWithTheRelaxedLabelsOnRandomMasks)
{
  const std::array<int, 3> dims{ 13, 11, 9 };
  for (unsigned seed = 1; seed <= 6; ++seed)
  {
    const VoxelMask mask = RandomMask(dims, 0.2 + 0.08 * seed, seed);
    EXPECT_EQ(LargestComponent(mask, dims), LargestComponentReference(mask, dims)) << "seed " << seed;
  }
}

TEST(MaskMorphology, FilledHolesAgreesWithTheRelaxedLabelsOnRandomMasks)
{
  const std::array<int, 3> dims{ 12, 10, 11 };
  for (unsigned seed = 1; seed <= 6; ++seed)
  {
    const VoxelMask mask = RandomMask(dims, 0.3 + 0.08 * seed, 100 + seed);
    EXPECT_EQ(FilledHoles(mask, dims), FilledHolesReference(mask, dims)) << "seed " << seed;
  }
}

TEST(MaskMorphology, AHollowBoxIsFilledAndASeparateSpeckIsDropped)
{
  const std::array<int, 3> dims{ 10, 10, 10 };
  VoxelMask mask(1000, 0);
  for (int k = 2; k <= 7; ++k)
  {
    for (int j = 2; j <= 7; ++j)
    {
      for (int i = 2; i <= 7; ++i)
      {
        const bool shell = i == 2 || i == 7 || j == 2 || j == 7 || k == 2 || k == 7;
        mask[At(dims, i, j, k)] = shell ? 1 : 0;
      }
    }
  }
  mask[At(dims, 0, 0, 0)] = 1; // a speck, not touching the box
  const VoxelMask largest = LargestComponent(mask, dims);
  EXPECT_EQ(CountInside(largest), 6u * 6u * 6u - 4u * 4u * 4u);
  EXPECT_EQ(largest[At(dims, 0, 0, 0)], 0);
  const VoxelMask filled = FilledHoles(largest, dims);
  EXPECT_EQ(CountInside(filled), 6u * 6u * 6u);
  EXPECT_EQ(filled[At(dims, 4, 4, 4)], 1);
}

TEST(MaskMorphology, DiceIsTwiceTheOverlapOverTheSizes)
{
  const VoxelMask a{ 1, 1, 1, 0, 0, 0 }, b{ 0, 1, 1, 1, 1, 0 };
  EXPECT_DOUBLE_EQ(Dice(a, b), 2.0 * 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(Dice(a, a), 1.0);
  EXPECT_DOUBLE_EQ(Dice(VoxelMask(6, 0), VoxelMask(6, 0)), 1.0);
  EXPECT_THROW(Dice(a, VoxelMask(5, 0)), std::invalid_argument);
}
