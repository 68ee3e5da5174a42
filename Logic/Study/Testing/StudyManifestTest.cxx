// The manifest read back as written, and every participant's presentation order.
#include "StudyManifest.h"

#include "InputError.h"
#include "StudyFiles.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>

using namespace neuroglow;
using neuroglow::testing::InputErrorOf;
using neuroglow::testing::ScratchDir;

namespace
{
StudyManifest Pairs(int count)
{
  StudyManifest m;
  m.seed = 7;
  m.conditions = { { "slices", "mosaic" }, { "dvr", "glow" } };
  for (int n = 0; n < count; ++n)
  {
    StudyPair p;
    p.id = "p" + std::to_string(100 + n);
    p.set = n % 2 ? "B" : "A";
    p.truth = n % 4 < 2 ? PairTruth::Same : PairTruth::Different;
    p.shiftVoxels[0] = p.truth == PairTruth::Different ? 4.0 : 0.0;
    p.centreVoxels[1][2] = 1.5;
    p.images = { { "s1.png", "s2.png" }, { "d1.png", "d2.png" } };
    m.pairs.push_back(p);
  }
  m.made = { { "t1", "ch2.nii.gz" } };
  return m;
}
} // namespace

TEST(StudyManifest, ReadsBackWhatWasWrittenWithItsStimuliTable)
{
  ScratchDir scratch;
  const StudyManifest m = Pairs(4);
  WriteStudyManifest(scratch.Get().string(), m);
  for (const char* image : { "s1.png", "s2.png", "d1.png", "d2.png" })
  {
    std::ofstream(scratch.File(image)) << "x";
  }
  const StudyManifest r = ReadStudyManifest(scratch.Get().string());
  ASSERT_EQ(r.pairs.size(), 4u);
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.ConditionIndex("dvr"), 1);
  EXPECT_EQ(r.ConditionIndex("lao-off"), -1);
  EXPECT_EQ(r.pairs[2].truth, PairTruth::Different);
  EXPECT_DOUBLE_EQ(r.pairs[2].shiftVoxels[0], 4.0);
  EXPECT_DOUBLE_EQ(r.pairs[2].centreVoxels[1][2], 1.5);
  EXPECT_EQ(r.pairs[3].images[1].second, "d2.png");
  const std::string tsv = ReadTextFile(scratch.File("stimuli.tsv"));
  EXPECT_EQ(tsv.substr(0, tsv.find('\n')),
    "id\tset\ttruth\tshift_x\tshift_y\tshift_z\tslices_first\tslices_second\tdvr_first\tdvr_second");
  EXPECT_NE(tsv.find("p102\tA\tdifferent\t4\t0\t0\ts1.png\ts2.png\td1.png\td2.png\n"), std::string::npos) << tsv;
}

TEST(StudyManifest, AMissingImageOrManifestIsOneClearLine)
{
  ScratchDir scratch;
  EXPECT_NE(
    InputErrorOf([&] { ReadStudyManifest(scratch.Get().string()); }).find("no study manifest"), std::string::npos);
  WriteStudyManifest(scratch.Get().string(), Pairs(2));
  EXPECT_NE(
    InputErrorOf([&] { ReadStudyManifest(scratch.Get().string()); }).find("pair p100's image s1.png does not exist"),
    std::string::npos);
  std::ofstream(scratch.File("study.json")) << "{ not json";
  EXPECT_NE(InputErrorOf([&] { ReadStudyManifestTruth(scratch.Get().string()); }).find("not a study manifest"),
    std::string::npos);
}

TEST(StudyManifest, EachParticipantSeesEveryPairOncePerPartInAnOrderOfTheirOwn)
{
  const StudyManifest m = Pairs(50);
  const std::vector<StudyTrial> a = PresentationOrder(m, "01", { 1, 0 });
  ASSERT_EQ(a.size(), 100u);
  for (int part = 0; part < 2; ++part)
  {
    std::set<int> seen;
    for (int n = 0; n < 50; ++n)
    {
      const StudyTrial& t = a[static_cast<std::size_t>(50 * part + n)];
      EXPECT_EQ(t.part, part);
      EXPECT_EQ(t.condition, part == 0 ? 1 : 0);
      seen.insert(t.pair);
    }
    EXPECT_EQ(seen.size(), 50u);
  }
  const auto pairsOf = [](const std::vector<StudyTrial>& trials) {
    std::vector<int> pairs;
    for (const StudyTrial& t : trials)
    {
      pairs.push_back(t.pair);
    }
    return pairs;
  };
  EXPECT_EQ(pairsOf(PresentationOrder(m, "01", { 1, 0 })), pairsOf(a)); // a rerun shows the same order
  EXPECT_NE(pairsOf(PresentationOrder(m, "02", { 1, 0 })), pairsOf(a));
  EXPECT_NE(InputErrorOf([&] { PresentationOrder(m, "01", { 2 }); }), "");
}
