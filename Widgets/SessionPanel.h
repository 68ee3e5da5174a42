#pragma once
// The "Real-time fMRI" operator panel (Qt only, no ParaView): where the live session is set
// up, started and watched. It knows nothing of the pipeline: Start asks for a session with
// a SessionRequest (signal), and the host shows what the session reports through
// ShowStatus() and ShowMotion(). Inputs are checked here first, with a message naming what
// is missing, so the operator never starts a session that cannot run. The task design is the
// block shortcut (period, block order) or an events file with a contrast; the host reads that
// file (SetDesignReader: Widgets know no file format) and the panel plots it under the picker,
// or says in red why it cannot be used, and then does not start. The T1's patient and series
// are shown under its picker, as the host reads them (SetT1IdentityReader), and a session's
// warning that the fMRI is another patient's is shown in red (SessionView::patientMismatch).

#include "DesignPlot.h"
#include "FeedbackControls.h"
#include "TimeCoursePlot.h"

#include <QImage>
#include <QPoint>
#include <QString>
#include <QVector>
#include <QWidget>

#include <functional>
#include <optional>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QTabWidget;

namespace neuroglow
{

class MotionPlot;
class SliceMosaicView;

/// What the operator asked for. The panel has no defaults of its own: its host shows it the
/// session's (ShowRequest), which are written once, in Logic (SessionOptions).
struct SessionRequest
{
  QString source;       // replay:..., folder:..., igtl://HOST:PORT
  QString series;       // folder: the DICOM series to take (number or description); empty: the acquisition
  QString t1;           // T1: NIfTI, a DICOM file of the series, its folder or a DICOMDIR
  QString outputFolder; // the session folder (recording, exports)
  QString eventsFile;   // BIDS events.tsv or BrainVoyager .prt; empty: blocks of periodS
  QString contrast;     // e.g. "A-B"; empty: every condition +1 (always empty without eventsFile)
  double periodS = 0.0, windowS = 0.0;
  bool glm = false, taskFirst = true; // taskFirst: the blocks' order (unused with eventsFile)
  bool resume = false;                // continue the session recorded in outputFolder itself (after a crash)
  bool brainExtraction = true;        // show and light the brain alone (the scalp would hide the glow)
  FeedbackRequest feedback;           // neurofeedback (no region: none)
};

/// The host's reading of an events file weighed by a contrast: the design to plot, or the one
/// line (naming the file and line) saying why the file or the contrast cannot be used.
struct DesignReading
{
  DesignView design;
  QString error; // empty: the design is usable
};
using DesignReader = std::function<DesignReading(const QString& eventsFile, const QString& contrast)>;

/// The host's reading of the chosen T1's identity (a DICOM T1's patient and series; all empty
/// for NIfTI), or the one line saying why it cannot be read.
struct T1IdentityView
{
  QString patientName, patientId, seriesDescription;
  long seriesNumber = -1;
  QString error; // empty: read
};
using T1IdentityReader = std::function<T1IdentityView(const QString& t1)>;

/// What the session says, for the panel to show.
struct SessionView
{
  QString phase; // "live", "preparing", ...
  QString step;  // pre-live step, with stepFraction 0..1
  double stepFraction = 0.0;
  long received = 0, recorded = 0, processed = 0, flagged = 0, notRecorded = 0;
  double processingMs = 0.0;  // motion .. map of the last volume
  double latencyMs = 0.0;     // arrival -> displayed of the last map shown
  double lightFraction = 1.0; // < 1 while the T1's ambient light is recomputed (the old one shown)
  QString glowLegend;         // which voxels glow and the glow's scale (empty before the first map)
  QVector<QString> log;       // the newest lines, newest last
  long logLines = 0;          // lines ever logged (log holds the last of them)
  QString patientMismatch;    // the fMRI is another patient's than the T1 (shown in red); empty: not seen
  QString feedback;           // the newest neurofeedback value sent, as shown; empty: none
};

/// One row of the motion plot: translations (mm), rotations (degrees), FD (mm).
struct MotionRow
{
  double t[3] = { 0, 0, 0 };
  double rDeg[3] = { 0, 0, 0 };
  double fdMm = 0.0;
  bool censored = false; // FD above the session's threshold
  bool spike = false;    // DVARS far above the run's median
};

/// How the subject's display should look.
struct SubjectDisplaySettings
{
  enum class Camera
  {
    Mirror, // follows the operator's view
    Fixed,  // keeps the camera it had when chosen
    Blank   // shows nothing but the cue
  };
  bool shown = false;
  int screen = 0; // index into the screens the panel lists
  bool fullScreen = true;
  Camera camera = Camera::Mirror;
  bool cue = true;                 // the paradigm cue (green task, red rest)
  ThermometerSettings thermometer; // the neurofeedback value beside the view
};

class SessionPanel : public QWidget
{
  Q_OBJECT

public:
  explicit SessionPanel(QWidget* parent = nullptr);
  ~SessionPanel() override;
  SessionPanel(const SessionPanel&) = delete;
  SessionPanel& operator=(const SessionPanel&) = delete;

