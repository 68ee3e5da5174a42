// The answers log: one durable row per answer, continued after a restart, a torn last row cut off.
#include "AnswerLog.h"

#include "InputError.h"
#include "StudyFiles.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace neuroglow;
using neuroglow::testing::InputErrorOf;
using neuroglow::testing::ScratchDir;

namespace
{
StudyAnswer Answer(int trial, StudyResponse response)
{
  StudyAnswer a;
  a.trial = trial;
  a.part = 0;
  a.condition = "slices";
  a.pair = "p00" + std::to_string(trial);
  a.set = "A";
  a.truth = PairTruth::Different;
  a.response = response;
  a.responseTimeS = 1.25 * trial;
  a.onsetS = 10.0 * (trial - 1);
  return a;
}
} // namespace

TEST(AnswerLog, WritesOneRowPerAnswerUnderTheParticipantsBehFolder)
{
  ScratchDir scratch;
  {
    AnswerLog log(scratch.Get().string(), "07");
    EXPECT_EQ(log.Path(), scratch.File("sub-07/beh/sub-07_task-compare_beh.tsv"));
    EXPECT_TRUE(log.Answers().empty());
    log.Append(Answer(1, StudyResponse::Different));
    log.Append(Answer(2, StudyResponse::DontKnow));
    // Durable before the next pair: the file holds both rows while the log is still open.
    EXPECT_EQ(ReadTextFile(log.Path()),
      "trial\tpart\tcondition\tpair\tset\ttruth\tresponse\tresponse_time_s\tonset_s\n"
      "1\t0\tslices\tp001\tA\tdifferent\tdifferent\t1.2500\t0.0000\n"
      "2\t0\tslices\tp002\tA\tdifferent\tdontknow\t2.5000\t10.0000\n");
  }
  EXPECT_TRUE(std::filesystem::exists(scratch.File("sub-07/beh/sub-07_task-compare_beh.json")));
}

TEST(AnswerLog, ReopeningContinuesAfterTheAnswersOnDisk)
{
  ScratchDir scratch;
  {
    AnswerLog log(scratch.Get().string(), "P1");
    log.Append(Answer(1, StudyResponse::Same));
  }
  AnswerLog again(scratch.Get().string(), "P1");
  ASSERT_EQ(again.Answers().size(), 1u);
  EXPECT_EQ(again.Answers()[0].response, StudyResponse::Same);
  EXPECT_DOUBLE_EQ(again.Answers()[0].responseTimeS, 1.25);
  again.Append(Answer(2, StudyResponse::Different));
  EXPECT_EQ(ReadAnswers(again.Path()).size(), 2u);
}

TEST(AnswerLog, ARowTornByACrashIsCutOffOnReopening)
{
  ScratchDir scratch;
  std::string path;
  {
    AnswerLog log(scratch.Get().string(), "P1");
    log.Append(Answer(1, StudyResponse::Same));
    path = log.Path();
  }
  std::ofstream(path, std::ios::app) << "2\t0\tslices\tp0";
  AnswerLog again(scratch.Get().string(), "P1");
  EXPECT_EQ(again.Answers().size(), 1u);
  again.Append(Answer(2, StudyResponse::Same));
  EXPECT_EQ(ReadAnswers(path).size(), 2u);
}

TEST(AnswerLog, RefusesAParticipantLabelThatIsNotLettersAndDigits)
{
  ScratchDir scratch;
  for (const char* label : { "", "../x", "sub-1", "a b" })
  {
    const std::string message = InputErrorOf([&] { AnswerLog(scratch.Get().string(), label); });
    EXPECT_NE(message.find("is not letters and digits only"), std::string::npos) << label << ": " << message;
  }
}

TEST(AnswerLog, AnUnknownResponseNamesTheFileAndLine)
{
  ScratchDir scratch;
  std::ofstream(scratch.File("a.tsv"))
    << "trial\tpart\tcondition\tpair\tset\ttruth\tresponse\tresponse_time_s\tonset_s\n"
    << "1\t0\tdvr\tp001\tA\tsame\tmaybe\t1\t0\n";
  const std::string message = InputErrorOf([&] { ReadAnswers(scratch.File("a.tsv")); });
  EXPECT_NE(message.find("a.tsv:2: response 'maybe'"), std::string::npos) << message;
}
