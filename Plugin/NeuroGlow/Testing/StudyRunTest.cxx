// The user study end to end without `study make` (issue #22's "done when"): a small study of
// two conditions (slices, dvr) and four pairs (set A: p1 same, p2 different; set B: p3 same,
// p4 different), tiny PNGs written here; two participants, one slices-first and one
// dvr-first, answer through the real study window and the real glue by scripted Qt key
// presses and button clicks; Logic's score then gives exactly the table worked out by hand
// below. The answers files hold one row per trial in the presented order, and a run
// destroyed mid-part continues, when reopened, at the first unanswered trial.
#include "StudyRun.h"

#include "AnswerLog.h"
#include "InputError.h"
#include "StudyScore.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QImage>
#include <QPushButton>
#include <QtTest/QTest>

#include <fstream>
#include <functional>
#include <memory>
#include <sstream>

using namespace neuroglow;
using neuroglow::testing::ScratchDir;

namespace
{

constexpr double PresentationS = 0.2; // the study's is 10 s
constexpr double BlankS = 0.02;

// How one participant answers one (condition, pair): a key ('S', 'D', 'K', '1', '2', '3') or
// a click on a button ('s', 'd', 'k'), at once or after the pair was hidden.
struct Scripted
{
  const char* participant;
  const char* condition;
  const char* pair;
  char how;
  bool afterHidden;
};

// Truth: p1 same, p2 different (set A); p3 same, p4 different (set B).
const Scripted Script[] = {
  { "01", "slices", "p1", 'S', false }, // accurate A
  { "01", "slices", "p2", '1', false }, // error A
  { "01", "slices", "p3", 'k', false }, // don't know B
  { "01", "slices", "p4", 'D', true },  // accurate B
  { "01", "dvr", "p1", 'd', false },    // error A
  { "01", "dvr", "p2", '2', false },    // accurate A
  { "01", "dvr", "p3", 's', true },     // accurate B
  { "01", "dvr", "p4", 'D', false },    // accurate B
  { "02", "slices", "p1", 'K', false }, // don't know A
  { "02", "slices", "p2", '3', true },  // don't know A
  { "02", "slices", "p3", 'D', false }, // error B
  { "02", "slices", "p4", 'S', false }, // error B
  { "02", "dvr", "p1", 'S', false },    // accurate A
  { "02", "dvr", "p2", 'd', false },    // accurate A
  { "02", "dvr", "p3", 'K', false },    // don't know B
  { "02", "dvr", "p4", '1', false },    // error B
};

// Table 1 counted by hand from the script above (participant, condition, set: accurate,
// error, don't know), in the order the score promises.
constexpr const char* HandTable = "participant\tcondition\tset\taccurate\terror\tdontknow\n"
                                  "01\tslices\tA\t1\t1\t0\n"
                                  "01\tslices\tB\t1\t0\t1\n"
                                  "01\tdvr\tA\t1\t1\t0\n"
                                  "01\tdvr\tB\t2\t0\t0\n"
                                  "02\tslices\tA\t0\t0\t2\n"
                                  "02\tslices\tB\t0\t2\t0\n"
                                  "02\tdvr\tA\t2\t0\t0\n"
                                  "02\tdvr\tB\t0\t1\t1\n";

const Scripted& ScriptFor(const std::string& participant, const QString& condition, const QString& pair)
{
  for (const Scripted& s : Script)
  {
    if (participant == s.participant && condition == s.condition && pair == s.pair)
    {
      return s;
    }
  }
  throw std::logic_error("no scripted answer for " + participant + " " + condition.toStdString());
}

StudyResponse ResponseOf(char how)
{
  switch (std::tolower(how))
  {
    case 's':
    case '1': return StudyResponse::Same;
    case 'd':
    case '2': return StudyResponse::Different;
    default: return StudyResponse::DontKnow;
  }
}

bool WaitFor(const std::function<bool()>& condition, int timeoutMs = 5000)
{
  QElapsedTimer clock;
  clock.start();
  while (!condition())
  {
    if (clock.elapsed() > timeoutMs)
    {
      return false;
    }
    QTest::qWait(2);
  }
  return true;
}

void WritePicture(const std::string& path, QColor colour)
{
  QImage image(16, 12, QImage::Format_RGB32);
  image.fill(colour);
  ASSERT_TRUE(image.save(QString::fromStdString(path)));
}

StudyManifest WriteSmallStudy(const ScratchDir& dir)
{
  StudyManifest manifest;
  manifest.seed = 7;
  manifest.conditions = { { "slices", "6x5 slice mosaic" }, { "dvr", "the glow, side and top" } };
  const char* ids[] = { "p1", "p2", "p3", "p4" };
  std::filesystem::create_directories(dir.Get() / "stimuli");
  for (int p = 0; p < 4; ++p)
  {
    StudyPair pair;
    pair.id = ids[p];
    pair.set = p < 2 ? "A" : "B";
    pair.truth = p % 2 == 0 ? PairTruth::Same : PairTruth::Different;
    pair.shiftVoxels[0] = pair.truth == PairTruth::Same ? 0.0 : 2.0;
    for (const StudyCondition& c : manifest.conditions)
    {
      const std::string stem = "stimuli/" + pair.id + "-" + c.name;
      WritePicture(dir.File(stem + "-1.png"), QColor(40 * p, 100, 200));
      WritePicture(dir.File(stem + "-2.png"), QColor(40 * p, pair.truth == PairTruth::Same ? 100 : 160, 200));
      pair.images.push_back({ stem + "-1.png", stem + "-2.png" });
    }
    manifest.pairs.push_back(pair);
  }
  WriteStudyManifest(dir.Get().string(), manifest);
  return manifest;
}

std::unique_ptr<StudyRun> Open(const ScratchDir& dir, const std::string& participant, const std::string& order)
{
  StudyRunOptions options;
  options.studyFolder = dir.Get().string();
  options.participant = participant;
  options.order = order;
  options.fullScreen = false;
  options.presentationS = PresentationS;
  options.blankS = BlankS;
  auto run = std::make_unique<StudyRun>(options);
  run->Start();
  return run;
}

// Answers the run's trials from the script until the end (or `stopAfter` answers), passing
// each instruction screen with Space; returns how many instruction screens it passed.
int Drive(StudyRun& run, const std::string& participant, int stopAfter = -1)
{
  StudyWindow& window = *run.Window();
  using Stage = StudyWindow::Stage;
  int answered = 0, pauses = 0;
  while (stopAfter < 0 || answered < stopAfter)
  {
    const bool ready = WaitFor([&] {
      const Stage s = window.CurrentStage();
      return s == Stage::Instructions || s == Stage::Pair || s == Stage::Done;
    });
    if (!ready)
    {
      ADD_FAILURE() << "the window is stuck at trial " << window.CurrentTrial() + 1;
      break;
    }
    if (window.CurrentStage() == Stage::Done)
    {
      break;
    }
    if (window.CurrentStage() == Stage::Instructions)
    {
      ++pauses;
      QTest::keyClick(&window, Qt::Key_Space);
      continue;
    }
    const StudyWindowTrial& t = window.Trial(window.CurrentTrial());
    const Scripted& s = ScriptFor(participant, t.condition, t.pair);
    if (s.afterHidden)
    {
      EXPECT_TRUE(WaitFor([&] { return window.CurrentStage() == Stage::Hidden; }));
    }
    else
    {
      QTest::qWait(5); // a quick participant: the log has 0.1 ms resolution
    }
    const char* button = s.how == 's' ? "StudySame" : s.how == 'd' ? "StudyDifferent" : "StudyDontKnow";
    if (std::islower(s.how))
    {
      QTest::mouseClick(window.findChild<QPushButton*>(button), Qt::LeftButton);
    }
    else
    {
      QTest::keyClick(&window, s.how);
    }
    ++answered;
  }
  return pauses;
}

// The participant's answers file against their order and the script.
void ExpectAnswersInOrder(const StudyManifest& manifest, const std::string& participant, const std::string& order,
  const std::vector<StudyAnswer>& answers)
{
  const std::vector<StudyTrial> shown = PresentationOrder(manifest, participant, StudyConditionOrder(manifest, order));
  ASSERT_EQ(answers.size(), shown.size()) << "one row per trial";
  for (std::size_t i = 0; i < shown.size(); ++i)
  {
    const StudyAnswer& a = answers[i];
    const StudyPair& pair = manifest.pairs[shown[i].pair];
    EXPECT_EQ(a.trial, static_cast<int>(i) + 1);
    EXPECT_EQ(a.part, shown[i].part);
    EXPECT_EQ(a.condition, manifest.conditions[shown[i].condition].name) << "row " << i + 1;
    EXPECT_EQ(a.pair, pair.id) << "row " << i + 1;
    EXPECT_EQ(a.set, pair.set);
    EXPECT_EQ(a.truth, pair.truth);
    const Scripted& s = ScriptFor(participant, QString::fromStdString(a.condition), QString::fromStdString(a.pair));
    EXPECT_EQ(a.response, ResponseOf(s.how)) << participant << " " << a.condition << " " << a.pair;
    EXPECT_GT(a.responseTimeS, 0.0);
    EXPECT_GE(a.onsetS, 0.0);
    if (s.afterHidden)
    {
      EXPECT_GE(a.responseTimeS, PresentationS) << "answered after the pair was hidden";
    }
  }
  const std::string first = order == "slices-first" ? "slices" : "dvr";
  EXPECT_EQ(answers.front().condition, first) << order;
}

std::string Slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

} // namespace

