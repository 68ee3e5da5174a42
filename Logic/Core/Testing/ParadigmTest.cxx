#include "Paradigm.h"

#include <gtest/gtest.h>

using neuroglow::BlockParadigm;
using neuroglow::CanonicalHrf;
using neuroglow::ParadigmBlock;

TEST(CanonicalHrf, PeaksAtFiveSecondsAndUndershootsAfterwards)
{
  double peakT = 0.0, peak = 0.0;
  for (double t = 0.0; t < 30.0; t += 0.01)
  {
    if (CanonicalHrf(t) > peak)
    {
      peak = CanonicalHrf(t);
      peakT = t;
    }
  }
  EXPECT_NEAR(peakT, 5.0, 0.1); // mode of Gamma(6,1) is 5 s
  EXPECT_LT(CanonicalHrf(15.0), 0.0);
  EXPECT_EQ(CanonicalHrf(-1.0), 0.0);
}

TEST(BlockParadigm, TaskFirstAndRestFirstAreOpposite)
{
  BlockParadigm taskFirst;
  BlockParadigm restFirst;
  restFirst.taskFirst = false;
  for (double t : { 0.0, 5.0, 19.9, 20.0, 39.9, 40.0, 65.0 })
  {
    EXPECT_NE(taskFirst.IsTask(t), restFirst.IsTask(t)) << t;
  }
  EXPECT_TRUE(taskFirst.IsTask(0.0));
  EXPECT_FALSE(taskFirst.IsTask(20.0));
  EXPECT_FALSE(taskFirst.IsTask(-1.0));
}

TEST(BlockParadigm, ResponseIsDelayedAndReachesThePlateauInLongBlocks)
{
  BlockParadigm longBlocks;
  longBlocks.periodS = 200.0;
  longBlocks.taskS = 100.0;
  EXPECT_NEAR(longBlocks.Response(0.0), 0.0, 1e-9);
  EXPECT_LT(longBlocks.Response(2.0), 0.2);          // haemodynamic delay
  EXPECT_NEAR(longBlocks.Response(60.0), 1.0, 1e-3); // sustained task
  EXPECT_LT(longBlocks.Response(140.0), 0.05);       // back to baseline during rest

  BlockParadigm paper; // 20 s on / 20 s off
  double hi = 0.0;
  for (double t = 40.0; t < 80.0; t += 0.5)
  {
    hi = std::max(hi, paper.Response(t));
  }
  // The undershoot of the HRF falls in the rest block, so the peak exceeds the plateau, but
  // never beyond (positive lobe)/(positive - negative lobe) = 1 / (1 - 1/6) = 1.2.
  EXPECT_GT(hi, 1.0);
  EXPECT_LT(hi, 1.2);
}

TEST(BlockParadigm, ListsTheBlocksOfASpanClippedToIt)
{
  BlockParadigm p; // 40 s period, 20 s task first
  const auto blocks = p.Blocks(30.0, 85.0);
  ASSERT_EQ(blocks.size(), 4u);
  EXPECT_DOUBLE_EQ(blocks[0].onsetS, 30.0); // the first rest block, from the span's start
  EXPECT_DOUBLE_EQ(blocks[0].durationS, 10.0);
  EXPECT_FALSE(blocks[0].task);
  EXPECT_DOUBLE_EQ(blocks[1].onsetS, 40.0);
  EXPECT_TRUE(blocks[1].task);
  EXPECT_DOUBLE_EQ(blocks[3].onsetS, 80.0);
  EXPECT_DOUBLE_EQ(blocks[3].durationS, 5.0);
  EXPECT_TRUE(blocks[3].task);
  for (const ParadigmBlock& b : blocks) // the same answer as IsTask in each block's middle
  {
    EXPECT_EQ(b.task, p.IsTask(b.onsetS + 0.5 * b.durationS));
  }
  EXPECT_TRUE(p.Blocks(10.0, 10.0).empty());
}
