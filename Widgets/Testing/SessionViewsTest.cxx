// The panel's views and the subject's window: clicks name the right mosaic pixel, the cue
// border has the paradigm's colour, blank hides the view, the panel says what it saved.
#include "SessionPanel.h"
#include "SliceMosaicView.h"
#include "SubjectDisplay.h"
#include "TimeCoursePlot.h"

#include <gtest/gtest.h>

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QImage>
#include <QLabel>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QtTest/QTest>

using namespace neuroglow;

namespace
{
QImage Checker(int w, int h)
{
  QImage image(w, h, QImage::Format_RGB888);
  for (int y = 0; y < h; ++y)
  {
    for (int x = 0; x < w; ++x)
    {
      image.setPixelColor(x, y, QColor(x * 255 / w, y * 255 / h, 0));
    }
  }
  return image;
}
} // namespace

TEST(SliceMosaicView, NamesTheImagePixelUnderAClick)
{
  SliceMosaicView view;
  view.resize(400, 314); // 2x the image, plus the line for the side letters
  view.SetImage(Checker(200, 150));
  QVector<QPoint> picked;
  QObject::connect(&view, &SliceMosaicView::PixelPicked, [&](QPoint p) { picked.push_back(p); });
  QTest::mouseClick(&view, Qt::LeftButton, {}, QPoint(2 * 50 + 1, 14 + 2 * 100 + 1));
  ASSERT_EQ(picked.size(), 1);
  EXPECT_EQ(picked[0], QPoint(50, 100));
  QTest::mouseClick(&view, Qt::LeftButton, {}, QPoint(2, 2)); // above the image: nothing
  EXPECT_EQ(picked.size(), 1);
}

TEST(SliceMosaicView, SavesThePngItShowsAndRefusesWhenItHasNone)
{
  QTemporaryDir dir;
  SliceMosaicView view;
  EXPECT_FALSE(view.Save(dir.filePath("none.png")));
  EXPECT_FALSE(QFile::exists(dir.filePath("none.png")));
  const QImage image = Checker(64, 48);
  view.SetImage(image);
  ASSERT_TRUE(view.Save(dir.filePath("m.png")));
  EXPECT_EQ(QImage(dir.filePath("m.png")).convertToFormat(QImage::Format_RGB888), image);
}

TEST(SubjectDisplay, BordersTheViewWithTheCueColourAndBlanksIt)
{
  SubjectDisplay display;
  display.resize(480, 360);
  QWidget* view = new QWidget;
  view->setAutoFillBackground(true);
  QPalette palette;
  palette.setColor(QPalette::Window, Qt::white);
  view->setPalette(palette);
  display.SetView(view);
  display.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&display));
  const int w = display.CueWidth();
  auto at = [&](int x, int y) { return display.grab().toImage().pixelColor(x, y); };
  EXPECT_EQ(at(w / 2, w / 2), QColor(Qt::black)); // no cue yet
  display.SetCue(SubjectCue::Task);
  EXPECT_EQ(at(w / 2, w / 2), QColor(0, 200, 0));
  EXPECT_EQ(at(240, 180), QColor(Qt::white)); // the view inside the border
  display.SetCue(SubjectCue::Rest);
  EXPECT_EQ(at(479 - w / 2, 359 - w / 2), QColor(220, 0, 0));
  display.SetBlank(true);
  EXPECT_FALSE(view->isVisible());
  EXPECT_EQ(at(240, 180), QColor(Qt::black));
  EXPECT_EQ(at(w / 2, w / 2), QColor(220, 0, 0)); // the cue stays
  display.SetBlank(false);
  EXPECT_TRUE(view->isVisible());
}

TEST(SubjectDisplay, GivesTheViewBackWhenItCloses)
{
  QPointer<QWidget> view = new QWidget;
  {
    SubjectDisplay display;
    display.SetView(view);
    EXPECT_EQ(view->parent(), &display);
  }
  ASSERT_TRUE(view); // the host's view outlives the window
  EXPECT_EQ(view->parent(), nullptr);
  delete view;
}

TEST(TimeCoursePlot, ShadesTheTaskBlocksBehindTheSignal)
{
  TimeCoursePlot plot;
  plot.resize(400, 140);
  TimeCourseView c;
  for (int n = 0; n <= 40; ++n)
  {
    c.timeS.push_back(2.0 * n);
    c.value.push_back(n % 20 < 10 ? 1.0 : 0.0);
  }
  c.task = { { 0.0, 20.0 }, { 40.0, 60.0 } };
  c.caption = "voxel (1, 2, 3)";
  plot.SetCourse(c);
  const QImage image = plot.grab().toImage();
  // x of t: 6 + 388 * t / 80; the middle row avoids the signal line (at its top and bottom).
  const QColor task = image.pixelColor(6 + 388 * 10 / 80, 70), rest = image.pixelColor(6 + 388 * 30 / 80, 70);
  EXPECT_GT(task.green(), task.red() + 20);
  EXPECT_EQ(rest.red(), rest.green());
}

TEST(SessionPanel, ForwardsMosaicPicksAndSubjectDisplayChoices)
{
  SessionPanel panel;
  panel.resize(420, 900);
  panel.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&panel));
  panel.findChild<QTabWidget*>("ViewTabs")->setCurrentIndex(2);
  panel.ShowMosaic(Checker(120, 90), QPoint(10, 10));
  QVector<QPoint> picked;
  QObject::connect(&panel, &SessionPanel::VoxelPicked, [&](QPoint p) { picked.push_back(p); });
  auto* view = panel.findChild<SliceMosaicView*>("SliceMosaicView");
  ASSERT_TRUE(view);
  const QPoint centre(view->width() / 2, 14 + (view->height() - 14) / 2);
  QTest::mouseClick(view, Qt::LeftButton, {}, centre);
  ASSERT_EQ(picked.size(), 1);
  EXPECT_EQ(picked[0], *view->PixelAt(centre));

  QVector<SubjectDisplaySettings> asked;
  QObject::connect(
    &panel, &SessionPanel::SubjectDisplayChanged, [&](const SubjectDisplaySettings& s) { asked.push_back(s); });
  panel.findChild<QCheckBox*>("SubjectShowBox")->setChecked(true);
  panel.findChild<QComboBox*>("SubjectCameraBox")->setCurrentIndex(2);
  ASSERT_EQ(asked.size(), 2);
  EXPECT_TRUE(asked[1].shown);
  EXPECT_EQ(asked[1].camera, SubjectDisplaySettings::Camera::Blank);
  EXPECT_TRUE(asked[1].cue);

  QTemporaryDir dir;
  EXPECT_TRUE(panel.SaveMosaic(dir.filePath("slices.png")));
  EXPECT_TRUE(panel.Status().contains("slices.png"));
  EXPECT_FALSE(panel.SaveMosaic(dir.filePath("no/such/folder/slices.png")));
  EXPECT_TRUE(panel.Status().contains("NOT saved"));
}
