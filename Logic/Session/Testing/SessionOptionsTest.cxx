// SessionOptions: the one place the session's defaults are written (the plugin's XML must
// say the same), the one builder of SessionSettings with its refusals, and the
// session_command.json a resumed session reads back.
#include "SessionOptions.h"

#include "InputError.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

using namespace neuroglow;
using neuroglow::testing::InputErrorOf;

namespace
{
// A property's default as SessionOptions has it: text for string properties, else a number.
struct ExpectedDefault
{
  bool text = false;
  std::string value;
  double number = 0.0;
};

ExpectedDefault Text(const std::string& value)
{
  return { true, value, 0.0 };
}

ExpectedDefault Number(double value)
{
  return { false, "", value };
}

// Each property of the NeuroGlowSession source and the default of the option it sets
// (vtkNeuroGlowSession's setters). Running and FollowMosaicPixel are commands to the running
// source, not options; the information properties (what it reports) set nothing and are left out.
std::map<std::string, ExpectedDefault> OptionDefaults()
{
  const SessionOptions d;
  const AnalysisOptions& a = d.analysis;
  return { { "Source", Text(d.source) }, { "T1FileName", Text(d.t1Path) }, { "OutputFolder", Text(d.outputFolder) },
    { "EventsFile", Text(a.eventsFile) }, { "Contrast", Text(a.contrast) }, { "Period", Number(a.periodS) },
    { "Window", Number(a.windowS) }, { "Method", Number(a.method == ActivityMethod::Glm ? 1 : 0) },
    { "TaskFirst", Number(a.taskFirst) }, { "RunStart", Number(static_cast<double>(d.runStart)) },
    { "TriggerOffset", Number(d.triggerOffsetS) }, { "Fdr", Number(d.fdrQ) }, { "CensorFd", Number(d.censorFdMm) },
    { "PBelow", Number(d.pBelow) }, { "ShowAbove", Number(d.showAbove) }, { "Illumination", Number(d.illumination) },
    { "Resume", Number(d.resume) }, { "MotionRegressors", Number(a.motionRegressors) },
    { "MotionDerivatives", Number(a.motionDerivatives) }, { "PolynomialDrift", Number(a.polynomialDrift) },
    { "BrainExtraction", Number(d.brain == "auto") }, { "BrainTemplate", Text(d.brainTemplate) },
    { "FeedbackRegion", Text(d.feedback.regions.empty() ? "" : d.feedback.regions[0].source) },
    { "FeedbackReference", Text("") }, { "FeedbackDestination", Text(d.feedback.destination) },
    { "FeedbackKind", Number(d.feedback.settings.kind == FeedbackKind::PercentSignalChange ? 0 : -1) },
    { "Running", Number(0) }, { "FollowMosaicPixel", Number(-1) } };
}

std::string Attribute(const std::string& attributes, const std::string& name)
{
  std::smatch m;
  const std::regex pattern("(^|\\s)" + name + "=\"([^\"]*)\"");
  return std::regex_search(attributes, m, pattern) ? m[2].str() : std::string();
}

// The session properties of a server-manager XML whose default_values (absent: "" or 0, as
// ParaView takes it) differ from the options', or that set no option.
std::vector<std::string> PropertiesDefaultingOtherwise(const std::string& xml)
{
  const auto expected = OptionDefaults();
  std::vector<std::string> differing;
  const std::regex property("<(String|Double|Int)VectorProperty\\s([^>]*)>");
  for (std::sregex_iterator i(xml.begin(), xml.end(), property), end; i != end; ++i)
  {
    const std::string attributes = (*i)[2].str();
    if (Attribute(attributes, "information_only") == "1")
    {
      continue;
    }
    const std::string name = Attribute(attributes, "name"), given = Attribute(attributes, "default_values");
    const auto option = expected.find(name);
    const bool same = option != expected.end() &&
      (option->second.text ? given == option->second.value
                           : (given.empty() ? 0.0 : std::stod(given)) == option->second.number);
    if (!same)
    {
      differing.push_back(name);
    }
  }
  return differing;
}

std::string PluginXml()
{
  std::ifstream in(NEUROGLOW_SESSION_XML);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Options every builder check accepts (the files need not exist to build the settings).
SessionOptions Given()
{
  SessionOptions o;
  o.t1Path = "t1.nii.gz";
  o.outputFolder = "session";
  return o;
}
} // namespace

TEST(SessionOptions, PluginPropertiesDefaultToTheOptionsDefaults)
{
  const std::string xml = PluginXml();
  ASSERT_NE(xml.find("NeuroGlowSession"), std::string::npos) << NEUROGLOW_SESSION_XML;
  EXPECT_EQ(PropertiesDefaultingOtherwise(xml), std::vector<std::string>());
}

TEST(SessionOptions, AWrongPluginDefaultIsFound)
{
  std::string xml = PluginXml();
  const std::string window = "name=\"Window\" command=\"SetWindow\" number_of_elements=\"1\" default_values=\"";
  const auto at = xml.find(window);
  ASSERT_NE(at, std::string::npos);
  xml.insert(at + window.size(), "1"); // 80 -> 180
  EXPECT_EQ(PropertiesDefaultingOtherwise(xml), std::vector<std::string>{ "Window" });
}

TEST(SessionOptions, DefaultToEqualBlocksOfTheDefaultPeriodTaskFirst)
{
  const SessionSettings s = SessionSettingsFrom(Given(), OptionNames());
  ASSERT_TRUE(s.activity.design.IsPeriodic());
  EXPECT_EQ(s.activity.design.Paradigm()->periodS, BlockParadigm::DefaultPeriodS);
  EXPECT_EQ(s.activity.design.Paradigm()->taskS, 0.5 * BlockParadigm::DefaultPeriodS);
  EXPECT_TRUE(s.activity.design.Paradigm()->taskFirst);
  EXPECT_EQ(s.activity.windowS, DefaultWindowS);
  EXPECT_EQ(s.activity.method, ActivityMethod::Cca);
  EXPECT_EQ(s.glowThreshold.kind, ThresholdKind::Fdr);
  EXPECT_EQ(s.glowThreshold.value, 0.05);
  EXPECT_FALSE(s.censorHighMotion);
  EXPECT_EQ(s.t1TransferFunction, std::string(NEUROGLOW_PRESET_DIR) + "/T1Brain.json");
  EXPECT_EQ(s.emissionTransferFunction, std::string(NEUROGLOW_PRESET_DIR) + "/EmissionRamp.json");
}

TEST(SessionOptions, BuildTheSettingsTheyName)
{
  SessionOptions o = Given();
  o.analysis.periodS = 30.0;
  o.analysis.taskFirst = false;
  o.analysis.method = ActivityMethod::Glm;
  o.pBelow = 0.001;
  o.censorFdMm = 0.5;
  o.runStart = 3;
  o.triggerOffsetS = 4.0;
  o.sliceMosaic = false;
  o.framesFolder = "frames";
  const SessionSettings s = SessionSettingsFrom(o, OptionNames());
  EXPECT_EQ(s.activity.design.Paradigm()->periodS, 30.0);
  EXPECT_EQ(s.activity.design.Paradigm()->taskS, 15.0);
  EXPECT_FALSE(s.activity.design.Paradigm()->taskFirst);
  EXPECT_EQ(s.activity.method, ActivityMethod::Glm);
  EXPECT_EQ(s.glowThreshold.kind, ThresholdKind::P);
  EXPECT_EQ(s.glowThreshold.value, 0.001);
  EXPECT_TRUE(s.censorHighMotion);
  EXPECT_EQ(s.motion.fdThresholdMm, 0.5);
  EXPECT_EQ(s.runStartIndex, 3);
  EXPECT_EQ(s.triggerOffsetS, 4.0);
  EXPECT_TRUE(s.sliceMosaic) << "the frames are the mosaic";
}

TEST(SessionOptions, RefuseEachBadValueWithOneLineNamingItAsTheHostDoes)
{
  OptionNames names;
  names.prefix = "session: ";
  names.window = "--window";
  names.period = "--period";
  names.tr = "--tr";
  names.source = "--source";
  names.fdrQ = "--fdr";
  auto refusal = [&](auto change) {
    SessionOptions o = Given();
    change(o);
    return InputErrorOf([&] { SessionSettingsFrom(o, names); });
  };
  EXPECT_EQ(
    refusal([](SessionOptions& o) { o.analysis.windowS = -5.0; }), "session: --window must be positive seconds");
  EXPECT_EQ(refusal([](SessionOptions& o) { o.analysis.periodS = 0.0; }), "session: --period must be positive seconds");
  EXPECT_EQ(refusal([](SessionOptions& o) { o.analysis.trS = -1.0; }), "session: --tr must not be negative");
  EXPECT_EQ(refusal([](SessionOptions& o) { o.fdrQ = 2.0; }), "session: --fdr must lie in [0, 1]");
  EXPECT_EQ(refusal([](SessionOptions& o) { o.source.clear(); }), "session: --source is needed");
  EXPECT_NE(
    refusal([](SessionOptions& o) { o.analysis.contrast = "foot"; }).find("no condition \"foot\""), std::string::npos);
  EXPECT_NE(refusal([](SessionOptions& o) {
    o.analysis.periodS = 0.0; // not used with an events file
    o.analysis.wholeRun = true;
    o.analysis.windowS = 0.0; // nor the window with the whole run
    o.analysis.eventsFile = "absent.tsv";
  }).find("absent.tsv"),
    std::string::npos);
}

TEST(SessionOptions, AResumedSessionReadsWhatTheFirstWrote)
{
  SessionOptions first = Given();
  first.source = "replay:run.nii.gz?speed=10";
  first.analysis.eventsFile = "events.tsv";
  first.analysis.contrast = "finger-foot";
  first.analysis.derivatives = true;
  first.analysis.method = ActivityMethod::Glm;
  first.analysis.windowS = 60.0;
  first.analysis.trS = 1.5;
  first.analysis.taskFirst = false;
  first.showAbove = 4.0;
  first.pBelow = 0.01;
  first.fdrQ = 0.05;
  first.censorFdMm = 0.9;
  first.runStart = 7;
  first.triggerOffsetS = 2.5;
  first.illumination = false;
  first.t1TransferFunction = "t1.json";
  first.emissionTransferFunction = "glow.json";
  first.framesFolder = "frames";
  first.exportEachMap = true;
  const std::string written = SessionOptionsJson(first);
  const SessionOptions resumed = SessionOptionsFromJson(written, "session_command.json");
  EXPECT_EQ(SessionOptionsJson(resumed), written);
  EXPECT_EQ(resumed.analysis.method, ActivityMethod::Glm);
  EXPECT_FALSE(resumed.analysis.taskFirst);
  EXPECT_FALSE(resumed.illumination);
  EXPECT_EQ(resumed.runStart, 7);
  EXPECT_EQ(resumed.analysis.eventsFile, "events.tsv");
}

TEST(SessionOptions, ReadAFolderOfAnOlderVersionWithTheLaterKeysDefaulted)
{
  const SessionOptions o = SessionOptionsFromJson(
    R"({"source":"replay:run.nii.gz","t1":"t1.nii.gz","period_s":40,"window_s":80,"method":"cca","tr_s":0,)"
    R"("show_above":0,"fdr_q":0,"rest_first":false,"frames":"","each_map":false,"no_illumination":true,)"
    R"("tf":"t1.json","emission_tf":"glow.json"})",
    "old/session_command.json");
  const SessionOptions d;
  EXPECT_EQ(o.source, "replay:run.nii.gz");
  EXPECT_FALSE(o.illumination);
  EXPECT_EQ(o.runStart, d.runStart);
  EXPECT_EQ(o.pBelow, d.pBelow);
  EXPECT_EQ(o.analysis.eventsFile, "");
  EXPECT_EQ(
    InputErrorOf([] { SessionOptionsFromJson(R"({"source":"x"})", "bad.json"); }).find("bad.json: not the "), 0u);
  EXPECT_EQ(InputErrorOf([] {
    SessionOptionsFromJson(R"({"source":"x","t1":"t","period_s":40,"window_s":80,"method":"svm"})", "m.json");
  }),
    "m.json: method \"svm\" is not cca or glm");
}
