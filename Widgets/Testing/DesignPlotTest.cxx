// The task design in the panel: the plot draws each condition's events where they fall in
// the run with the contrast's sign, and the panel's events picker replaces the block
// shortcut, reaches the request and keeps a design its host cannot read from starting.
// (Reading real files through Logic is the dock's glue: Plugin/NeuroGlow/Testing.)
#include "DesignPlot.h"
#include "SessionPanel.h"

#include <gtest/gtest.h>

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QtTest/QTest>

using namespace neuroglow;

namespace
{
QImage Rendered(DesignPlot& plot)
{
  plot.resize(420, plot.sizeHint().height());
  QImage image(plot.size(), QImage::Format_RGB32);
  plot.render(&image);
  return image;
}

// The colour at time `s` in condition `row`'s row, placed from the plot's area alone: 0 s at
// its left edge, `endS` at its right, rows of equal height from the top.
QColor ColourAt(const DesignPlot& plot, const QImage& image, int row, double s, double endS)
{
  const QRectF area = plot.PlotArea();
  const double rowHeight = area.height() / plot.Design().conditions.size();
  return image.pixelColor(
    static_cast<int>(area.left() + area.width() * s / endS), static_cast<int>(area.top() + (row + 0.5) * rowHeight));
}

bool IsGreen(const QColor& c)
{
  return c.green() > 120 && c.red() < 60 && c.blue() < 60;
}

bool IsRed(const QColor& c)
{
  return c.red() > 150 && c.green() < 60 && c.blue() < 60;
}

bool IsGrey(const QColor& c)
{
  return c.red() == c.green() && c.green() == c.blue() && c.red() > 100 && c.red() < 200;
}

// finger weighed +1 (10-20 s, 40-50 s), foot -1 (25-30 s), tongue not in the contrast (an
// impulse at 52 s), in a 60 s run.
DesignView ThreeConditions()
{
  DesignView design;
  design.runS = 60.0;
  design.conditions = { { "finger", 1.0, { { 10.0, 10.0 }, { 40.0, 10.0 } } }, { "foot", -1.0, { { 25.0, 5.0 } } },
    { "tongue", 0.0, { { 52.0, 0.0 } } } };
  return design;
}

// A host that reads "good.tsv" as two conditions and refuses anything else with a file:line
// message, recording what it was asked.
struct StubHost
{
  QVector<QPair<QString, QString>> asked; // (file, contrast)
  bool goodIsReadable = true;
  DesignReading operator()(const QString& file, const QString& contrast)
  {
    this->asked.push_back({ file, contrast });
    DesignReading reading;
    if (file.endsWith("good.tsv") && this->goodIsReadable)
    {
      reading.design.conditions = { { "A", 1.0, { { 0.0, 20.0 } } }, { "B", contrast == "A-B" ? -1.0 : 1.0, {} } };
    }
    else
    {
      reading.error = file + ":3: onset \"x\" is not a finite number";
    }
    return reading;
  }
};

void FillSessionFields(SessionPanel& panel)
{
  SessionRequest r;
  r.source = "replay:/data/run.nii.gz";
  r.t1 = "/data/t1.nii.gz";
  r.outputFolder = "/data/session1";
  r.periodS = 40.0;
  r.windowS = 80.0;
  panel.ShowRequest(r);
}

// What the operator does: types the path and presses Return.
void ChooseEventsFile(SessionPanel& panel, const QString& path)
{
  auto* edit = panel.findChild<QLineEdit*>("EventsFileEdit");
  edit->clear();
  QTest::keyClicks(edit, path);
  QTest::keyClick(edit, Qt::Key_Return);
}

int RedPixels(QWidget* widget)
{
  widget->resize(widget->sizeHint().expandedTo(QSize(300, 20)));
  QImage image(widget->size(), QImage::Format_RGB32);
  widget->render(&image);
  int red = 0;
  for (int y = 0; y < image.height(); ++y)
  {
    for (int x = 0; x < image.width(); ++x)
    {
      red += IsRed(image.pixelColor(x, y));
    }
  }
  return red;
}
} // namespace

