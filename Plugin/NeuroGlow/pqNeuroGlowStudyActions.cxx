#include "pqNeuroGlowStudyActions.h"

#include "StudyRun.h"

#include <pqCoreUtilities.h>

#include <QAction>
#include <QMessageBox>
#include <QTimer>

pqNeuroGlowStudyActions::pqNeuroGlowStudyActions(QObject* parent)
  : QActionGroup(parent)
{
  this->setExclusive(false);
  QAction* study = new QAction(tr("User study..."), this);
  study->setObjectName("actionNeuroGlowUserStudy");
  study->setToolTip(tr("Run one participant's part of a user study made by `neuroglow study make`"));
  this->addAction(study);
  QObject::connect(study, &QAction::triggered, this, &pqNeuroGlowStudyActions::RunStudy);
}

pqNeuroGlowStudyActions::~pqNeuroGlowStudyActions()
{
  delete this->Running; // closes the window (the answers given are on disk already)
}

void pqNeuroGlowStudyActions::RunStudy()
{
  QWidget* main = pqCoreUtilities::mainWidget();
  if (this->Running)
  {
    QMessageBox::information(main, tr("User study"), tr("A participant's study window is open already."));
    return;
  }
  neuroglow::StudySetupDialog dialog(this->Last, main);
  if (dialog.exec() != QDialog::Accepted)
  {
    return;
  }
  this->Last = dialog.Setup();
  neuroglow::StudyRunOptions options;
  options.studyFolder = this->Last.studyFolder.toStdString();
  options.participant = this->Last.participant.toStdString();
  options.order = this->Last.order.toStdString();
  options.screen = this->Last.screen;
  options.fullScreen = this->Last.fullScreen;
  try
  {
    auto* run = new neuroglow::StudyRun(options, this);
    this->Running = run;
    QObject::connect(run, &neuroglow::StudyRun::Ended, this, [this, run](bool complete) {
      const QString error = run->Error();
      const QString summary = tr("Participant %1: %2 of %3 answers in %4")
                                .arg(this->Last.participant)
                                .arg(run->AnsweredCount())
                                .arg(run->Order().size())
                                .arg(QString::fromStdString(run->LogPath()));
      if (!error.isEmpty() || !complete)
      {
        const QString text = !error.isEmpty() ? error + "\n\n" + summary
                                              : tr("Stopped before the end. Running the same participant again "
                                                   "continues after the last answer.\n\n") +
            summary;
        QTimer::singleShot(0, this, [text] { // not inside the window's own event
          QMessageBox::information(pqCoreUtilities::mainWidget(), tr("User study"), text);
        });
      }
    });
    QObject::connect(run->Window(), &neuroglow::StudyWindow::Closed, run, &QObject::deleteLater);
    run->Start();
  }
  catch (const std::exception& e)
  {
    QMessageBox::warning(main, tr("User study"), QString::fromStdString(e.what()));
  }
}
