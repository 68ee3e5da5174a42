#include "SessionPanel.h"

#include <gtest/gtest.h>

#include "MotionPlot.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QtTest/QTest>

namespace
{
// What a host shows a new panel first (the plugin: the session's defaults).
void ShowHostDefaults(neuroglow::SessionPanel& panel)
{
  neuroglow::SessionRequest defaults;
  defaults.source = "igtl://127.0.0.1:18944";
  defaults.periodS = 40.0;
  defaults.windowS = 80.0;
  panel.ShowRequest(defaults);
}
} // namespace

TEST(SessionPanel, ShowsItsStatusInTheNamedLabel)
{
  neuroglow::SessionPanel panel;
  EXPECT_EQ(panel.objectName(), "NeuroGlowSessionPanel");
  auto* label = panel.findChild<QLabel*>("StatusLabel");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->text(), "No session running");
  panel.SetStatus("12 volumes received");
  EXPECT_EQ(label->text(), "12 volumes received");
  EXPECT_EQ(panel.Status(), "12 volumes received");
}

TEST(SessionPanel, AsksForASessionWithWhatTheOperatorEntered)
{
  neuroglow::SessionPanel panel;
  ShowHostDefaults(panel);
  QVector<neuroglow::SessionRequest> asked;
  QObject::connect(
    &panel, &neuroglow::SessionPanel::StartRequested, [&](const neuroglow::SessionRequest& r) { asked.push_back(r); });
  panel.findChild<QLineEdit*>("SourceEdit")->setText("folder:/data/export");
  panel.findChild<QLineEdit*>("T1Edit")->setText("/data/t1.nii.gz");
  panel.findChild<QLineEdit*>("OutputEdit")->setText("/data/session1");
  panel.findChild<QDoubleSpinBox*>("PeriodBox")->setValue(30.0);
  panel.findChild<QComboBox*>("MethodBox")->setCurrentIndex(1);
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 1);
  EXPECT_EQ(asked[0].source, "folder:/data/export");
  EXPECT_EQ(asked[0].t1, "/data/t1.nii.gz");
  EXPECT_EQ(asked[0].outputFolder, "/data/session1");
  EXPECT_EQ(asked[0].periodS, 30.0);
  EXPECT_TRUE(asked[0].glm);
  EXPECT_TRUE(asked[0].taskFirst);
  // Running: the button stops, the form is locked.
  bool stopped = false;
  QObject::connect(&panel, &neuroglow::SessionPanel::StopRequested, [&] { stopped = true; });
  panel.SetRunning(true);
  EXPECT_EQ(panel.findChild<QPushButton*>("StartButton")->text(), "Stop");
  EXPECT_FALSE(panel.findChild<QLineEdit*>("T1Edit")->isEnabled());
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  EXPECT_TRUE(stopped);
  EXPECT_EQ(asked.size(), 1);
}

// Neurofeedback: the region, destination and value go with the request; the thermometer's
// scale goes to the subject display at once; the newest value is shown.
TEST(SessionPanel, AsksForFeedbackAndSetsTheSubjectsThermometer)
{
  neuroglow::SessionPanel panel;
  ShowHostDefaults(panel);
  QVector<neuroglow::SessionRequest> asked;
  QVector<neuroglow::SubjectDisplaySettings> displays;
  QObject::connect(
    &panel, &neuroglow::SessionPanel::StartRequested, [&](const neuroglow::SessionRequest& r) { asked.push_back(r); });
  QObject::connect(&panel, &neuroglow::SessionPanel::SubjectDisplayChanged,
    [&](const neuroglow::SubjectDisplaySettings& s) { displays.push_back(s); });
  panel.findChild<QLineEdit*>("SourceEdit")->setText("igtl://127.0.0.1:18944");
  panel.findChild<QLineEdit*>("T1Edit")->setText("/data/t1.nii.gz");
  panel.findChild<QLineEdit*>("OutputEdit")->setText("/data/session1");
  panel.findChild<QLineEdit*>("FeedbackRegionEdit")->setText("aal:Precentral_L");
  panel.findChild<QLineEdit*>("FeedbackDestinationEdit")->setText("udp://127.0.0.1:5005");
  panel.findChild<QComboBox*>("FeedbackKindBox")->setCurrentIndex(2);
  panel.findChild<QCheckBox*>("FeedbackThermometerBox")->setChecked(true);
  panel.findChild<QDoubleSpinBox*>("FeedbackTargetBox")->setValue(2.5);
  ASSERT_FALSE(displays.isEmpty());
  EXPECT_TRUE(displays.back().thermometer.shown);
  EXPECT_EQ(displays.back().thermometer.target, 2.5);
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 1);
  EXPECT_EQ(asked[0].feedback.region, "aal:Precentral_L");
  EXPECT_EQ(asked[0].feedback.destination, "udp://127.0.0.1:5005");
  EXPECT_EQ(asked[0].feedback.kind, "difference");
  panel.SetRunning(true);
  EXPECT_FALSE(panel.findChild<QLineEdit*>("FeedbackRegionEdit")->isEnabled());
  EXPECT_TRUE(panel.findChild<QDoubleSpinBox*>("FeedbackTargetBox")->isEnabled());
  neuroglow::SessionView view;
  view.feedback = "+1.20 at acquisition 57";
  panel.ShowStatus(view);
  EXPECT_EQ(panel.findChild<QLabel*>("FeedbackValueLabel")->text(), "+1.20 at acquisition 57");
}

