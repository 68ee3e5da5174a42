// Scores of hand-written answers against a table, accuracies and d' computed by hand
// (docs/study.md's formulas, worked through in the comments).
#include "StudyScore.h"

#include "InputError.h"
#include "StudyFiles.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace neuroglow;
using neuroglow::testing::InputErrorOf;
using neuroglow::testing::ScratchDir;

namespace
{
// Eight pairs: p1, p2 same and p3, p4 different in set A; p5, p6 same and p7, p8 different in B.
StudyManifest EightPairs()
{
  StudyManifest m;
  m.conditions = { { "slices", "mosaic" }, { "dvr", "glow" } };
  const char* truths = "ssddssdd";
  for (int n = 0; n < 8; ++n)
  {
    StudyPair p;
    p.id = "p" + std::to_string(n + 1);
    p.set = n < 4 ? "A" : "B";
    p.truth = truths[n] == 's' ? PairTruth::Same : PairTruth::Different;
    p.images = { { "a.png", "b.png" }, { "c.png", "d.png" } };
    m.pairs.push_back(p);
  }
  return m;
}

const char* Header = "trial\tpart\tcondition\tpair\tset\ttruth\tresponse\tresponse_time_s\tonset_s\n";

void WriteAnswers(const std::filesystem::path& study, const std::string& participant, const std::string& rows)
{
  const auto folder = study / ("sub-" + participant) / "beh";
  std::filesystem::create_directories(folder);
  std::ofstream(folder / ("sub-" + participant + "_task-compare_beh.tsv")) << Header << rows;
}

// Participant 01: slices A 2 accurate, 1 error, 1 don't know; B 3, 1, 0; dvr A 4, 0, 0; B 3, 0, 1.
const char* Participant01 = "1\t0\tslices\tp1\tA\tsame\tsame\t1.0\t0\n"
                            "2\t0\tslices\tp2\tA\tsame\tdifferent\t2.0\t10\n"
                            "3\t0\tslices\tp3\tA\tdifferent\tdifferent\t3.0\t20\n"
                            "4\t0\tslices\tp4\tA\tdifferent\tdontknow\t4.0\t30\n"
                            "5\t0\tslices\tp5\tB\tsame\tsame\t1.5\t40\n"
                            "6\t0\tslices\tp6\tB\tsame\tsame\tn/a\t50\n"
                            "7\t0\tslices\tp7\tB\tdifferent\tsame\t2.5\t60\n"
                            "8\t0\tslices\tp8\tB\tdifferent\tdifferent\t3.5\t70\n"
                            "9\t1\tdvr\tp1\tA\tsame\tsame\t1\t0\n"
                            "10\t1\tdvr\tp2\tA\tsame\tsame\t1\t10\n"
                            "11\t1\tdvr\tp3\tA\tdifferent\tdifferent\t1\t20\n"
                            "12\t1\tdvr\tp4\tA\tdifferent\tdifferent\t1\t30\n"
                            "13\t1\tdvr\tp5\tB\tsame\tdontknow\t1\t40\n"
                            "14\t1\tdvr\tp6\tB\tsame\tsame\t1\t50\n"
                            "15\t1\tdvr\tp7\tB\tdifferent\tdifferent\t1\t60\n"
                            "16\t1\tdvr\tp8\tB\tdifferent\tdifferent\t1\t70\n";
// Participant 02 (dvr first): slices A 2, 2, 0; B 2, 0, 2; dvr A 3, 1, 0; B 4, 0, 0.
const char* Participant02 = "1\t0\tdvr\tp3\tA\tdifferent\tdifferent\t2\t0\n"
                            "2\t0\tdvr\tp1\tA\tsame\tsame\t2\t10\n"
                            "3\t0\tdvr\tp2\tA\tsame\tsame\t2\t20\n"
                            "4\t0\tdvr\tp4\tA\tdifferent\tsame\t2\t30\n"
                            "5\t0\tdvr\tp5\tB\tsame\tsame\t2\t40\n"
                            "6\t0\tdvr\tp6\tB\tsame\tsame\t2\t50\n"
                            "7\t0\tdvr\tp7\tB\tdifferent\tdifferent\t2\t60\n"
                            "8\t0\tdvr\tp8\tB\tdifferent\tdifferent\t2\t70\n"
                            "9\t1\tslices\tp1\tA\tsame\tdifferent\t3\t0\n"
                            "10\t1\tslices\tp2\tA\tsame\tsame\t3\t10\n"
                            "11\t1\tslices\tp3\tA\tdifferent\tsame\t3\t20\n"
                            "12\t1\tslices\tp4\tA\tdifferent\tdifferent\t3\t30\n"
                            "13\t1\tslices\tp5\tB\tsame\tsame\t3\t40\n"
                            "14\t1\tslices\tp6\tB\tsame\tdontknow\t3\t50\n"
                            "15\t1\tslices\tp7\tB\tdifferent\tdifferent\t3\t60\n"
                            "16\t1\tslices\tp8\tB\tdifferent\tdontknow\t3\t70\n";

struct TwoParticipants : ::testing::Test
{
  ScratchDir scratch;
  void SetUp() override
  {
    WriteStudyManifest(scratch.Get().string(), EightPairs());
    WriteAnswers(scratch.Get(), "02", Participant02);
    WriteAnswers(scratch.Get(), "01", Participant01);
  }
  const StudyCellStatistics& Cell(
    const StudyScores& s, const std::string& p, const std::string& c, const std::string& set)
  {
    for (const auto* cells : { &s.cells, &s.pooled })
    {
      for (const StudyCellStatistics& cell : *cells)
      {
        if (cell.participant == p && cell.condition == c && cell.set == set)
        {
          return cell;
        }
      }
    }
    throw std::runtime_error("no cell " + p + " " + c + " " + set);
  }
};
} // namespace

