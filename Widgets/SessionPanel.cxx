#include "SessionPanel.h"

#include "BrowseField.h"
#include "DesignPlot.h"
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
#include <functional>
#include <utility>

namespace neuroglow
{
namespace
{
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
  , SeriesEdit(new QLineEdit(this))
  , T1Edit(new QLineEdit(this))
  , OutputEdit(new QLineEdit(this))
  , EventsEdit(new QLineEdit(this))
  , ContrastEdit(new QLineEdit(this))
  , T1Identity(new QLabel(this))
  , PatientWarning(new QLabel(this))
  , EventsRow(nullptr)
  , PeriodBox(new QDoubleSpinBox(this))
  , WindowBox(new QDoubleSpinBox(this))
  , MethodBox(new QComboBox(this))
  , TaskFirstBox(new QCheckBox(tr("task block first"), this))
  , ResumeBox(new QCheckBox(tr("continue the session recorded in this folder (after a crash)"), this))
  , BrainBox(new QCheckBox(tr("show the brain alone (extracted from the T1: the scalp would hide the glow)"), this))
  , StartButton(new QPushButton(tr("Start"), this))
  , StatusLabel(new QLabel(this))
  , CountsLabel(new QLabel(this))
  , LegendLabel(new QLabel(this))
  , Design(new DesignPlot(this))
  , DesignError(new QLabel(this))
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
  , Feedback(new FeedbackControls(this))
  , Log(new QPlainTextEdit(this))
{
  this->setObjectName("NeuroGlowSessionPanel");
  // The panel from top to bottom: what to run, Start, how it goes, the plots, the subject's
  // display, the log.
  auto* layout = new QVBoxLayout(this);
  auto* title = new QLabel(tr("<b>NeuroGlow real-time fMRI</b>"), this);
  title->setObjectName("TitleLabel");
  layout->addWidget(title);

  layout->addLayout(this->MakeSessionForm());

  this->StartButton->setObjectName("StartButton");
  layout->addWidget(this->StartButton);
  connect(this->StartButton, &QPushButton::clicked, this, &SessionPanel::OnStartStop);

  this->SetUpStatusLines();
  layout->addWidget(this->StatusLabel);
  layout->addWidget(this->PatientWarning);
  layout->addWidget(this->StepBar);
  layout->addWidget(this->CountsLabel);
  layout->addWidget(this->LegendLabel);
  layout->addWidget(this->MakeViewTabs(), 2);
  layout->addWidget(this->Feedback);
  layout->addWidget(this->MakeSubjectControls());
  connect(this->Feedback, &FeedbackControls::ThermometerChanged, this,
    [this] { Q_EMIT this->SubjectDisplayChanged(this->SubjectDisplay()); });
  this->Log->setObjectName("LogView");
  this->Log->setReadOnly(true);
  this->Log->setMaximumBlockCount(200);
  layout->addWidget(this->Log, 1);
  this->SetStatus(tr("No session running"));
}

QLayout* SessionPanel::MakeSessionForm()
{
  this->SetUpSessionFields();
  this->SetUpDesignFields();
  auto* form = new QFormLayout();
  form->addRow(tr("Source"), this->SourceEdit);
  form->addRow(tr("Series"), this->SeriesEdit);
  const BrowseFor t1{ tr("T1 image"),
    tr("T1: NIfTI or DICOM (*.nii *.nii.gz *.dcm *.DCM *.ima *.IMA DICOMDIR);;All files (*)"), "…", 28,
    [this] { this->ShowChosenT1Identity(); } };
  form->addRow(tr("T1"), WithBrowse(this->T1Edit, t1, this));
  form->addRow(this->T1Identity);
  this->BrainBox->setObjectName("BrainBox");
  form->addRow(QString(), this->BrainBox);
  form->addRow(tr("Session folder"), WithBrowse(this->OutputEdit, { tr("Session folder"), QString() }, this));
  BrowseFor events{ tr("Task design"), tr("BIDS events (*.tsv);;BrainVoyager protocol (*.prt);;All files (*)"),
    tr("Browse…"), 0, [this] { this->ShowChosenDesign(); } };
  this->EventsRow = WithBrowse(this->EventsEdit, events, this);
  form->addRow(tr("Events file"), this->EventsRow);
  form->addRow(tr("Contrast"), this->ContrastEdit);
  form->addRow(this->DesignError);
  form->addRow(this->Design);
  form->addRow(tr("Period (task + rest)"), this->PeriodBox);
  form->addRow(tr("Window"), this->WindowBox);
  form->addRow(tr("Method"), this->MethodBox);
  form->addRow(QString(), this->TaskFirstBox);
  form->addRow(QString(), this->ResumeBox);
  this->EnableDesignFields();
  return form;
}

void SessionPanel::SetUpDesignFields()
{
  this->EventsEdit->setObjectName("EventsFileEdit");
  this->EventsEdit->setPlaceholderText(tr("none: blocks of the period"));
  this->EventsEdit->setToolTip(tr("The task design: a BIDS events.tsv (onset, duration, trial_type) or a "
                                  "BrainVoyager .prt; rest, baseline, fixation and null rows are the baseline."));
  this->ContrastEdit->setObjectName("ContrastEdit");
  this->ContrastEdit->setPlaceholderText(tr("e.g. A-B; empty: every condition +1"));
  this->DesignError->setObjectName("DesignErrorLabel");
  this->DesignError->setWordWrap(true);
  QPalette red = this->DesignError->palette();
  red.setColor(QPalette::WindowText, Qt::red);
  this->DesignError->setPalette(red);
  this->DesignError->setVisible(false);
  this->Design->setVisible(false);
  connect(this->EventsEdit, &QLineEdit::textChanged, this, &SessionPanel::EnableDesignFields);
  // Read when the operator is done with a field, not at every key.
  connect(this->EventsEdit, &QLineEdit::editingFinished, this, &SessionPanel::ShowChosenDesign);
  connect(this->ContrastEdit, &QLineEdit::editingFinished, this, &SessionPanel::ShowChosenDesign);
}

void SessionPanel::SetDesignReader(DesignReader reader)
{
  this->DesignFileReader = std::move(reader);
  this->ShowChosenDesign();
}

void SessionPanel::EnableDesignFields()
{
  const bool file = !this->EventsEdit->text().trimmed().isEmpty();
  this->EventsRow->setEnabled(!this->Running);
  this->ContrastEdit->setEnabled(!this->Running && file);
  this->PeriodBox->setEnabled(!this->Running && !file); // the block shortcut is for runs without a file
  this->TaskFirstBox->setEnabled(!this->Running && !file);
}

bool SessionPanel::ShowChosenDesign()
{
  const QString file = this->EventsEdit->text().trimmed();
  if (file.isEmpty() || !this->DesignFileReader)
  {
    this->DesignError->setVisible(false);
    this->Design->setVisible(false);
    return true;
  }
  const DesignReading reading = this->DesignFileReader(file, this->ContrastEdit->text().trimmed());
  const bool usable = reading.error.isEmpty();
  this->DesignError->setText(reading.error);
  this->DesignError->setVisible(!usable);
  this->Design->SetDesign(usable ? reading.design : DesignView{});
  this->Design->setVisible(usable);
  return usable;
}

void SessionPanel::SetUpSessionFields()
{
  // The object names are the paths GUI test scripts find the fields by.
  this->SourceEdit->setObjectName("SourceEdit");
  this->SourceEdit->setPlaceholderText("igtl://127.0.0.1:18944, folder:/path, replay:run.nii.gz");
  this->SeriesEdit->setObjectName("SeriesEdit");
  this->SeriesEdit->setPlaceholderText(tr("folder: number or description; empty: the acquisition"));
  this->SeriesEdit->setToolTip(tr("The DICOM series to take from the watched folder. Without one, the scanner's "
                                  "motion-corrected copies, phase images and localisers are left out."));
  this->T1Edit->setObjectName("T1Edit");
  this->T1Edit->setToolTip(tr("NIfTI, a DICOM file of the series (or its folder), or a DICOMDIR"));
  this->T1Identity->setObjectName("T1IdentityLabel");
  this->T1Identity->setWordWrap(true);
  this->T1Identity->setVisible(false);
  connect(this->T1Edit, &QLineEdit::editingFinished, this, &SessionPanel::ShowChosenT1Identity);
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

void SessionPanel::SetT1IdentityReader(T1IdentityReader reader)
{
  this->T1IdentityFileReader = std::move(reader);
  this->ShowChosenT1Identity();
}

void SessionPanel::ShowChosenT1Identity()
{
  const QString t1 = this->T1Edit->text().trimmed();
  const T1IdentityView id =
    t1.isEmpty() || !this->T1IdentityFileReader ? T1IdentityView{} : this->T1IdentityFileReader(t1);
  QString text = id.error;
  if (text.isEmpty() && (!id.patientName.isEmpty() || !id.patientId.isEmpty() || !id.seriesDescription.isEmpty()))
  {
    text = tr("Patient: %1 (ID %2), series").arg(id.patientName, id.patientId);
    text += id.seriesNumber >= 0 ? QStringLiteral(" %1").arg(id.seriesNumber) : QString();
    text += id.seriesDescription.isEmpty() ? QString() : QStringLiteral(" \"%1\"").arg(id.seriesDescription);
  }
  QPalette palette = this->T1Identity->palette();
  palette.setColor(QPalette::WindowText, id.error.isEmpty() ? this->palette().color(QPalette::WindowText) : Qt::red);
  this->T1Identity->setPalette(palette);
  this->T1Identity->setText(text);
  this->T1Identity->setVisible(!text.isEmpty());
}

QString SessionPanel::ShownT1Identity() const
{
  return this->T1Identity->isVisibleTo(this) ? this->T1Identity->text() : QString();
}

QString SessionPanel::ShownPatientWarning() const
{
  return this->PatientWarning->isVisibleTo(this) ? this->PatientWarning->text() : QString();
}

void SessionPanel::SetUpStatusLines()
{
  // The fMRI's patient is not the T1's: loud, in red, above the counts.
  this->PatientWarning->setObjectName("PatientWarningLabel");
  this->PatientWarning->setWordWrap(true);
  QPalette red = this->PatientWarning->palette();
  red.setColor(QPalette::WindowText, Qt::red);
  this->PatientWarning->setPalette(red);
  this->PatientWarning->setVisible(false);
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
  this->SeriesEdit->setText(r.series);
  this->T1Edit->setText(r.t1);
  this->ShowChosenT1Identity();
  this->OutputEdit->setText(r.outputFolder);
  this->EventsEdit->setText(r.eventsFile);
  this->ContrastEdit->setText(r.contrast);
  this->PeriodBox->setValue(r.periodS);
  this->WindowBox->setValue(r.windowS);
  this->MethodBox->setCurrentIndex(r.glm ? 1 : 0);
  this->TaskFirstBox->setChecked(r.taskFirst);
  this->BrainBox->setChecked(r.brainExtraction);
  this->Feedback->SetRequest(r.feedback);
  this->ShowChosenDesign();
}

SessionRequest SessionPanel::Request() const
{
  SessionRequest r;
  r.source = this->SourceEdit->text().trimmed();
  r.series = this->SeriesEdit->text().trimmed();
  r.t1 = this->T1Edit->text().trimmed();
  r.outputFolder = this->OutputEdit->text().trimmed();
  r.eventsFile = this->EventsEdit->text().trimmed();
  r.contrast = r.eventsFile.isEmpty() ? QString() : this->ContrastEdit->text().trimmed();
  r.periodS = this->PeriodBox->value();
  r.windowS = this->WindowBox->value();
  r.glm = this->MethodBox->currentIndex() == 1;
  r.taskFirst = this->TaskFirstBox->isChecked();
  r.resume = this->ResumeBox->isChecked();
  r.brainExtraction = this->BrainBox->isChecked();
  r.feedback = this->Feedback->Request();
  return r;
}

void SessionPanel::ShowRequest(const SessionRequest& r)
{
  this->SourceEdit->setText(r.source);
  this->SeriesEdit->setText(r.series);
  this->T1Edit->setText(r.t1);
  this->ShowChosenT1Identity();
  this->OutputEdit->setText(r.outputFolder);
  this->EventsEdit->setText(r.eventsFile);
  this->ContrastEdit->setText(r.contrast);
  this->PeriodBox->setValue(r.periodS);
  this->WindowBox->setValue(r.windowS);
  this->MethodBox->setCurrentIndex(r.glm ? 1 : 0);
  this->TaskFirstBox->setChecked(r.taskFirst);
  this->ResumeBox->setChecked(r.resume);
  this->BrainBox->setChecked(r.brainExtraction);
  this->Feedback->SetRequest(r.feedback);
  this->ShowChosenDesign();
}

void SessionPanel::SetRunning(bool running)
{
  this->Running = running;
  this->StartButton->setText(running ? tr("Stop") : tr("Start"));
  for (QWidget* w : { static_cast<QWidget*>(this->SourceEdit), static_cast<QWidget*>(this->SeriesEdit),
         static_cast<QWidget*>(this->T1Edit), static_cast<QWidget*>(this->OutputEdit),
         static_cast<QWidget*>(this->WindowBox), static_cast<QWidget*>(this->MethodBox),
         static_cast<QWidget*>(this->ResumeBox), static_cast<QWidget*>(this->BrainBox) })
  {
    w->setEnabled(!running);
  }
  this->Feedback->SetSessionRunning(running);
  this->EnableDesignFields(); // the design's fields also depend on whether a file is chosen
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
  if (!this->ShowChosenDesign()) // read again: the file may have changed since it was chosen
  {
    this->ShowError(tr("Not started: %1").arg(this->DesignError->text()));
    return;
  }
  this->Log->clear();
  this->PatientWarning->setVisible(false); // said again by the new session if it applies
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
  this->PatientWarning->setText(v.patientMismatch);
  this->PatientWarning->setVisible(!v.patientMismatch.isEmpty());
  this->LegendLabel->setText(v.glowLegend);
  this->Feedback->ShowValue(v.feedback);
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
  s.thermometer = this->Feedback->Thermometer();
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

void SessionPanel::ShowNote(const QString& line)
{
  this->Log->appendPlainText(line);
}

} // namespace neuroglow
