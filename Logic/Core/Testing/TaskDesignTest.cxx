#include "DesignFiles.h"
#include "InputError.h"
#include "TaskDesign.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace neuroglow;

namespace
{
using neuroglow::testing::InputErrorOf;
using neuroglow::testing::ScratchDir;

// A design file with `text` in a scratch folder.
std::string WriteFile(ScratchDir& dir, const std::string& name, const std::string& text)
{
  const std::string path = dir.File(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
} // namespace

TEST(TaskDesign, EventsOfTheBlocksRespondAsTheBlockParadigm)
{
  // The same blocks as events: the closed form (cumulative HRF) against BlockParadigm's direct
  // numerical convolution of the boxcar.
  BlockParadigm blocks;
  blocks.periodS = 30.0;
  blocks.taskS = 12.0;
  std::vector<DesignEvent> events;
  for (double onset = 0.0; onset < 400.0; onset += 30.0)
  {
    events.push_back({ onset, 12.0, 0 });
  }
  const TaskDesign asEvents = TaskDesign::FromEvents({ "task" }, events);
  const TaskDesign periodic = TaskDesign::Periodic(blocks);
  for (double t = 0.0; t < 380.0; t += 0.7)
  {
    EXPECT_NEAR(asEvents.Response(0, t), blocks.Response(t), 2e-4) << t;
    EXPECT_NEAR(periodic.Response(0, t), blocks.Response(t), 1e-12) << t;
    EXPECT_EQ(asEvents.Active(0, t), blocks.IsTask(t)) << t;
  }
}

TEST(TaskDesign, DerivativeIsTheSlopeOfTheResponse)
{
  const TaskDesign d = TaskDesign::FromEvents({ "a", "b" }, { { 4.0, 2.0, 0 }, { 9.0, 0.0, 1 }, { 20.0, 3.0, 0 } });
  for (double t = 0.0; t < 60.0; t += 0.9)
  {
    for (int c = 0; c < 2; ++c)
    {
      const double h = 1e-3;
      const double slope = (d.Response(c, t + h) - d.Response(c, t - h)) / (2 * h);
      EXPECT_NEAR(d.ResponseDerivative(c, t), slope, 2e-3) << c << " " << t;
    }
  }
  // Conditions stay apart; an impulse (duration 0) responds as a 1 s event.
  EXPECT_EQ(d.Response(1, 8.0), 0.0);
  const TaskDesign oneSecond = TaskDesign::FromEvents({ "b" }, { { 9.0, 1.0, 0 } });
  EXPECT_NEAR(d.Response(1, 14.0), oneSecond.Response(0, 14.0), 1e-12);
  EXPECT_GT(d.Response(1, 14.0), 0.1);
}

TEST(TaskDesign, ContrastsNameConditions)
{
  const TaskDesign d = TaskDesign::FromEvents({ "left", "right", "go-on" }, {});
  EXPECT_EQ(d.Contrast("left-right"), (std::vector<double>{ 1, -1, 0 }));
  EXPECT_EQ(d.Contrast("left + right"), (std::vector<double>{ 1, 1, 0 }));
  EXPECT_EQ(d.Contrast("go-on"), (std::vector<double>{ 0, 0, 1 })); // a whole name first
  EXPECT_EQ(d.Contrast(""), (std::vector<double>{ 1, 1, 1 }));
  EXPECT_NE(
    InputErrorOf([&] { d.Contrast("left-up"); }).find("no condition \"up\" in the design (it has: left, right, go-on)"),
    std::string::npos);
  EXPECT_FALSE(InputErrorOf([&] { d.Contrast("left-left"); }).empty()); // all weights 0
}

TEST(DesignFiles, ReadsBidsEventsWithConditionsAndBaseline)
{
  ScratchDir dir;
  const std::string path = WriteFile(dir, "events.tsv",
    "onset\tduration\ttrial_type\tresponse_time\r\n"
    "0\t2\tfinger\t0.4\r\n"
    "6.5\t2\trest\tn/a\r\n"
    "10\t3\tfoot\t0.5\r\n"
    "\r\n"
    "16\t2\tn/a\t0.3\r\n");
  const TaskDesign d = ReadEventsTsv(path);
  ASSERT_EQ(d.Conditions(), (std::vector<std::string>{ "finger", "foot", "task" }));
  const auto events = d.Events(0.0, 100.0);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_DOUBLE_EQ(events[1].onsetS, 10.0);
  EXPECT_DOUBLE_EQ(events[1].durationS, 3.0);
  EXPECT_EQ(events[1].condition, 1);
  EXPECT_FALSE(d.IsTask({}, 7.0)); // the rest row is the baseline
  EXPECT_TRUE(d.IsTask({}, 11.0));
}

TEST(DesignFiles, PrtInVolumesAndInMsecGiveTheSameDesignAsEventsTsv)
{
  ScratchDir dir;
  const std::string tsv =
    WriteFile(dir, "same.tsv", "onset\tduration\ttrial_type\n0\t20\tTapping\n40\t20\tTapping\n20\t20\tRest\n");
  const std::string volumes = WriteFile(dir, "same.prt",
    "\nFileVersion:        2\n\nResolutionOfTime:   Volumes\n\nExperiment:         Motor\n\n"
    "BackgroundColor:    0 0 0\nNrOfConditions:  2\n\n"
    "Rest\n1\n  11  20\nColor: 192 192 192\n\nTapping\n2\n   1  10\n  21  30\nColor: 255 0 0\n");
  const std::string msec = WriteFile(dir, "same-ms.prt",
    "FileVersion: 3\nResolutionOfTime: msec\nNrOfConditions: 1\nTapping\n2\n0 20000\n40000 60000\n");
  const TaskDesign a = ReadEventsTsv(tsv), b = ReadPrt(volumes, 2.0), c = ReadDesign(msec, 0.0);
  for (const TaskDesign* d : { &b, &c })
  {
    ASSERT_EQ(d->Conditions(), (std::vector<std::string>{ "Tapping" }));
    for (double t = 0.0; t < 90.0; t += 1.3)
    {
      EXPECT_NEAR(d->Response(0, t), a.Response(0, t), 1e-12) << t;
    }
  }
}

TEST(DesignFiles, RefuseBadFilesWithFileAndLine)
{
  ScratchDir dir;
  EXPECT_NE(InputErrorOf([&] { ReadEventsTsv("/nonexistent/events.tsv"); }).find("cannot open"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadEventsTsv(WriteFile(dir, "nohead.tsv", "a\tb\n1\t2\n"));
  }).find(":1: the header has no onset"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadEventsTsv(WriteFile(dir, "word.tsv", "onset\tduration\n1\t2\nsoon\t2\n"));
  }).find("word.tsv:3: onset \"soon\" is not a finite number"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadEventsTsv(WriteFile(dir, "neg.tsv", "onset\tduration\n1\t-2\n"));
  }).find(":2: negative duration"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadEventsTsv(WriteFile(dir, "short.tsv", "onset\tduration\ttrial_type\n1\n"));
  }).find("fewer columns"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadEventsTsv(WriteFile(dir, "onlyrest.tsv", "onset\tduration\ttrial_type\n1\t2\trest\n"));
  }).find("no task condition"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadEventsTsv(WriteFile(dir, "bin.tsv", std::string("onset\0\xff", 7)));
  }).find("not a text line"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadPrt(WriteFile(dir, "cut.prt", "FileVersion: 2\nNrOfConditions: 2\nA\n1\n1 4\n"), 2.0);
  }).find("ends before a condition's name"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadPrt(WriteFile(dir, "zero.prt", "FileVersion: 2\nNrOfConditions: 1\nA\n1\n0 4\n"), 2.0);
  }).find("1 <= start <= end"),
    std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
    ReadPrt(WriteFile(dir, "tsv.prt", "onset\tduration\n1\t2\n"), 2.0);
  }).find("not a BrainVoyager .prt"),
    std::string::npos);
  EXPECT_NE(
    InputErrorOf([&] { ReadDesign("design.csv", 2.0); }).find("events .tsv or a BrainVoyager .prt"), std::string::npos);
}

TEST(TaskDesign, WritesEventsTsvThatReadsBackAsTheSameDesign)
{
  ScratchDir dir;
  const TaskDesign d = TaskDesign::FromEvents({ "a", "b" }, { { 3.0, 2.0, 1 }, { 1.0, 1.5, 0 }, { 30.0, 4.0, 0 } });
  std::ostringstream text;
  d.WriteEventsTsv(text, 0.0, 100.0);
  const TaskDesign back = ReadEventsTsv(WriteFile(dir, "back.tsv", text.str()));
  ASSERT_EQ(back.Conditions(), d.Conditions());
  for (double t = 0.0; t < 60.0; t += 0.5)
  {
    EXPECT_NEAR(back.Response(0, t), d.Response(0, t), 1e-12);
    EXPECT_NEAR(back.Response(1, t), d.Response(1, t), 1e-12);
  }
  // The block shortcut writes its task and rest blocks; reading takes rest as the baseline.
  std::ostringstream blocks;
  TaskDesign().WriteEventsTsv(blocks, 0.0, 80.0);
  EXPECT_EQ(blocks.str(), "onset\tduration\ttrial_type\n0\t20\ttask\n20\t20\trest\n40\t20\ttask\n60\t20\trest\n");
}