TEST_F(TwoParticipants, ScoreReproducesTheHandComputedTableInItsOrder)
{
  const StudyScores s = ScoreStudy(scratch.Get().string());
  WriteStudyResults(scratch.Get().string(), s);
  EXPECT_EQ(ReadTextFile(scratch.File("results/table1.tsv")),
    "participant\tcondition\tset\taccurate\terror\tdontknow\n"
    "01\tslices\tA\t2\t1\t1\n"
    "01\tslices\tB\t3\t1\t0\n"
    "01\tdvr\tA\t4\t0\t0\n"
    "01\tdvr\tB\t3\t0\t1\n"
    "02\tslices\tA\t2\t2\t0\n"
    "02\tslices\tB\t2\t0\t2\n"
    "02\tdvr\tA\t3\t1\t0\n"
    "02\tdvr\tB\t4\t0\t0\n");
  for (const char* file : { "statistics.tsv", "comparisons.tsv", "accuracy.png", "dprime.png", "response_times.png" })
  {
    EXPECT_TRUE(std::filesystem::file_size(scratch.File(std::string("results/") + file)) > 100) << file;
  }
  const std::string report = ReadTextFile(scratch.File("results/report.md"));
  EXPECT_NE(report.find("| 02 | slices | B | 2 | 0 | 2 |"), std::string::npos) << report;
}

TEST_F(TwoParticipants, CountsDontKnowApartFromErrors)
{
  const StudyScores s = ScoreStudy(scratch.Get().string());
  const StudyCellStatistics& c = Cell(s, "02", "slices", "B");
  EXPECT_EQ(c.count.accurate, 2);
  EXPECT_EQ(c.count.error, 0);
  EXPECT_EQ(c.count.dontKnow, 2);
  EXPECT_DOUBLE_EQ(c.accuracy, 0.5); // 2 / (2 + 0 + 2): "I don't know" is not accurate
}

TEST_F(TwoParticipants, AccuracyHasWilsonsInterval)
{
  const StudyScores s = ScoreStudy(scratch.Get().string());
  const StudyCellStatistics& c = Cell(s, "01", "slices", "A");
  EXPECT_DOUBLE_EQ(c.accuracy, 0.5);
  // 2 of 4: centre (0.5 + z^2/8) / (1 + z^2/4) = 0.5, half width z/(1 + z^2/4) sqrt(1/16 + z^2/64) = 0.34997.
  EXPECT_NEAR(c.accuracyCi.low, 0.15003, 1e-5);
  EXPECT_NEAR(c.accuracyCi.high, 0.84997, 1e-5);
  const StudyCellStatistics& pooled = Cell(s, "all", "dvr", "all");
  EXPECT_EQ(pooled.count.accurate, 14); // 7 + 7 of 16
  EXPECT_DOUBLE_EQ(pooled.accuracy, 14.0 / 16.0);
}

TEST_F(TwoParticipants, DPrimeUsesTheLogLinearCorrection)
{
  const StudyScores s = ScoreStudy(scratch.Get().string());
  // 01 slices, both sets: 2 hits of 4 different pairs, 1 false alarm of 4 same ones:
  // H = 2.5/5 = 0.5, F = 1.5/5 = 0.3, d' = 0 - z(0.3) = 0.5244005.
  const StudyCellStatistics& a = Cell(s, "01", "slices", "all");
  EXPECT_EQ(a.hits, 2);
  EXPECT_EQ(a.falseAlarms, 1);
  EXPECT_DOUBLE_EQ(a.dPrime.hitRate, 0.5);
  EXPECT_DOUBLE_EQ(a.dPrime.falseAlarmRate, 0.3);
  EXPECT_NEAR(a.dPrime.value, 0.5244005, 1e-6);
  // SE^2 = H(1-H)/(4 phi(z(H))^2) + F(1-F)/(4 phi(z(F))^2) = 0.3926991 + 0.4342785.
  EXPECT_NEAR(a.dPrime.standardError, std::sqrt(0.3926991 + 0.4342785), 1e-5);
  // 01 dvr: 4 of 4 hits, no false alarm (a don't know on a same pair is none): H = 0.9, F = 0.1.
  const StudyCellStatistics& b = Cell(s, "01", "dvr", "all");
  EXPECT_NEAR(b.dPrime.value, 2.5631031, 1e-6);
  // 02 dvr: 3 hits, no false alarm: z(0.7) - z(0.1) = 1.8059521.
  EXPECT_NEAR(Cell(s, "02", "dvr", "all").dPrime.value, 1.8059521, 1e-6);
}

