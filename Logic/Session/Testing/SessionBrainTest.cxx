// The session's brain extraction: the option in session_command.json (a resume keeps it), the
// displayed T1 (the brain alone) and the exports brain_mask.nii.gz and t1_to_template.txt.
#include "InputError.h"
#include "NiftiIO.h"
#include "SessionExports.h"
#include "SessionOptions.h"
#include "TestData.h"
#include "TransformFiles.h"

#include <gtest/gtest.h>

using namespace neuroglow;
using namespace neuroglow::testing;

namespace
{
SessionSettings BrainSettings(const std::string& templateFolder)
{
  SessionSettings s;
  s.t1Path = DataFile("ch2.nii.gz");
  s.brain = BrainChoice::Auto;
  s.brainTemplate = templateFolder;
  return s;
}

std::size_t NonZero(const Volume& v)
{
  return static_cast<std::size_t>(std::count_if(v.Data().begin(), v.Data().end(), [](float x) { return x != 0.0f; }));
}
} // namespace

TEST(SessionBrain, TheChoiceIsAutoByDefaultAndSessionCommandJsonKeepsIt)
{
  SessionOptions o;
  EXPECT_EQ(o.brain, "auto");
  o.brain = "off";
  o.brainTemplate = "/some/templates";
  const SessionOptions back = SessionOptionsFromJson(SessionOptionsJson(o), "session_command.json");
  EXPECT_EQ(back.brain, "off");
  EXPECT_EQ(back.brainTemplate, "/some/templates");
  o.brain = "auto";
  EXPECT_EQ(SessionOptionsFromJson(SessionOptionsJson(o), "session_command.json").brain, "auto");
}

TEST(SessionBrain, AFolderRecordedBeforeBrainExtractionResumesWithTheWholeT1)
{
  nlohmann::json j = nlohmann::json::parse(SessionOptionsJson(SessionOptions()));
  j.erase("brain");
  j.erase("brain_template");
  EXPECT_EQ(SessionOptionsFromJson(j.dump(), "old/session_command.json").brain, "off");
}

TEST(SessionBrain, AnUnknownChoiceIsRefusedInOneLine)
{
  SessionOptions o;
  o.source = "replay:run.nii.gz";
  o.t1Path = "t1.nii.gz";
  o.outputFolder = "out";
  o.brain = "maybe";
  EXPECT_NE(InputErrorOf([&] { SessionSettingsFrom(o, OptionNames()); }).find("auto or off"), std::string::npos);
}

TEST(SessionBrain, PreparingTheDisplayShowsTheBrainAloneAndExportsItsMaskAndAffine)
{
  NEUROGLOW_REQUIRE_DATA(DataFile("ch2bet.nii.gz"));
  SessionPipeline pipeline(BrainSettings(std::filesystem::path(DataFile("ch2.nii.gz")).parent_path().string()));
  EXPECT_EQ(pipeline.DisplayedT1().get(), &pipeline.T1()); // the whole T1 until then
  std::vector<double> progress;
  const T1ForDisplay& shown = pipeline.PrepareDisplay([&](const std::string& step, double f) {
    EXPECT_EQ(step, "brain extraction");
    progress.push_back(f);
  });
  ASSERT_TRUE(shown.brain.has_value()) << shown.note;
  ASSERT_TRUE(pipeline.Brain().has_value());
  EXPECT_EQ(NonZero(*pipeline.DisplayedT1()), pipeline.Brain()->voxels); // 0 outside, the T1 inside (ch2 > 0 there)
  EXPECT_LT(pipeline.Brain()->voxels, NonZero(pipeline.T1()) / 2);
  ASSERT_FALSE(progress.empty());
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);

  ScratchDir out;
  std::vector<std::string> problems;
  const auto written = WriteSessionExports(out.Get().string(), pipeline, {}, TaskDesign(), 0.0, problems);
  for (const std::string& p : problems) // before any volume the maps cannot be; the brain's files can
  {
    EXPECT_EQ(p.find("brain"), std::string::npos) << p;
    EXPECT_EQ(p.find("t1_to_template"), std::string::npos) << p;
  }
  EXPECT_NE(std::find(written.begin(), written.end(), "brain_mask.nii.gz"), written.end());
  EXPECT_NE(std::find(written.begin(), written.end(), "t1_to_template.txt"), written.end());
  const Volume mask = ReadNiftiVolume(out.File("brain_mask.nii.gz"));
  EXPECT_TRUE(mask.GetGeometry().SameGrid(pipeline.T1().GetGeometry()));
  EXPECT_EQ(NonZero(mask), pipeline.Brain()->voxels);
  EXPECT_TRUE(ReadMatrixFile(out.File("t1_to_template.txt")).isApprox(pipeline.Brain()->t1ToTemplate, 1e-6));
}

TEST(SessionBrain, WithoutItsTemplateTheSessionShowsTheWholeT1AndSaysWhy)
{
  ScratchDir empty;
  SessionPipeline pipeline(BrainSettings(empty.Get().string()));
  const T1ForDisplay& shown = pipeline.PrepareDisplay();
  EXPECT_FALSE(shown.brain.has_value());
  EXPECT_EQ(pipeline.DisplayedT1().get(), &pipeline.T1());
  EXPECT_NE(shown.note.find("ch2.nii.gz"), std::string::npos) << shown.note;
  EXPECT_NE(shown.note.find("whole T1"), std::string::npos) << shown.note;
}

TEST(SessionBrain, OffShowsTheWholeT1WithoutLookingForATemplate)
{
  SessionSettings s = BrainSettings("/nonexistent");
  s.brain = BrainChoice::Off;
  SessionPipeline pipeline(s);
  const T1ForDisplay& shown = pipeline.PrepareDisplay();
  EXPECT_FALSE(shown.brain.has_value());
  EXPECT_TRUE(shown.note.empty());
  EXPECT_EQ(pipeline.DisplayedT1().get(), &pipeline.T1());
}