// A session a script started (the live demo) is followed by the panel, which shows its settings.
TEST(SessionPanel, ShowsTheSettingsOfASessionItFollows)
{
  neuroglow::SessionPanel panel;
  neuroglow::SessionRequest running;
  running.source = "replay:/tmp/run.nii.gz?speed=4";
  running.t1 = "/data/ch2bet.nii.gz";
  running.outputFolder = "/tmp/session";
  running.periodS = 30.0;
  running.windowS = 60.0;
  running.glm = true;
  running.taskFirst = false;
  panel.ShowRequest(running);
  panel.SetRunning(true);
  EXPECT_EQ(panel.findChild<QLineEdit*>("SourceEdit")->text(), running.source);
  EXPECT_EQ(panel.findChild<QLineEdit*>("T1Edit")->text(), running.t1);
  EXPECT_EQ(panel.findChild<QLineEdit*>("OutputEdit")->text(), running.outputFolder);
  EXPECT_EQ(panel.findChild<QDoubleSpinBox*>("PeriodBox")->value(), 30.0);
  EXPECT_EQ(panel.findChild<QDoubleSpinBox*>("WindowBox")->value(), 60.0);
  EXPECT_EQ(panel.findChild<QComboBox*>("MethodBox")->currentIndex(), 1);
  EXPECT_FALSE(panel.findChild<QCheckBox*>("TaskFirstBox")->isChecked());
  EXPECT_FALSE(panel.findChild<QLineEdit*>("SourceEdit")->isEnabled()) << "locked while it runs";
}

// After a crash the operator points the session folder at the session that was running and
// ticks "continue": that request resumes; any other starts a new session.
TEST(SessionPanel, AsksToContinueARecordedSessionOnlyWhenTold)
{
  neuroglow::SessionPanel panel;
  ShowHostDefaults(panel);
  QVector<neuroglow::SessionRequest> asked;
  QObject::connect(
    &panel, &neuroglow::SessionPanel::StartRequested, [&](const neuroglow::SessionRequest& r) { asked.push_back(r); });
  panel.findChild<QLineEdit*>("T1Edit")->setText("/data/t1.nii.gz");
  panel.findChild<QLineEdit*>("OutputEdit")->setText("/data/sessions/session-20261217-091500");
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  auto* resume = panel.findChild<QCheckBox*>("ResumeBox");
  ASSERT_NE(resume, nullptr);
  EXPECT_FALSE(resume->isChecked()) << "a new session unless the operator says otherwise";
  resume->setChecked(true);
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 2);
  EXPECT_FALSE(asked[0].resume);
  EXPECT_TRUE(asked[1].resume);
  EXPECT_EQ(asked[1].outputFolder, "/data/sessions/session-20261217-091500");
  panel.SetRunning(true);
  EXPECT_FALSE(resume->isEnabled()) << "locked with the rest of the form while a session runs";
}

TEST(SessionPanel, RefusesToStartWithoutAT1AndSaysWhatIsMissing)
{
  neuroglow::SessionPanel panel;
  ShowHostDefaults(panel);
  int asked = 0;
  QObject::connect(&panel, &neuroglow::SessionPanel::StartRequested, [&] { ++asked; });
  panel.findChild<QLineEdit*>("OutputEdit")->setText("/data/session1");
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  EXPECT_EQ(asked, 0);
  EXPECT_TRUE(panel.Status().contains("T1")) << panel.Status().toStdString();
}