  /// One line describing the session state, e.g. "No session running".
  void SetStatus(const QString& status);
  QString Status() const;

  /// How the panel reads a chosen events file (the host's Logic). Without one an events file
  /// is passed on unread: not plotted, and checked only by the session.
  void SetDesignReader(DesignReader reader);
  /// How the panel reads a chosen T1's patient and series (the host's Logic). Without one
  /// nothing is shown under the T1.
  void SetT1IdentityReader(T1IdentityReader reader);
  /// The T1's patient and series line as shown ("Patient: Doe^Jane (ID NG0001), series 2 "T1"").
  QString ShownT1Identity() const;
  /// The red warning about the fMRI's patient as shown (empty: none).
  QString ShownPatientWarning() const;
  /// Fills the form (the demo, or the last session's settings).
  void SetRequest(const SessionRequest& request);
  SessionRequest Request() const;
  /// The host says whether a session runs (the button reads Start or Stop).
  void SetRunning(bool running);
  void ShowStatus(const SessionView& view);
  /// Fills the fields with a running session's settings (one started by a script, which the
  /// panel follows), so the operator sees what is running.
  void ShowRequest(const SessionRequest& request);
  /// The counts line as shown (received, recorded, ..., display latency).
  QString ShownCounts() const;
  /// The motion plot's rows; FD above `fdThresholdMm` marks a volume for censoring (0: no line).
  void ShowMotion(const QVector<MotionRow>& rows, double fdThresholdMm = 0.0);
  /// A failure to show loudly (in the status line and the log).
  void ShowError(const QString& message);
  /// A line for the log alone (how a render server draws, say).
  void ShowNote(const QString& line);
  /// The slice mosaic (the conventional 2D display), with the followed voxel's pixel marked.
  void ShowMosaic(const QImage& mosaic, const std::optional<QPoint>& marker);
  void ShowTimeCourse(const TimeCourseView& course);
  SubjectDisplaySettings SubjectDisplay() const;
  /// Writes the slice mosaic shown as PNG; says in the status line where, or why not.
  bool SaveMosaic(const QString& path);

Q_SIGNALS:
  void StartRequested(const neuroglow::SessionRequest& request);
  void StopRequested();
  /// The operator clicked the slice mosaic at this image pixel.
  void VoxelPicked(QPoint mosaicPixel);
  void SubjectDisplayChanged(const neuroglow::SubjectDisplaySettings& settings);

private:
  void OnStartStop();
  QLayout* MakeSessionForm();
  void SetUpSessionFields();
  void SetUpDesignFields();
  /// Period and block order only without an events file, the contrast only with one.
  void EnableDesignFields();
  /// Reads the chosen events file through the host and shows its plot, or why not in red;
  /// false when a file is chosen that cannot be used.
  bool ShowChosenDesign();
  /// Reads the chosen T1's identity through the host and shows it under the T1.
  void ShowChosenT1Identity();
  void SetUpStatusLines();
  QWidget* MakeViewTabs();
  QWidget* MakeSubjectControls();

  QLineEdit *SourceEdit, *SeriesEdit, *T1Edit, *OutputEdit, *EventsEdit, *ContrastEdit;
  QLabel* T1Identity;     // the T1's patient and series (or why they cannot be read, red)
  QLabel* PatientWarning; // the fMRI is another patient's (red)
  T1IdentityReader T1IdentityFileReader;
  QWidget* EventsRow; // the events file's edit and its Browse button
  QDoubleSpinBox *PeriodBox, *WindowBox;
  QComboBox* MethodBox;
  QCheckBox* TaskFirstBox;
  QCheckBox* ResumeBox;
  QCheckBox* BrainBox;
  QPushButton* StartButton;
  QLabel *StatusLabel, *CountsLabel, *LegendLabel;
  DesignPlot* Design;
  QLabel* DesignError; // why the events file or the contrast cannot be used (red)
  DesignReader DesignFileReader;
  QProgressBar* StepBar;
  MotionPlot* Plot;
  TimeCoursePlot* Course;
  SliceMosaicView* Mosaic;
  QTabWidget* Views;
  QCheckBox *SubjectShowBox, *SubjectFullScreenBox, *SubjectCueBox;
  QComboBox *SubjectScreenBox, *SubjectCameraBox;
  FeedbackControls* Feedback;
  QPlainTextEdit* Log;
  bool Running = false;
  long LogShown = 0; // of SessionView::logLines
};

} // namespace neuroglow