TEST(DesignPlot, DrawsEachConditionsEventsWhereTheyFallInTheRun)
{
  DesignPlot plot;
  plot.SetDesign(ThreeConditions());
  ASSERT_DOUBLE_EQ(plot.EndS(), 60.0);
  const QImage image = Rendered(plot);
  const QColor background = plot.palette().base().color();
  auto at = [&](int row, double s) { return ColourAt(plot, image, row, s, 60.0); };
  // finger (+): shaded through both events, not before, between or after them.
  for (double s : { 10.5, 15.0, 19.5, 40.5, 45.0, 49.5 })
  {
    EXPECT_TRUE(IsGreen(at(0, s))) << "finger at " << s << " s";
  }
  for (double s : { 5.0, 9.5, 20.5, 30.0, 39.5, 50.5, 55.0 })
  {
    EXPECT_EQ(at(0, s), background) << "finger at " << s << " s";
  }
  // foot (-): its own row, red, only at 25-30 s.
  EXPECT_TRUE(IsRed(at(1, 27.5)));
  for (double s : { 15.0, 24.0, 31.0, 45.0 })
  {
    EXPECT_EQ(at(1, s), background) << "foot at " << s << " s";
  }
  // tongue (not in the contrast): the impulse drawn as 1 s, grey.
  EXPECT_TRUE(IsGrey(at(2, 52.5)));
  EXPECT_EQ(at(2, 50.5), background);
  EXPECT_EQ(at(2, 15.0), background);
}

TEST(DesignPlot, LabelsEachRowWithItsSignInTheContrastAndItsName)
{
  const DesignView design = ThreeConditions();
  EXPECT_EQ(DesignPlot::Label(design.conditions[0]), "+ finger");
  EXPECT_EQ(DesignPlot::Label(design.conditions[1]), QString(QChar(0x2212)) + " foot");
  EXPECT_EQ(DesignPlot::Label(design.conditions[2]), "0 tongue");
  DesignPlot plot;
  plot.SetDesign(design);
  plot.resize(420, plot.sizeHint().height());
  EXPECT_GT(plot.PlotArea().left(), QFontMetrics(plot.font()).horizontalAdvance("+ finger"))
    << "the labels sit left of the rows";
  DesignPlot one;
  one.SetDesign({ { design.conditions[0] }, 60.0 });
  EXPECT_GT(plot.sizeHint().height(), one.sizeHint().height()) << "a row per condition";
}

TEST(DesignPlot, EndsItsAxisWithTheRunOrTheLastEventWhicheverIsLater)
{
  DesignPlot plot;
  DesignView design;
  design.conditions = { { "task", 1.0, { { 50.0, 10.0 } } } };
  plot.SetDesign(design);
  EXPECT_DOUBLE_EQ(plot.EndS(), 60.0) << "no run length: the last event's end";
  design.runS = 120.0;
  plot.SetDesign(design);
  EXPECT_DOUBLE_EQ(plot.EndS(), 120.0);
  const QImage image = Rendered(plot);
  const QColor background = plot.palette().base().color();
  EXPECT_TRUE(IsGreen(ColourAt(plot, image, 0, 55.0, 120.0))) << "the event in the first half of the run";
  EXPECT_EQ(ColourAt(plot, image, 0, 65.0, 120.0), background);
  EXPECT_EQ(ColourAt(plot, image, 0, 110.0, 120.0), background);
  design.conditions[0].events.push_back({ 125.0, 5.0 }); // past the run's end: still shown
  plot.SetDesign(design);
  EXPECT_DOUBLE_EQ(plot.EndS(), 130.0);
}