TEST_F(TwoParticipants, ResponseTimesAreMedianAndQuartilesOfTheTimedAnswers)
{
  const StudyScores s = ScoreStudy(scratch.Get().string());
  const StudyCellStatistics& a = Cell(s, "01", "slices", "A"); // 1, 2, 3, 4 s
  EXPECT_DOUBLE_EQ(a.rtMedianS, 2.5);
  EXPECT_DOUBLE_EQ(a.rtQ1S, 1.75);
  EXPECT_DOUBLE_EQ(a.rtQ3S, 3.25);
  const StudyCellStatistics& b = Cell(s, "01", "slices", "B"); // 1.5, n/a, 2.5, 3.5 s
  EXPECT_EQ(b.timedAnswers, 3);
  EXPECT_DOUBLE_EQ(b.rtMedianS, 2.5);
}

TEST_F(TwoParticipants, ComparesTheConditionsPairedAcrossParticipants)
{
  const StudyScores s = ScoreStudy(scratch.Get().string());
  const StudyComparison* all = nullptr;
  for (const StudyComparison& c : s.comparisons)
  {
    all = c.measure == "accuracy" && c.set == "all" ? &c : all;
  }
  ASSERT_NE(all, nullptr);
  EXPECT_EQ(all->first, "slices");
  EXPECT_EQ(all->second, "dvr");
  // dvr - slices: 01 7/8 - 5/8 = 0.25, 02 7/8 - 4/8 = 0.375; mean 0.3125, sd 0.0883883,
  // t = 0.3125 / (sd / sqrt 2) = 5 on 1 dof: p = 1 - 2 atan(5) / pi = 0.1256659.
  EXPECT_DOUBLE_EQ(all->meanFirst, 0.5625);
  EXPECT_DOUBLE_EQ(all->test.meanDifference, 0.3125);
  EXPECT_NEAR(all->test.t, 5.0, 1e-9);
  EXPECT_NEAR(all->test.p, 1.0 - 2.0 * std::atan(5.0) / 3.14159265358979, 1e-9);
  EXPECT_NEAR(all->test.cohenDz, 0.3125 / 0.08838835, 1e-6);
  // Wilcoxon: both differences positive, W+ = 1 + 2 = 3; exact p = 2 P(W+ >= 3) = 2/4.
  EXPECT_DOUBLE_EQ(all->test.wilcoxonWPlus, 3.0);
  EXPECT_DOUBLE_EQ(all->test.wilcoxonP, 0.5);
}

TEST(StudyStatistics, WilcoxonExactMatchesTheTabulatedDistributionWithTies)
{
  // Differences 1, -2, 3, 4, 5, 6 (no ties): W+ = 19 of 21; P(W+ >= 19) = 3/64 -> p = 6/64.
  EXPECT_DOUBLE_EQ(ComparePaired({ 1, -2, 3, 4, 5, 6 }).wilcoxonP, 6.0 / 64.0);
  // Ties share mid-ranks: |1|, |1|, |-2| -> ranks 1.5, 1.5, 3; W+ = 3. Of the 8 sign patterns,
  // W+ <= 3 in 4 (0, 1.5, 1.5, 3) and >= 3 in 5 (3, 4.5, 4.5, 6, 3): p = 2 * 4/8 = 1.
  const PairedTest tied = ComparePaired({ 1, 1, -2 });
  EXPECT_DOUBLE_EQ(tied.wilcoxonWPlus, 3.0);
  EXPECT_DOUBLE_EQ(tied.wilcoxonP, 1.0);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963985, 1e-9);
}

TEST_F(TwoParticipants, AnAnswerToAPairTheManifestLacksIsOneClearLine)
{
  WriteAnswers(scratch.Get(), "03", "1\t0\tslices\tp9\tA\tsame\tsame\t1\t0\n");
  const std::string message = InputErrorOf([&] { ScoreStudy(scratch.Get().string()); });
  EXPECT_NE(message.find("sub-03_task-compare_beh.tsv: trial 1 answers pair 'p9'"), std::string::npos) << message;
}

TEST_F(TwoParticipants, ATruncatedRowNamesItsFileAndLine)
{
  WriteAnswers(scratch.Get(), "03", "1\t0\tslices\tp1\tA\tsame\tsame\t1\t0\n2\t0\tslices\tp2\tA\n");
  const std::string message = InputErrorOf([&] { ScoreStudy(scratch.Get().string()); });
  EXPECT_NE(message.find("sub-03_task-compare_beh.tsv:3: 5 fields, 9 expected"), std::string::npos) << message;
}

TEST(StudyScore, AMissingManifestIsOneClearLine)
{
  ScratchDir scratch;
  const std::string message = InputErrorOf([&] { ScoreStudy(scratch.Get().string()); });
  EXPECT_NE(message.find("study.json: no study manifest"), std::string::npos) << message;
}
