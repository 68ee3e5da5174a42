#pragma once
// One participant's run of the user study (issue #22), for both hosts (the plugin's menu and
// `neuroglow-study run`): glue between Logic/Study (the manifest, the presentation order, the
// answer log) and the Qt-only StudyWindow, no ParaView. It reads DIR/study.json, computes the
// participant's order from the order of the conditions, opens their answer log and, when it
// already holds answers (a restart after a crash or a quit), checks that they are the order's
// first trials and continues after them. Every answer is appended (and fsync'ed) in the
// window's signal, before the next pair can be shown; nothing else is written.

#include "StudyManifest.h"
#include "StudyWindow.h"

#include <QObject>
#include <QString>

#include <memory>
#include <string>
#include <vector>

namespace neuroglow
{

class AnswerLog;

struct StudyRunOptions
{
  std::string studyFolder, participant;
  /// "NAME-first" (that condition's part first, then the others in the manifest's order:
  /// "slices-first", "dvr-first"), or every condition once, comma-separated ("dvr,slices").
  std::string order = "slices-first";
  int screen = 0; // 0-based; the primary screen if it does not exist
  bool fullScreen = true;
  double presentationS = 0.0; // 0: the manifest's (10 s in the paper); tests use less
  double blankS = 0.5;        // black between pairs, seconds
};

/// The conditions' indices in part order. Throws InputError naming the known conditions when
/// `order` names one the manifest lacks, repeats one, or (a list) leaves one out.
std::vector<int> StudyConditionOrder(const StudyManifest& manifest, const std::string& order);

class StudyRun : public QObject
{
  Q_OBJECT

public:
  /// Reads and checks everything before anything is shown: throws InputError (one line) on
  /// a bad folder, manifest, participant label or order, recorded answers that are not this
  /// order's first trials, or a participant who has answered every trial already.
  explicit StudyRun(const StudyRunOptions& options, QObject* parent = nullptr);
  ~StudyRun() override;
  StudyRun(const StudyRun&) = delete;
  StudyRun& operator=(const StudyRun&) = delete;

  /// Shows the window (on its screen) with the first instruction screen.
  void Start();
  StudyWindow* Window() const { return this->Shown.get(); }
  const std::vector<StudyTrial>& Order() const { return this->Trials; }
  /// The 0-based trial the run started at (the answers already recorded), and how many are recorded now.
  int FirstTrial() const { return this->First; }
  int AnsweredCount() const { return this->Answered; }
  /// The answers file, DIR/sub-P/beh/sub-P_task-compare_beh.tsv.
  std::string LogPath() const;
  /// Why the run stopped early, when an answer could not be written ("" otherwise).
  const QString& Error() const { return this->Failure; }

Q_SIGNALS:
  /// Once: every trial answered (complete), or the participant quit, or an answer could not be written.
  void Ended(bool complete);

private:
  void Record(int trial, StudyReply reply, double responseTimeS, double onsetS);
  StudyRunOptions Options;
  StudyManifest Manifest;
  std::vector<StudyTrial> Trials;
  std::unique_ptr<AnswerLog> Log;
  std::unique_ptr<StudyWindow> Shown;
  int First = 0, Answered = 0;
  QString Failure;
};

} // namespace neuroglow
