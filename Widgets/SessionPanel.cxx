#include "SessionPanel.h"

#include "MotionPlot.h"
#include "SliceMosaicView.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QTabWidget>
#include <QVBoxLayout>

#include <algorithm>

namespace neuroglow
{
namespace
{
// A line edit with a browse button beside it; `folder` picks a folder instead of a file.
QWidget* WithBrowse(QLineEdit* edit, bool folder, QWidget* parent)
{
  auto* row = new QWidget(parent);
  row->setObjectName(edit->objectName() + "Row"); // a stable path for GUI test scripts
  auto* layout = new QHBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* browse = new QPushButton("…", row);
  browse->setObjectName(edit->objectName() + "Browse");
  browse->setMaximumWidth(28);
  QObject::connect(browse, &QPushButton::clicked, row, [edit, folder, row] {
    const QString picked = folder
      ? QFileDialog::getExistingDirectory(row, QObject::tr("Session folder"))
      : QFileDialog::getOpenFileName(row, QObject::tr("T1 image"), QString(), QObject::tr("NIfTI (*.nii *.nii.gz)"));
    if (!picked.isEmpty())
    {
      edit->setText(picked);
    }
  });
  layout->addWidget(edit, 1);
  layout->addWidget(browse);
  return row;
}

// The motion tab: the plot under its units.
QWidget* MotionTab(MotionPlot* plot, QWidget* parent)
{
  auto* tab = new QWidget(parent);
  auto* layout = new QVBoxLayout(tab);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(new QLabel(SessionPanel::tr("translation (mm), rotation (°), FD (mm)"), tab));
  layout->addWidget(plot, 1);
  return tab;
}

// The time course tab: the followed voxel's signal, and how to pick another.
QWidget* TimeCourseTab(TimeCoursePlot* course, QWidget* parent)
{
  auto* tab = new QWidget(parent);
  auto* layout = new QVBoxLayout(tab);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(course, 1);
  layout->addWidget(
    new QLabel(SessionPanel::tr("Click a voxel in the slices to follow it (else: the most active)."), tab));
  return tab;
}
} // namespace

SessionPanel::SessionPanel(QWidget* parent)
  : QWidget(parent)
  , SourceEdit(new QLineEdit(this))
  , T1Edit(new QLineEdit(this))
  , OutputEdit(new QLineEdit(this))
  , PeriodBox(new QDoubleSpinBox(this))
  , WindowBox(new QDoubleSpinBox(this))
  , MethodBox(new QComboBox(this))
  , TaskFirstBox(new QCheckBox(tr("task block first"), this))
  , ResumeBox(new QCheckBox(tr("continue the session recorded in this folder (after a crash)"), this))
  , StartButton(new QPushButton(tr("Start"), this))
  , StatusLabel(new QLabel(this))
  , CountsLabel(new QLabel(this))
  , LegendLabel(new QLabel(this))
  , StepBar(new QProgressBar(this))
  , Plot(new MotionPlot(this))
  , Course(new TimeCoursePlot(this))
  , Mosaic(new SliceMosaicView(this))
  , Views(new QTabWidget(this))
  , SubjectShowBox(new QCheckBox(tr("show"), this))
  , SubjectFullScreenBox(new QCheckBox(tr("full screen"), this))
  , SubjectCueBox(new QCheckBox(tr("paradigm cue (green task, red rest)"), this))
  , SubjectScreenBox(new QComboBox(this))
  , SubjectCameraBox(new QComboBox(this))
  , Log(new QPlainTextEdit(this))
{
  this->setObjectName("NeuroGlowSessionPanel");
  // The panel from top to bottom: what to run, Start, how it goes, the plots, the subject's
  // display, the log.
  auto* layout = new QVBoxLayout(this);
  auto* title = new QLabel(tr("<b>NeuroGlow real-time fMRI</b>"), this);
  title->setObjectName("TitleLabel");
  layout->addWidget(title);

  this->SetUpSessionFields();
  auto* form = new QFormLayout();
  form->addRow(tr("Source"), this->SourceEdit);
  form->addRow(tr("T1"), WithBrowse(this->T1Edit, false, this));
  form->addRow(tr("Session folder"), WithBrowse(this->OutputEdit, true, this));
  form->addRow(tr("Period (task + rest)"), this->PeriodBox);
  form->addRow(tr("Window"), this->WindowBox);
  form->addRow(tr("Method"), this->MethodBox);
  form->addRow(QString(), this->TaskFirstBox);
  form->addRow(QString(), this->ResumeBox);
  layout->addLayout(form);

  this->StartButton->setObjectName("StartButton");
  layout->addWidget(this->StartButton);
  connect(this->StartButton, &QPushButton::clicked, this, &SessionPanel::OnStartStop);

  this->SetUpStatusLines();
  layout->addWidget(this->StatusLabel);
  layout->addWidget(this->StepBar);
  layout->addWidget(this->CountsLabel);
  layout->addWidget(this->LegendLabel);
  layout->addWidget(this->MakeViewTabs(), 2);
  layout->addWidget(this->MakeSubjectControls());
  this->Log->setObjectName("LogView");
  this->Log->setReadOnly(true);
  this->Log->setMaximumBlockCount(200);
  layout->addWidget(this->Log, 1);
  this->SetStatus(tr("No session running"));
}

void SessionPanel::SetUpSessionFields()
{
  // The object names are the paths GUI test scripts find the fields by.
  this->SourceEdit->setObjectName("SourceEdit");
  this->SourceEdit->setPlaceholderText("igtl://127.0.0.1:18944, folder:/path, replay:run.nii.gz");
  this->T1Edit->setObjectName("T1Edit");
  this->OutputEdit->setObjectName("OutputEdit");
  this->PeriodBox->setObjectName("PeriodBox");
  this->PeriodBox->setRange(2.0, 600.0);
  this->PeriodBox->setSuffix(" s");
  this->WindowBox->setObjectName("WindowBox");
  this->WindowBox->setRange(10.0, 1200.0);
  this->WindowBox->setSuffix(" s");
  this->MethodBox->setObjectName("MethodBox");
  this->MethodBox->addItems({ "CCA", "GLM" });
  this->TaskFirstBox->setObjectName("TaskFirstBox");
  this->ResumeBox->setObjectName("ResumeBox");
  this->ResumeBox->setToolTip(tr("The session folder is then the folder of that session (session-...): "
                                 "its recorded volumes refill the window, and the source goes on."));
}

void SessionPanel::SetUpStatusLines()
{
  this->StatusLabel->setObjectName("StatusLabel");
  this->StatusLabel->setWordWrap(true);
  this->CountsLabel->setObjectName("CountsLabel");
  this->CountsLabel->setWordWrap(true);
  this->LegendLabel->setObjectName("GlowLegendLabel");
  this->LegendLabel->setWordWrap(true);
  // The step under way before the live phase, or the ambient light being recomputed.
  this->StepBar->setObjectName("StepBar");
  this->StepBar->setRange(0, 100);
  this->StepBar->setVisible(false);
}

QWidget* SessionPanel::MakeViewTabs()
{
  // The plots and the 2D display share one place: the operator looks at one at a time.
  QWidget* motion = MotionTab(this->Plot, this);
  auto* slices = new QWidget(this);
  auto* slicesLayout = new QVBoxLayout(slices);
  slicesLayout->setContentsMargins(0, 0, 0, 0);
  slicesLayout->addWidget(this->Mosaic, 1);
  auto* save = new QPushButton(tr("Save PNG…"), slices);
  save->setObjectName("SaveMosaicButton");
  slicesLayout->addWidget(save);
  connect(save, &QPushButton::clicked, this, [this] {
    const QString path =
      QFileDialog::getSaveFileName(this, tr("Save the slice mosaic"), this->OutputEdit->text(), tr("PNG (*.png)"));
    if (!path.isEmpty())
    {
      this->SaveMosaic(path);
    }
  });
  QWidget* course = TimeCourseTab(this->Course, this);
  this->Views->setObjectName("ViewTabs");
  this->Views->addTab(motion, tr("Motion"));
  this->Views->addTab(course, tr("Time course"));
  this->Views->addTab(slices, tr("Slices"));
  connect(this->Mosaic, &SliceMosaicView::PixelPicked, this, &SessionPanel::VoxelPicked);
  return this->Views;
}

SessionPanel::~SessionPanel() = default;

void SessionPanel::SetStatus(const QString& status)
{
  this->StatusLabel->setText(status);
}

QString SessionPanel::Status() const
{
  return this->StatusLabel->text();
}

void SessionPanel::SetRequest(const SessionRequest& r)
{
  this->SourceEdit->setText(r.source);
  this->T1Edit->setText(r.t1);
  this->OutputEdit->setText(r.outputFolder);
  this->PeriodBox->setValue(r.periodS);
  this->WindowBox->setValue(r.windowS);
  this->MethodBox->setCurrentIndex(r.glm ? 1 : 0);
  this->TaskFirstBox->setChecked(r.taskFirst);
}

SessionRequest SessionPanel::Request() const
{
  SessionRequest r;
  r.source = this->SourceEdit->text().trimmed();
  r.t1 = this->T1Edit->text().trimmed();
  r.outputFolder = this->OutputEdit->text().trimmed();
  r.periodS = this->PeriodBox->value();
  r.windowS = this->WindowBox->value();
  r.glm = this->MethodBox->currentIndex() == 1;
  r.taskFirst = this->TaskFirstBox->isChecked();
  r.resume = this->ResumeBox->isChecked();
  return r;
}

void SessionPanel::ShowRequest(const SessionRequest& r)
{
  this->SourceEdit->setText(r.source);
  this->T1Edit->setText(r.t1);
  this->OutputEdit->setText(r.outputFolder);
  this->PeriodBox->setValue(r.periodS);
  this->WindowBox->setValue(r.windowS);
  this->MethodBox->setCurrentIndex(r.glm ? 1 : 0);
  this->TaskFirstBox->setChecked(r.taskFirst);
  this->ResumeBox->setChecked(r.resume);
}

void SessionPanel::SetRunning(bool running)
{
  this->Running = running;
  this->StartButton->setText(running ? tr("Stop") : tr("Start"));
  for (QWidget* w : { static_cast<QWidget*>(this->SourceEdit), static_cast<QWidget*>(this->T1Edit),
         static_cast<QWidget*>(this->OutputEdit), static_cast<QWidget*>(this->PeriodBox),
         static_cast<QWidget*>(this->WindowBox), static_cast<QWidget*>(this->MethodBox),
         static_cast<QWidget*>(this->TaskFirstBox), static_cast<QWidget*>(this->ResumeBox) })
  {
    w->setEnabled(!running);
  }
}

void SessionPanel::OnStartStop()
{
  if (this->Running)
  {
    Q_EMIT this->StopRequested();
    return;
  }
  const SessionRequest r = this->Request();
  QString missing;
  if (r.source.isEmpty())
  {
    missing = tr("a source (igtl://HOST:PORT, folder:DIR or replay:FILE)");
  }
  else if (r.t1.isEmpty())
  {
    missing = tr("the subject's T1 image");
  }
  else if (r.outputFolder.isEmpty())
  {
    missing = tr("a session folder for the recording and the exports");
  }
  if (!missing.isEmpty())
  {
    this->ShowError(tr("Not started: give %1.").arg(missing));
    return;
  }
  this->Log->clear();
  this->LogShown = 0;
  Q_EMIT this->StartRequested(r);
}

void SessionPanel::ShowStatus(const SessionView& v)
{
  this->SetStatus(tr("Session %1").arg(v.phase));
  const bool preparing = !v.step.isEmpty() && v.stepFraction < 1.0 && v.phase == "preparing";
  const bool lighting = v.lightFraction < 1.0;
  this->StepBar->setVisible(preparing || lighting);
  if (preparing)
  {
    this->StepBar->setFormat(v.step + " %p%");
    this->StepBar->setValue(static_cast<int>(100 * v.stepFraction));
  }
  else if (lighting)
  {
    // In the background; the views keep the previous lighting meanwhile.
    this->StepBar->setFormat(tr("ambient light (LAO) %p%"));
    this->StepBar->setValue(static_cast<int>(100 * v.lightFraction));
  }
  QString counts = tr("%1 received, %2 recorded, %3 processed, %4 flagged; processing %5 ms, display latency %6 ms")
                     .arg(v.received)
                     .arg(v.recorded)
                     .arg(v.processed)
                     .arg(v.flagged)
                     .arg(v.processingMs, 0, 'f', 0)
                     .arg(v.latencyMs, 0, 'f', 0);
  if (v.notRecorded > 0)
  {
    counts += tr("; %1 NOT RECORDED").arg(v.notRecorded);
  }
  this->CountsLabel->setText(counts);
  this->LegendLabel->setText(v.glowLegend);
  const long firstKept = v.logLines - v.log.size();
  for (long n = std::max(this->LogShown, firstKept); n < v.logLines; ++n)
  {
    this->Log->appendPlainText(v.log[static_cast<int>(n - firstKept)]);
  }
  this->LogShown = std::max(this->LogShown, v.logLines);
}

QString SessionPanel::ShownCounts() const
{
  return this->CountsLabel->text();
}

void SessionPanel::ShowMotion(const QVector<MotionRow>& rows, double fdThresholdMm)
{
  this->Plot->SetFdThreshold(fdThresholdMm);
  this->Plot->SetRows(rows);
}

QWidget* SessionPanel::MakeSubjectControls()
{
  auto* box = new QGroupBox(tr("Subject display"), this);
  box->setObjectName("SubjectGroup");
  auto* form = new QFormLayout(box);
  this->SubjectShowBox->setObjectName("SubjectShowBox");
  this->SubjectFullScreenBox->setObjectName("SubjectFullScreenBox");
  this->SubjectFullScreenBox->setChecked(true);
  this->SubjectCueBox->setObjectName("SubjectCueBox");
  this->SubjectCueBox->setChecked(true);
  this->SubjectScreenBox->setObjectName("SubjectScreenBox");
  const auto screens = QGuiApplication::screens();
  for (int n = 0; n < screens.size(); ++n)
  {
    const QRect g = screens[n]->geometry();
    this->SubjectScreenBox->addItem(
      QString("%1: %2 (%3x%4)").arg(n + 1).arg(screens[n]->name()).arg(g.width()).arg(g.height()));
  }
  this->SubjectScreenBox->setCurrentIndex(screens.size() > 1 ? 1 : 0); // the second screen when there is one
  this->SubjectCameraBox->setObjectName("SubjectCameraBox");
  this->SubjectCameraBox->addItems({ tr("mirror my camera"), tr("fixed camera"), tr("blank") });
  auto* row = new QWidget(box);
  row->setObjectName("SubjectWindowRow");
  auto* rowLayout = new QHBoxLayout(row);
  rowLayout->setContentsMargins(0, 0, 0, 0);
  rowLayout->addWidget(this->SubjectShowBox);
  rowLayout->addWidget(this->SubjectFullScreenBox);
  form->addRow(tr("Window"), row);
  form->addRow(tr("Screen"), this->SubjectScreenBox);
  form->addRow(tr("Camera"), this->SubjectCameraBox);
  form->addRow(QString(), this->SubjectCueBox);
  auto changed = [this] { Q_EMIT this->SubjectDisplayChanged(this->SubjectDisplay()); };
  for (QCheckBox* check : { this->SubjectShowBox, this->SubjectFullScreenBox, this->SubjectCueBox })
  {
    connect(check, &QCheckBox::toggled, this, changed);
  }
  for (QComboBox* combo : { this->SubjectScreenBox, this->SubjectCameraBox })
  {
    connect(combo, QOverload<int>::of(&QComboBox::currentIndexChanged), this, changed);
  }
  return box;
}

SubjectDisplaySettings SessionPanel::SubjectDisplay() const
{
  SubjectDisplaySettings s;
  s.shown = this->SubjectShowBox->isChecked();
  s.screen = std::max(0, this->SubjectScreenBox->currentIndex());
  s.fullScreen = this->SubjectFullScreenBox->isChecked();
  s.camera = static_cast<SubjectDisplaySettings::Camera>(std::max(0, this->SubjectCameraBox->currentIndex()));
  s.cue = this->SubjectCueBox->isChecked();
  return s;
}

void SessionPanel::ShowMosaic(const QImage& mosaic, const std::optional<QPoint>& marker)
{
  this->Mosaic->SetImage(mosaic);
  this->Mosaic->SetMarker(marker);
}

void SessionPanel::ShowTimeCourse(const TimeCourseView& course)
{
  this->Course->SetCourse(course);
}

bool SessionPanel::SaveMosaic(const QString& path)
{
  const bool saved = this->Mosaic->Save(path);
  saved ? this->SetStatus(tr("Slice mosaic saved: %1").arg(path))
        : this->ShowError(tr("Slice mosaic NOT saved to %1 (no image yet, or the file cannot be written)").arg(path));
  return saved;
}

void SessionPanel::ShowError(const QString& message)
{
  this->SetStatus(message);
  this->Log->appendPlainText(message);
}

} // namespace neuroglow