TEST(SessionPanel, ShowsCountsProgressLogAndMotion)
{
  neuroglow::SessionPanel panel;
  neuroglow::SessionView v;
  v.phase = "preparing";
  v.step = "AL";
  v.stepFraction = 0.4;
  v.received = 3;
  v.recorded = 3;
  v.log = { "info: first", "warning: second" };
  v.logLines = 2;
  panel.ShowStatus(v);
  EXPECT_EQ(panel.Status(), "Session preparing");
  auto* bar = panel.findChild<QProgressBar*>("StepBar");
  EXPECT_FALSE(bar->isHidden());
  EXPECT_EQ(bar->value(), 40);
  EXPECT_TRUE(panel.findChild<QLabel*>("CountsLabel")->text().startsWith("3 received, 3 recorded"));
  v.phase = "live";
  v.notRecorded = 1;
  v.log = { "warning: second", "error: third" };
  v.logLines = 3;
  panel.ShowStatus(v);
  EXPECT_TRUE(bar->isHidden());
  EXPECT_TRUE(panel.findChild<QLabel*>("CountsLabel")->text().contains("1 NOT RECORDED"));
  EXPECT_EQ(panel.findChild<QPlainTextEdit*>("LogView")->toPlainText(), "info: first\nwarning: second\nerror: third");

  QVector<neuroglow::MotionRow> rows(5);
  rows[3].t[0] = 2.5;
  rows[4].rDeg[2] = -1.0;
  panel.ShowMotion(rows);
  auto* plot = panel.findChild<neuroglow::MotionPlot*>("MotionPlot");
  ASSERT_NE(plot, nullptr);
  EXPECT_EQ(plot->RowCount(), 5);
  EXPECT_DOUBLE_EQ(plot->ParameterRange(), 2.5);
  plot->resize(300, 160);
  QImage image(300, 160, QImage::Format_RGB32);
  plot->render(&image); // paints without a display
  EXPECT_FALSE(image.isNull());

  // The censoring threshold and the marked volumes (FD over it, a spike) in red.
  auto redPixels = [&] {
    QImage shot(300, 160, QImage::Format_RGB32);
    plot->render(&shot);
    int red = 0;
    for (int y = 0; y < shot.height(); ++y)
      for (int x = 0; x < shot.width(); ++x)
      {
        const QColor c = shot.pixelColor(x, y);
        red += c.red() > 200 && c.green() < 80 && c.blue() < 80;
      }
    return red;
  };
  const int unmarked = redPixels(); // translation x is drawn in red too
  rows[2].censored = true;
  rows[3].spike = true;
  panel.ShowMotion(rows, 0.9);
  EXPECT_EQ(plot->MarkedCount(), 2);
  EXPECT_GT(redPixels(), unmarked + 100) << "the threshold line and the two marks";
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

TEST(SessionPanel, ShowsTheChosenT1sPatientAndSeriesAsTheHostReadsThem)
{
  neuroglow::SessionPanel panel;
  ShowHostDefaults(panel);
  QVector<QString> read;
  panel.SetT1IdentityReader([&](const QString& t1) {
    read.push_back(t1);
    neuroglow::T1IdentityView id;
    if (t1 == "/data/t1-dicom")
    {
      id.patientName = "Doe^Jane";
      id.patientId = "NG0001";
      id.seriesDescription = "T1 MPRAGE";
      id.seriesNumber = 2;
    }
    else if (t1 == "/data/two-series")
    {
      id.error = "/data/two-series: 2 DICOM series in this folder";
    }
    return id;
  });
  auto* t1 = panel.findChild<QLineEdit*>("T1Edit");
  auto* label = panel.findChild<QLabel*>("T1IdentityLabel");
  ASSERT_NE(label, nullptr);
  t1->setText("/data/t1-dicom");
  Q_EMIT t1->editingFinished();
  EXPECT_EQ(read.back(), "/data/t1-dicom");
  EXPECT_EQ(panel.ShownT1Identity(), "Patient: Doe^Jane (ID NG0001), series 2 \"T1 MPRAGE\"");
  EXPECT_NE(label->palette().color(QPalette::WindowText), QColor(Qt::red));
  t1->setText("/data/two-series");
  Q_EMIT t1->editingFinished();
  EXPECT_EQ(panel.ShownT1Identity(), "/data/two-series: 2 DICOM series in this folder");
  EXPECT_EQ(label->palette().color(QPalette::WindowText), QColor(Qt::red));
  t1->setText("/data/t1.nii.gz"); // NIfTI: no identity, nothing shown
  Q_EMIT t1->editingFinished();
  EXPECT_EQ(panel.ShownT1Identity(), "");
}

TEST(SessionPanel, WarnsInRedWhenTheSessionSaysTheFmriIsAnotherPatients)
{
  neuroglow::SessionPanel panel;
  neuroglow::SessionView v;
  v.phase = "live";
  panel.ShowStatus(v);
  EXPECT_EQ(panel.ShownPatientWarning(), "");
  v.patientMismatch = "patient ID of the fMRI (X) differs from the T1's (Y): check you have the right patient";
  panel.ShowStatus(v);
  EXPECT_EQ(panel.ShownPatientWarning(), v.patientMismatch);
  auto* label = panel.findChild<QLabel*>("PatientWarningLabel");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->palette().color(QPalette::WindowText), QColor(Qt::red));
}

TEST(SessionPanel, AsksForTheSeriesTheOperatorChose)
{
  neuroglow::SessionPanel panel;
  ShowHostDefaults(panel);
  QVector<neuroglow::SessionRequest> asked;
  QObject::connect(
    &panel, &neuroglow::SessionPanel::StartRequested, [&](const neuroglow::SessionRequest& r) { asked.push_back(r); });
  panel.findChild<QLineEdit*>("SourceEdit")->setText("folder:/data/export");
  panel.findChild<QLineEdit*>("SeriesEdit")->setText(" 12 ");
  panel.findChild<QLineEdit*>("T1Edit")->setText("/data/t1/IM0001.dcm");
  panel.findChild<QLineEdit*>("OutputEdit")->setText("/data/session1");
  QTest::mouseClick(panel.findChild<QPushButton*>("StartButton"), Qt::LeftButton);
  ASSERT_EQ(asked.size(), 1);
  EXPECT_EQ(asked[0].series, "12");
  EXPECT_EQ(asked[0].t1, "/data/t1/IM0001.dcm");
}