TEST(SessionPanel, EventsFileDisablesTheBlockShortcutAndReachesTheRequest)
{
  SessionPanel panel;
  FillSessionFields(panel);
  QVector<SessionRequest> asked;
  QObject::connect(&panel, &SessionPanel::StartRequested, [&](const SessionRequest& r) { asked.push_back(r); });
  auto* period = panel.findChild<QDoubleSpinBox*>("PeriodBox");
  auto* taskFirst = panel.findChild<QCheckBox*>("TaskFirstBox");
  auto* contrast = panel.findChild<QLineEdit*>("ContrastEdit");
  auto* browse = panel.findChild<QPushButton*>("EventsFileEditBrowse");
  ASSERT_TRUE(period && taskFirst && contrast && browse);
  EXPECT_EQ(browse->text(), "Browse…");
  EXPECT_TRUE(period->isEnabled() && taskFirst->isEnabled());
  EXPECT_FALSE(contrast->isEnabled()) << "a contrast weighs the conditions of a file";

  ChooseEventsFile(panel, "/data/events.tsv");
  EXPECT_FALSE(period->isEnabled());
  EXPECT_FALSE(taskFirst->isEnabled());
  EXPECT_TRUE(contrast->isEnabled());
  contrast->setText("A-B");
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 1);
  EXPECT_EQ(asked[0].eventsFile, "/data/events.tsv");
  EXPECT_EQ(asked[0].contrast, "A-B");

  // Running: the picker is locked; stopped: the block fields stay off while the file is chosen.
  panel.SetRunning(true);
  EXPECT_FALSE(panel.findChild<QWidget*>("EventsFileEditRow")->isEnabled());
  EXPECT_FALSE(contrast->isEnabled());
  panel.SetRunning(false);
  EXPECT_TRUE(panel.findChild<QWidget*>("EventsFileEditRow")->isEnabled());
  EXPECT_FALSE(period->isEnabled());

  ChooseEventsFile(panel, "");
  EXPECT_TRUE(period->isEnabled() && taskFirst->isEnabled());
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 2);
  EXPECT_TRUE(asked[1].eventsFile.isEmpty());
  EXPECT_TRUE(asked[1].contrast.isEmpty()) << "no file: the blocks, whatever the contrast field says";
  EXPECT_EQ(asked[1].periodS, 40.0);

  // A session a script started with a file shows it, the block fields off.
  SessionRequest running = asked[0];
  panel.ShowRequest(running);
  EXPECT_EQ(panel.findChild<QLineEdit*>("EventsFileEdit")->text(), "/data/events.tsv");
  EXPECT_EQ(contrast->text(), "A-B");
  EXPECT_FALSE(period->isEnabled());
}

TEST(SessionPanel, PlotsTheDesignItsHostReadsOrSaysInRedWhyNotAndThenDoesNotStart)
{
  SessionPanel panel;
  FillSessionFields(panel);
  StubHost host;
  panel.SetDesignReader([&host](const QString& f, const QString& c) { return host(f, c); });
  EXPECT_TRUE(host.asked.isEmpty()) << "no file chosen: nothing to read";
  int started = 0;
  QObject::connect(&panel, &SessionPanel::StartRequested, [&] { ++started; });
  auto* plot = panel.findChild<DesignPlot*>("DesignPlot");
  auto* error = panel.findChild<QLabel*>("DesignErrorLabel");
  ASSERT_TRUE(plot && error);
  EXPECT_TRUE(plot->isHidden() && error->isHidden());

  ChooseEventsFile(panel, "/data/good.tsv");
  ASSERT_FALSE(host.asked.isEmpty());
  EXPECT_EQ(host.asked.back().first, "/data/good.tsv");
  EXPECT_FALSE(plot->isHidden());
  EXPECT_TRUE(error->isHidden());
  ASSERT_EQ(plot->Design().conditions.size(), 2);
  EXPECT_EQ(plot->Design().conditions[1].weight, 1.0);
  auto* contrast = panel.findChild<QLineEdit*>("ContrastEdit");
  QTest::keyClicks(contrast, "A-B");
  QTest::keyClick(contrast, Qt::Key_Return);
  EXPECT_EQ(host.asked.back(), qMakePair(QString("/data/good.tsv"), QString("A-B")));
  EXPECT_EQ(plot->Design().conditions[1].weight, -1.0) << "the contrast's sign is plotted";

  ChooseEventsFile(panel, "/data/bad.tsv");
  EXPECT_TRUE(plot->isHidden());
  EXPECT_FALSE(error->isHidden());
  EXPECT_EQ(error->text(), "/data/bad.tsv:3: onset \"x\" is not a finite number");
  EXPECT_EQ(error->palette().color(error->foregroundRole()), QColor(Qt::red));
  EXPECT_GT(RedPixels(error), 20) << "the message is drawn in red";
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  EXPECT_EQ(started, 0);
  EXPECT_EQ(panel.Status(), "Not started: /data/bad.tsv:3: onset \"x\" is not a finite number");

  // Start reads the file again: one that broke after it was chosen does not start either.
  ChooseEventsFile(panel, "/data/good.tsv");
  EXPECT_TRUE(error->isHidden());
  host.goodIsReadable = false;
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  EXPECT_EQ(started, 0);
  EXPECT_FALSE(error->isHidden());
  host.goodIsReadable = true;
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  EXPECT_EQ(started, 1);
  EXPECT_TRUE(error->isHidden());
}