TEST(StudyRun, TwoParticipantsAnsweringByKeysAndClicksScoreExactlyToTheHandCountedTable)
{
  ScratchDir dir;
  const StudyManifest manifest = WriteSmallStudy(dir);

  std::unique_ptr<StudyRun> first = Open(dir, "01", "slices-first");
  bool complete = false;
  QObject::connect(first.get(), &StudyRun::Ended, [&](bool c) { complete = c; });
  EXPECT_EQ(Drive(*first, "01"), 2) << "a pause screen before each part";
  EXPECT_TRUE(complete);
  EXPECT_EQ(first->AnsweredCount(), 8);
  const std::string firstLog = first->LogPath();
  first.reset();

  // Participant 02's run is destroyed after 3 answers (a crash) and reopened.
  std::unique_ptr<StudyRun> second = Open(dir, "02", "dvr-first");
  EXPECT_EQ(Drive(*second, "02", 3), 1);
  const std::string secondLog = second->LogPath();
  second.reset();
  ASSERT_EQ(ReadAnswers(secondLog).size(), 3u) << "every answer given is on disk";
  second = Open(dir, "02", "dvr-first");
  EXPECT_EQ(second->FirstTrial(), 3);
  EXPECT_EQ(second->Window()->CurrentTrial(), 3) << "continues at trial 4";
  EXPECT_TRUE(second->Window()->ScreenText().contains("Part 1 of 2 (continued)"))
    << second->Window()->ScreenText().toStdString();
  complete = false;
  QObject::connect(second.get(), &StudyRun::Ended, [&](bool c) { complete = c; });
  EXPECT_EQ(Drive(*second, "02"), 2);
  EXPECT_TRUE(complete);
  second.reset();

  ExpectAnswersInOrder(manifest, "01", "slices-first", ReadAnswers(firstLog));
  ExpectAnswersInOrder(manifest, "02", "dvr-first", ReadAnswers(secondLog));

  const StudyScores scores = ScoreStudy(dir.Get().string());
  WriteStudyResults(dir.Get().string(), scores);
  EXPECT_EQ(Slurp(dir.File("results/table1.tsv")), HandTable);
}

