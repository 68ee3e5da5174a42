#pragma once
// The NeuroGlow menu's "User study...": the experimenter chooses the study folder, the
// participant and the order (StudySetupDialog), and the participant's study window opens in
// ParaView's own process (StudyRun), on the chosen screen. The answers are written as they
// are given; the window closes itself at the end or when the participant quits. Glue only.

#include "StudySetupDialog.h"

#include <QActionGroup>
#include <QPointer>

namespace neuroglow
{
class StudyRun;
}

class pqNeuroGlowStudyActions : public QActionGroup
{
  Q_OBJECT

public:
  explicit pqNeuroGlowStudyActions(QObject* parent);
  ~pqNeuroGlowStudyActions() override;

private:
  void RunStudy();
  neuroglow::StudySetup Last; // the dialog starts from the previous choice (the next participant)
  QPointer<neuroglow::StudyRun> Running;
};
