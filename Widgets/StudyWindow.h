#pragma once
// The participant's window of the user study (issue #22): full screen on the screen the
// experimenter picks, it shows each pair of activity pictures side by side (scaled to fit,
// aspect kept) for the presentation time (10 s in the paper), then hides them (grey) while an
// answer can still be given: "same", "different" or "I don't know", by button or by key
// (S / D / K, or 1 / 2 / 3). A short black blank separates the pairs; before each part an
// instruction screen waits for Space. It never says whether an answer was right.
//
// It writes nothing: each answer is the signal Answered, with its response time from the
// pair's onset and the onset from the part's start (seconds, QElapsedTimer's monotonic clock),
// emitted before the next pair can appear, so the host records it first. Esc asks whether to
// quit (Y quits, N goes on and shows the interrupted pair again from its start). Qt only.

#include <QElapsedTimer>
#include <QPointer>
#include <QString>
#include <QTimer>
#include <QVector>
#include <QWidget>

class QLabel;
class QPushButton;

namespace neuroglow
{

enum class StudyReply
{
  Same,
  Different,
  DontKnow
};

/// One pair as the participant sees it (the host resolves the paths).
struct StudyWindowTrial
{
  QString pair;                    // the pair's id ("p001")
  QString firstImage, secondImage; // shown left and right
  int part = 0;                    // 0-based; a new part starts after an instruction screen
  QString condition;               // "slices", "dvr", ... (never shown)
};

/// Seconds; the study's are 10 s and 0.5 s, tests use less.
struct StudyTiming
{
  double presentationS = 10.0; // the pair is visible this long from its onset
  double blankS = 0.5;         // black between an answer (or the instructions) and the next pair
};

class StudyPictures;

class StudyWindow : public QWidget
{
  Q_OBJECT

public:
  enum class Stage
  {
    NotStarted,
    Instructions, // "Part 2 of 2 ... press Space to begin"
    Blank,        // black, buttons off, the next pair loaded
    Pair,         // the two pictures, an answer is taken
    Hidden,       // grey after the presentation time, an answer is still taken
    ConfirmQuit,  // after Esc: Y quits, N goes on
    Done          // every trial answered, or quit
  };

  /// `trials` is the participant's whole order; the window starts at `firstTrial` (0-based:
  /// after the answers already recorded), with the instructions of that trial's part.
  StudyWindow(QVector<StudyWindowTrial> trials, int firstTrial, StudyTiming timing, QWidget* parent = nullptr);
  ~StudyWindow() override;
  StudyWindow(const StudyWindow&) = delete;
  StudyWindow& operator=(const StudyWindow&) = delete;

  /// Shows the first instruction screen (call after the window is shown).
  void Start();
  /// Moves to screen `screen` (0-based; the primary one if it does not exist), full screen or in a window.
  void ShowOn(int screen, bool fullScreen);

  Stage CurrentStage() const { return this->Now; }
  /// The trial shown or next to be shown (0-based; the trial count when all are answered).
  int CurrentTrial() const { return this->Next; }
  const StudyWindowTrial& Trial(int index) const { return this->Trials[index]; }
  int TrialCount() const { return this->Trials.size(); }
  /// The message on screen (instructions, the quit question, the end), "" while pairs run.
  QString ScreenText() const;
  /// The two pictures are on screen (false while hidden, blank, or between parts).
  bool PairVisible() const { return this->Now == Stage::Pair; }
  /// The keys, as the screen states them.
  static QString KeyLegend();

Q_SIGNALS:
  /// `trial` 0-based in the order; seconds.
  void Answered(int trial, neuroglow::StudyReply reply, double responseTimeS, double onsetS);
  /// Once: every trial answered (complete), or the participant quit or the window closed.
  void Ended(bool complete);
  /// The window closed (after Ended): Space on the end screen, Y to the quit question, the window manager.
  void Closed();

protected:
  void keyPressEvent(QKeyEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

private:
  QPushButton* AddButton(const QString& text, const QString& name, StudyReply reply);
  void Enter(Stage stage);
  void ShowInstructions();
  void ShowBlank();
  void ShowPair();
  void Reply(StudyReply reply);
  void AskToQuit();
  void GoOn();
  void Finish(bool complete);
  int PartCount() const;

  QVector<StudyWindowTrial> Trials;
  int Next = 0;
  StudyTiming Timing;
  Stage Now = Stage::NotStarted;
  Stage BeforeQuestion = Stage::NotStarted;
  bool PartStarted = false; // the part clock runs for the current trial's part
  bool Over = false;        // Ended was emitted
  QElapsedTimer PartClock, PairClock;
  double OnsetS = 0.0;
  QTimer StageTimer; // single shot: blank -> pair -> hidden
  QLabel* Message = nullptr;
  QLabel* Legend = nullptr;
  StudyPictures* Pictures = nullptr;
  QWidget* ButtonRow = nullptr;
  QVector<QPushButton*> Buttons;
};

} // namespace neuroglow

Q_DECLARE_METATYPE(neuroglow::StudyReply)