TEST(StudyRun, RefusesAnOrderTheStudyLacksAndARestartWithAnotherOrder)
{
  ScratchDir dir;
  const StudyManifest manifest = WriteSmallStudy(dir);
  EXPECT_EQ(StudyConditionOrder(manifest, "dvr-first"), std::vector<int>({ 1, 0 }));
  EXPECT_EQ(StudyConditionOrder(manifest, "slices,dvr"), std::vector<int>({ 0, 1 }));
  EXPECT_THROW(StudyConditionOrder(manifest, "lao-first"), InputError);
  EXPECT_THROW(StudyConditionOrder(manifest, "slices,slices"), InputError);
  EXPECT_THROW(StudyConditionOrder(manifest, "slices"), InputError) << "a list names every condition";

  std::unique_ptr<StudyRun> run = Open(dir, "03", "slices-first");
  Drive(*run, "01", 2); // 03 answers as 01 would
  run.reset();
  try
  {
    Open(dir, "03", "dvr-first");
    ADD_FAILURE() << "a restart with the other order was accepted";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("is not trial 1 of the order 'dvr-first'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Open(dir, "0-3", "slices-first"), InputError) << "not a BIDS label";
}

int main(int argc, char** argv)
{
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
  {
    qputenv("QT_QPA_PLATFORM", "offscreen"); // widgets without a display (ctest, CI)
  }
  QApplication app(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
