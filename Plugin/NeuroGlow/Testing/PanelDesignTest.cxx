// The dock's events-file glue on real files: a BIDS events.tsv and a BrainVoyager .prt,
// written here, are read through Logic into the panel's plain design with the contrast's
// signs; bad files and contrasts give their one line; and the panel with this reader plots
// a good file and does not start with a bad one.
#include "PanelDesign.h"

#include "TestData.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QtTest/QTest>

#include <fstream>

using namespace neuroglow;

namespace
{
std::string Written(const neuroglow::testing::ScratchDir& dir, const std::string& name, const std::string& text)
{
  const std::string path = dir.File(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// finger twice, foot twice (the second an impulse), rest (the baseline) between.
constexpr const char* MotorEvents = "onset\tduration\ttrial_type\n"
                                    "0\t10\tfinger\n"
                                    "10\t10\trest\n"
                                    "20\t10\tfoot\n"
                                    "40\t10\tfinger\n"
                                    "60\t0\tfoot\n";

QVector<QPair<double, double>> Events(std::initializer_list<QPair<double, double>> events)
{
  return QVector<QPair<double, double>>(events);
}

// The reader the dock gives the panel (no TR before the session).
DesignReader DockReader()
{
  return [](const QString& file, const QString& contrast) { return ReadPanelDesign(file, contrast, 0.0); };
}
} // namespace

TEST(PanelDesign, ReadsABidsEventsFileIntoConditionsWithTheContrastsSigns)
{
  const neuroglow::testing::ScratchDir dir;
  const QString path = QString::fromStdString(Written(dir, "events.tsv", MotorEvents));
  const DesignReading reading = ReadPanelDesign(path, "finger-foot", 0.0);
  ASSERT_TRUE(reading.error.isEmpty()) << reading.error.toStdString();
  ASSERT_EQ(reading.design.conditions.size(), 2) << "rest is the baseline, not a condition";
  const PlottedCondition& finger = reading.design.conditions[0];
  const PlottedCondition& foot = reading.design.conditions[1];
  EXPECT_EQ(finger.name, "finger");
  EXPECT_EQ(finger.weight, 1.0);
  EXPECT_EQ(finger.events, Events({ { 0.0, 10.0 }, { 40.0, 10.0 } }));
  EXPECT_EQ(foot.name, "foot");
  EXPECT_EQ(foot.weight, -1.0);
  EXPECT_EQ(foot.events, Events({ { 20.0, 10.0 }, { 60.0, 0.0 } }));
  EXPECT_EQ(reading.design.runS, 0.0) << "the run's length is not known before the run";

  const DesignReading all = ReadPanelDesign(path, "", 0.0);
  ASSERT_EQ(all.design.conditions.size(), 2);
  EXPECT_EQ(all.design.conditions[1].weight, 1.0) << "no contrast: every condition +1";
}

TEST(PanelDesign, ReadsABrainVoyagerProtocolInMillisecondsAndInVolumesWithATr)
{
  const neuroglow::testing::ScratchDir dir;
  const QString msec = QString::fromStdString(Written(dir, "motor.prt",
    "FileVersion: 2\nResolutionOfTime: msec\nExperiment: motor\nNrOfConditions: 2\n\n"
    "Rest\n1\n0 9999\nColor: 64 64 64\n\nTapping\n2\n10000 20000\n30000 40000\nColor: 255 0 0\n"));
  const DesignReading reading = ReadPanelDesign(msec, "", 0.0);
  ASSERT_TRUE(reading.error.isEmpty()) << reading.error.toStdString();
  ASSERT_EQ(reading.design.conditions.size(), 1);
  EXPECT_EQ(reading.design.conditions[0].name, "Tapping");
  EXPECT_EQ(reading.design.conditions[0].events, Events({ { 10.0, 10.0 }, { 30.0, 10.0 } }));

  const QString volumes = QString::fromStdString(
    Written(dir, "volumes.prt", "FileVersion: 2\nResolutionOfTime: Volumes\nNrOfConditions: 1\n\nTapping\n1\n6 10\n"));
  const DesignReading withTr = ReadPanelDesign(volumes, "", 2.0);
  ASSERT_TRUE(withTr.error.isEmpty()) << withTr.error.toStdString();
  EXPECT_EQ(withTr.design.conditions[0].events, Events({ { 10.0, 10.0 } })) << "volumes 6-10 at TR 2 s";
  const DesignReading noTr = ReadPanelDesign(volumes, "", 0.0);
  EXPECT_TRUE(noTr.error.contains("TR")) << noTr.error.toStdString();
  EXPECT_TRUE(noTr.design.conditions.isEmpty());
}

TEST(PanelDesign, GivesTheOneLineOfABadFileOrAnUnknownContrast)
{
  const neuroglow::testing::ScratchDir dir;
  const std::string bad = Written(dir, "bad.tsv", "onset\tduration\ttrial_type\n0\t10\tA\nx\t10\tA\n");
  const DesignReading badRow = ReadPanelDesign(QString::fromStdString(bad), "", 0.0);
  EXPECT_EQ(badRow.error.toStdString(), bad + ":3: onset \"x\" is not a finite number");
  EXPECT_TRUE(badRow.design.conditions.isEmpty());

  const QString good = QString::fromStdString(Written(dir, "events.tsv", MotorEvents));
  const DesignReading unknown = ReadPanelDesign(good, "finger-toe", 0.0);
  EXPECT_TRUE(unknown.error.contains("toe") && unknown.error.contains("foot")) << unknown.error.toStdString();
  EXPECT_FALSE(unknown.error.contains('\n'));

  const DesignReading missing = ReadPanelDesign(QString::fromStdString(dir.File("none.tsv")), "", 0.0);
  EXPECT_TRUE(missing.error.contains("none.tsv")) << missing.error.toStdString();
  const DesignReading kind = ReadPanelDesign(QString::fromStdString(Written(dir, "design.txt", "x")), "", 0.0);
  EXPECT_TRUE(kind.error.contains(".prt")) << kind.error.toStdString();
}

TEST(PanelDesign, ThePanelWithTheDocksReaderPlotsAGoodFileAndDoesNotStartWithABadOne)
{
  const neuroglow::testing::ScratchDir dir;
  const QString good = QString::fromStdString(Written(dir, "events.tsv", MotorEvents));
  const QString bad = QString::fromStdString(Written(dir, "bad.tsv", "onset\tlength\n0\t10\n"));
  SessionPanel panel;
  panel.SetDesignReader(DockReader());
  SessionRequest r;
  r.source = "replay:/data/run.nii.gz";
  r.t1 = "/data/t1.nii.gz";
  r.outputFolder = QString::fromStdString(dir.File("session"));
  r.periodS = 40.0;
  r.windowS = 80.0;
  r.eventsFile = good;
  r.contrast = "finger-foot";
  panel.ShowRequest(r);
  QVector<SessionRequest> asked;
  QObject::connect(&panel, &SessionPanel::StartRequested, [&](const SessionRequest& s) { asked.push_back(s); });
  auto* plot = panel.findChild<DesignPlot*>("DesignPlot");
  auto* error = panel.findChild<QLabel*>("DesignErrorLabel");
  ASSERT_TRUE(plot && error);
  EXPECT_FALSE(plot->isHidden());
  ASSERT_EQ(plot->Design().conditions.size(), 2);
  EXPECT_EQ(plot->Design().conditions[1].weight, -1.0);
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 1);
  EXPECT_EQ(asked[0].eventsFile, good);
  EXPECT_EQ(asked[0].contrast, "finger-foot");

  auto* edit = panel.findChild<QLineEdit*>("EventsFileEdit");
  edit->setText(bad);
  Q_EMIT edit->editingFinished(); // as when the operator leaves the field
  EXPECT_TRUE(plot->isHidden());
  EXPECT_FALSE(error->isHidden());
  EXPECT_TRUE(error->text().startsWith(bad + ":1: ")) << error->text().toStdString();
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  EXPECT_EQ(asked.size(), 1) << "an unreadable events file does not start a session";
  EXPECT_TRUE(panel.Status().contains(bad)) << panel.Status().toStdString();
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
