// The user study's window driven by Qt test events: the keys and buttons give the three
// answers, the pair hides after its presentation time and can still be answered, a part
// starts after Space on its instruction screen, nothing says whether an answer was right,
// and Esc asks before it quits.
#include "StudyWindow.h"

#include <QApplication>
#include <QGuiApplication>
#include <QScreen>
#include <QImage>
#include <QLabel>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>

#include <gtest/gtest.h>

#include <functional>

namespace neuroglow
{
namespace
{

struct Given
{
  int trial;
  StudyReply reply;
  double responseTimeS, onsetS;
};

bool WaitFor(const std::function<bool()>& condition, int timeoutMs = 3000)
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

// Pictures of one colour each, written as PNG: the left red, the right blue.
QVector<StudyWindowTrial> Trials(const QTemporaryDir& dir, const QVector<int>& parts)
{
  const QString red = dir.filePath("red.png"), blue = dir.filePath("blue.png");
  QImage image(40, 30, QImage::Format_RGB32);
  image.fill(QColor(255, 0, 0));
  image.save(red);
  image.fill(QColor(0, 0, 255));
  image.save(blue);
  QVector<StudyWindowTrial> trials;
  for (int i = 0; i < parts.size(); ++i)
  {
    trials.push_back({ QString("p%1").arg(i + 1), red, blue, parts[i], parts[i] == 0 ? "slices" : "dvr" });
  }
  return trials;
}

// The colour under the middle of the left picture's place.
QColor LeftPictureColour(StudyWindow& window)
{
  QWidget* pictures = window.findChild<QWidget*>("StudyPictures");
  const QImage shot = pictures->grab().toImage();
  return shot.pixelColor(pictures->width() / 4, pictures->height() / 2);
}

// With NEUROGLOW_SCREENSHOTS set, the window as the participant sees it, for a person to look at.
void SaveScreenshot(StudyWindow& window, const QString& name)
{
  const QString folder = qEnvironmentVariable("NEUROGLOW_SCREENSHOTS");
  if (!folder.isEmpty())
  {
    window.grab().save(folder + "/study-window-" + name + ".png");
  }
}

void ExpectNoFeedback(const StudyWindow& window)
{
  for (const QLabel* label : window.findChildren<QLabel*>())
  {
    const QString text = label->text().toLower();
    for (const char* word : { "correct", "right", "wrong", "error", "accura" })
    {
      EXPECT_FALSE(text.contains(word)) << label->objectName().toStdString() << ": " << text.toStdString();
    }
  }
}

} // namespace

TEST(StudyWindow, KeysAndButtonsGiveTheThreeAnswersAndThePairHidesAfterItsTime)
{
  QTemporaryDir dir;
  StudyWindow window(Trials(dir, { 0, 0, 0, 1 }), 0, { 0.2, 0.05 });
  QVector<Given> given;
  int ended = 0;
  bool complete = false;
  QObject::connect(&window, &StudyWindow::Answered, [&](int trial, StudyReply reply, double rt, double onset) {
    given.push_back({ trial, reply, rt, onset });
  });
  QObject::connect(&window, &StudyWindow::Ended, [&](bool c) { ++ended, complete = c; });
  window.resize(800, 500);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  window.Start();
  ASSERT_EQ(window.CurrentStage(), StudyWindow::Stage::Instructions);
  EXPECT_TRUE(window.ScreenText().contains("Part 1 of 2")) << window.ScreenText().toStdString();
  EXPECT_TRUE(window.ScreenText().contains("Space"));
  EXPECT_TRUE(window.ScreenText().contains("S or 1")) << "the keys are stated on screen";
  SaveScreenshot(window, "instructions");
  QTest::keyClick(&window, Qt::Key_S); // not an answer before the part begins
  QTest::keyClick(&window, Qt::Key_Space);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  EXPECT_EQ(LeftPictureColour(window), QColor(255, 0, 0));
  EXPECT_EQ(window.ScreenText(), "");
  SaveScreenshot(window, "pair");
  QTest::keyClick(&window, Qt::Key_S);
  QTest::keyClick(&window, Qt::Key_D); // the blank after an answer takes none
  ASSERT_EQ(given.size(), 1);
  EXPECT_EQ(window.CurrentStage(), StudyWindow::Stage::Blank);
  EXPECT_EQ(LeftPictureColour(window), QColor(Qt::black));
  ExpectNoFeedback(window);

  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  QTest::keyClick(&window, Qt::Key_2);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  ASSERT_TRUE(WaitFor([&] { return window.CurrentStage() == StudyWindow::Stage::Hidden; }));
  EXPECT_EQ(LeftPictureColour(window), QColor(128, 128, 128)) << "hidden after 0.2 s";
  SaveScreenshot(window, "hidden");
  QTest::keyClick(&window, Qt::Key_K);
  ASSERT_TRUE(WaitFor([&] { return window.CurrentStage() == StudyWindow::Stage::Instructions; }));
  EXPECT_TRUE(window.ScreenText().contains("Part 2 of 2")) << window.ScreenText().toStdString();
  QTest::keyClick(&window, Qt::Key_Space);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  QTest::mouseClick(window.findChild<QPushButton*>("StudyDontKnow"), Qt::LeftButton);

  ASSERT_EQ(given.size(), 4);
  const StudyReply expected[] = { StudyReply::Same, StudyReply::Different, StudyReply::DontKnow, StudyReply::DontKnow };
  for (int i = 0; i < 4; ++i)
  {
    EXPECT_EQ(given[i].trial, i);
    EXPECT_EQ(given[i].reply, expected[i]) << "trial " << i;
    EXPECT_GT(given[i].responseTimeS, 0.0);
  }
  EXPECT_GE(given[2].responseTimeS, 0.2) << "answered after the pair was hidden";
  EXPECT_GT(given[1].onsetS, given[0].onsetS + given[0].responseTimeS) << "onsets are on the part's clock";
  EXPECT_LT(given[3].onsetS, given[2].onsetS) << "the second part's clock starts at its Space";
  EXPECT_EQ(window.CurrentStage(), StudyWindow::Stage::Done);
  EXPECT_EQ(ended, 1);
  EXPECT_TRUE(complete);
  ExpectNoFeedback(window);
}

TEST(StudyWindow, EscapeAsksFirstAndGoingOnShowsTheInterruptedPairAgain)
{
  QTemporaryDir dir;
  StudyWindow window(Trials(dir, { 0, 0 }), 0, { 5.0, 0.05 });
  int answers = 0, ended = 0;
  bool complete = true;
  QObject::connect(&window, &StudyWindow::Answered, [&] { ++answers; });
  QObject::connect(&window, &StudyWindow::Ended, [&](bool c) { ++ended, complete = c; });
  window.resize(600, 400);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  window.Start();
  QTest::keyClick(&window, Qt::Key_Space);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  QTest::keyClick(&window, Qt::Key_Escape);
  EXPECT_EQ(window.CurrentStage(), StudyWindow::Stage::ConfirmQuit);
  EXPECT_TRUE(window.ScreenText().contains("kept"));
  QTest::keyClick(&window, Qt::Key_S); // no answer while asked
  QTest::keyClick(&window, Qt::Key_N);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  EXPECT_EQ(window.CurrentTrial(), 0) << "the same pair again";
  QTest::keyClick(&window, Qt::Key_1);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  QTest::keyClick(&window, Qt::Key_Escape);
  QTest::keyClick(&window, Qt::Key_Y);
  EXPECT_EQ(answers, 1);
  EXPECT_EQ(ended, 1);
  EXPECT_FALSE(complete);
  EXPECT_EQ(window.CurrentStage(), StudyWindow::Stage::Done);
}

TEST(StudyWindow, ResumingMidPartSaysContinuedAndStartsAtTheFirstUnansweredTrial)
{
  QTemporaryDir dir;
  StudyWindow window(Trials(dir, { 0, 0, 1 }), 1, { 0.2, 0.02 });
  QVector<int> trials;
  QObject::connect(&window, &StudyWindow::Answered, [&](int trial) { trials.push_back(trial); });
  window.resize(600, 400);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  window.Start();
  EXPECT_TRUE(window.ScreenText().contains("Part 1 of 2 (continued)")) << window.ScreenText().toStdString();
  QTest::keyClick(&window, Qt::Key_Space);
  ASSERT_TRUE(WaitFor([&] { return window.PairVisible(); }));
  QTest::keyClick(&window, Qt::Key_3);
  EXPECT_EQ(trials, QVector<int>({ 1 }));
  EXPECT_EQ(window.CurrentStage(), StudyWindow::Stage::Instructions);
}

TEST(StudyWindow, FullScreenCoversTheWholeChosenScreen)
{
  QTemporaryDir dir;
  StudyWindow window(Trials(dir, { 0 }), 0, { 0.2, 0.02 });
  window.ShowOn(7, true); // no such screen: the primary one
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  EXPECT_EQ(window.geometry(), QGuiApplication::primaryScreen()->geometry());
}

} // namespace neuroglow
