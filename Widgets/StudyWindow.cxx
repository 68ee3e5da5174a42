#include "StudyWindow.h"

#include "ScreenPlacement.h"

#include <QCloseEvent>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QPainter>
#include <QPixmap>
#include <QPushButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <set>

namespace neuroglow
{

/// The two pictures side by side, each in its half scaled to fit with its aspect kept, on
/// black; grey in their place once hidden (so the screen's brightness barely changes).
class StudyPictures : public QWidget
{
public:
  enum class Look
  {
    Black,
    Shown,
    Hidden
  };

  explicit StudyPictures(QWidget* parent)
    : QWidget(parent)
  {
    this->setObjectName("StudyPictures");
    this->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  }
  void Load(const QString& first, const QString& second)
  {
    this->First = QPixmap(first);
    this->Second = QPixmap(second);
  }
  void SetLook(Look look)
  {
    this->Now = look;
    this->update();
  }
  /// Where picture `which` (0 left, 1 right) is drawn, widget pixels.
  QRect Placed(int which) const
  {
    const QPixmap& p = which == 0 ? this->First : this->Second;
    const int gap = std::max(8, this->width() / 40);
    const QRect half(
      which == 0 ? gap : this->width() / 2 + gap / 2, gap, this->width() / 2 - gap - gap / 2, this->height() - 2 * gap);
    if (p.isNull() || half.width() <= 0 || half.height() <= 0)
    {
      return half;
    }
    const QSize fitted = p.size().scaled(half.size(), Qt::KeepAspectRatio);
    return QRect(
      half.topLeft() + QPoint((half.width() - fitted.width()) / 2, (half.height() - fitted.height()) / 2), fitted);
  }

protected:
  void paintEvent(QPaintEvent*) override
  {
    QPainter painter(this);
    painter.fillRect(this->rect(), Qt::black);
    if (this->Now == Look::Black)
    {
      return;
    }
    painter.setRenderHint(QPainter::SmoothPixmapTransform);
    for (int which = 0; which < 2; ++which)
    {
      const QRect r = this->Placed(which);
      if (this->Now == Look::Hidden)
      {
        painter.fillRect(r, QColor(128, 128, 128));
      }
      else
      {
        painter.drawPixmap(r, which == 0 ? this->First : this->Second);
      }
    }
  }

private:
  QPixmap First, Second;
  Look Now = Look::Black;
};

StudyWindow::StudyWindow(QVector<StudyWindowTrial> trials, int firstTrial, StudyTiming timing, QWidget* parent)
  : QWidget(parent, Qt::Window)
  , Trials(std::move(trials))
  , Next(std::clamp(firstTrial, 0, static_cast<int>(this->Trials.size())))
  , Timing(timing)
{
  this->setObjectName("NeuroGlowStudyWindow");
  this->setWindowTitle(tr("NeuroGlow user study"));
  this->setFocusPolicy(Qt::StrongFocus);
  this->setAutoFillBackground(true);
  QPalette palette = this->palette();
  palette.setColor(QPalette::Window, Qt::black);
  palette.setColor(QPalette::WindowText, Qt::white);
  this->setPalette(palette);
  this->resize(1024, 640);

  this->Message = new QLabel(this);
  this->Message->setObjectName("StudyMessage");
  this->Message->setAlignment(Qt::AlignCenter);
  this->Message->setWordWrap(true);
  QFont big = this->font();
  big.setPointSizeF(big.pointSizeF() * 2.0);
  this->Message->setFont(big);
  this->Pictures = new StudyPictures(this);
  this->Legend = new QLabel(KeyLegend(), this);
  this->Legend->setObjectName("StudyKeys");
  this->Legend->setAlignment(Qt::AlignCenter);
  this->ButtonRow = new QWidget(this);
  this->ButtonRow->setObjectName("StudyButtonRow");
  auto* buttons = new QHBoxLayout(this->ButtonRow);
  buttons->addStretch();
  for (QPushButton* b : { this->AddButton(tr("Same (S, 1)"), "StudySame", StudyReply::Same),
         this->AddButton(tr("Different (D, 2)"), "StudyDifferent", StudyReply::Different),
         this->AddButton(tr("Don't know (K, 3)"), "StudyDontKnow", StudyReply::DontKnow) })
  {
    buttons->addWidget(b);
  }
  buttons->addStretch();
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(this->Message, 1);
  layout->addWidget(this->Pictures, 1);
  layout->addWidget(this->Legend);
  layout->addWidget(this->ButtonRow);

  this->StageTimer.setSingleShot(true);
  this->StageTimer.setTimerType(Qt::PreciseTimer); // the presentation time is part of the method
  QObject::connect(&this->StageTimer, &QTimer::timeout, this, [this] {
    if (this->Now == Stage::Blank)
    {
      this->ShowPair();
    }
    else if (this->Now == Stage::Pair)
    {
      this->Enter(Stage::Hidden);
    }
  });
  this->Enter(Stage::NotStarted);
}

StudyWindow::~StudyWindow() = default;

QPushButton* StudyWindow::AddButton(const QString& text, const QString& name, StudyReply reply)
{
  auto* button = new QPushButton(text, this->ButtonRow);
  button->setObjectName(name);
  button->setFocusPolicy(Qt::NoFocus); // Space and the answer keys always reach the window
  button->setMinimumSize(180, 48);
  QObject::connect(button, &QPushButton::clicked, this, [this, reply] { this->Reply(reply); });
  this->Buttons.push_back(button);
  return button;
}

QString StudyWindow::KeyLegend()
{
  return tr("Same: S or 1     Different: D or 2     Don't know: K or 3     (Esc: quit)");
}

QString StudyWindow::ScreenText() const
{
  return this->Message->isHidden() ? QString() : this->Message->text();
}

int StudyWindow::PartCount() const
{
  std::set<int> parts;
  for (const StudyWindowTrial& t : this->Trials)
  {
    parts.insert(t.part);
  }
  return static_cast<int>(parts.size());
}

void StudyWindow::Start()
{
  if (this->Now == Stage::NotStarted)
  {
    this->Next < this->Trials.size() ? this->ShowInstructions() : this->Finish(true);
  }
}

void StudyWindow::ShowOn(int screen, bool fullScreen)
{
  ShowOnScreen(this, screen, fullScreen);
  this->activateWindow();
  this->setFocus();
}

// One stage's screen: the message alone, or the pictures with the keys and buttons.
void StudyWindow::Enter(Stage stage)
{
  this->Now = stage;
  const bool message =
    stage == Stage::NotStarted || stage == Stage::Instructions || stage == Stage::ConfirmQuit || stage == Stage::Done;
  this->Message->setVisible(message);
  if (!message)
  {
    this->Message->clear(); // nothing is said while pairs run, and no feedback after an answer
  }
  this->Pictures->setVisible(!message);
  this->Legend->setVisible(!message);
  this->ButtonRow->setVisible(!message);
  const bool answering = stage == Stage::Pair || stage == Stage::Hidden;
  for (QPushButton* b : this->Buttons)
  {
    b->setEnabled(answering);
  }
  this->Pictures->SetLook(stage == Stage::Pair ? StudyPictures::Look::Shown
      : stage == Stage::Hidden                 ? StudyPictures::Look::Hidden
                                               : StudyPictures::Look::Black);
}

void StudyWindow::ShowInstructions()
{
  const int part = this->Trials[this->Next].part;
  const bool resumed = this->Next > 0 && this->Trials[this->Next - 1].part == part;
  this->PartStarted = false;
  QString text = tr("Part %1 of %2").arg(part + 1).arg(this->PartCount());
  if (resumed)
  {
    text += tr(" (continued)");
  }
  text += tr("\n\nYou will see two pictures of activity side by side, for %1 s each time. "
             "Are the two patterns the same or different? If you cannot tell, answer Don't know.\n\n")
            .arg(this->Timing.presentationS, 0, 'g', 3);
  text += tr("Same: S or 1\nDifferent: D or 2\nDon't know: K or 3\n\nPress Space to begin");
  this->Message->setText(text);
  this->Enter(Stage::Instructions);
}

void StudyWindow::ShowBlank()
{
  if (!this->PartStarted)
  {
    this->PartClock.start(); // onsets are from the part's start (or its resumption)
    this->PartStarted = true;
  }
  const StudyWindowTrial& t = this->Trials[this->Next];
  this->Pictures->Load(t.firstImage, t.secondImage); // decoded now, so the onset is not late
  this->Enter(Stage::Blank);
  this->StageTimer.start(static_cast<int>(std::lround(this->Timing.blankS * 1000.0)));
}

void StudyWindow::ShowPair()
{
  this->Enter(Stage::Pair);
  this->repaint(); // on screen before the clock starts
  this->OnsetS = this->PartClock.nsecsElapsed() * 1e-9;
  this->PairClock.start();
  this->StageTimer.start(static_cast<int>(std::lround(this->Timing.presentationS * 1000.0)));
}

void StudyWindow::Reply(StudyReply reply)
{
  if (this->Now != Stage::Pair && this->Now != Stage::Hidden)
  {
    return;
  }
  const double responseTimeS = this->PairClock.nsecsElapsed() * 1e-9;
  this->StageTimer.stop();
  const int trial = this->Next++;
  this->Enter(Stage::Blank); // no second answer to this pair
  QPointer<StudyWindow> alive(this);
  Q_EMIT this->Answered(trial, reply, responseTimeS, this->OnsetS); // recorded before the next pair
  if (!alive || this->Over)
  {
    return;
  }
  if (this->Next >= this->Trials.size())
  {
    this->Finish(true);
  }
  else if (this->Trials[this->Next].part != this->Trials[trial].part)
  {
    this->ShowInstructions();
  }
  else
  {
    this->ShowBlank();
  }
}

void StudyWindow::AskToQuit()
{
  this->StageTimer.stop();
  this->BeforeQuestion = this->Now;
  this->Message->setText(tr("Quit the study?\n\nYour answers so far are kept.\n\nY: quit     N: go on"));
  this->Enter(Stage::ConfirmQuit);
}

// Back from the quit question: the instructions again, or the interrupted pair from its start.
void StudyWindow::GoOn()
{
  if (this->BeforeQuestion == Stage::Instructions || this->BeforeQuestion == Stage::NotStarted)
  {
    this->ShowInstructions();
  }
  else
  {
    this->ShowBlank();
  }
}

void StudyWindow::Finish(bool complete)
{
  this->StageTimer.stop();
  this->Message->setText(complete ? tr("Thank you: this is the end of the study.") : tr("The study was stopped."));
  this->Enter(Stage::Done);
  if (!this->Over)
  {
    this->Over = true;
    Q_EMIT this->Ended(complete);
  }
}

void StudyWindow::keyPressEvent(QKeyEvent* event)
{
  if (event->isAutoRepeat())
  {
    return; // a held key is one answer
  }
  const int key = event->key();
  switch (this->Now)
  {
    case Stage::Instructions:
      if (key == Qt::Key_Space)
      {
        this->ShowBlank();
      }
      else if (key == Qt::Key_Escape)
      {
        this->AskToQuit();
      }
      return;
    case Stage::ConfirmQuit:
      if (key == Qt::Key_Y)
      {
        this->close(); // closeEvent ends the study
      }
      else if (key == Qt::Key_N || key == Qt::Key_Escape)
      {
        this->GoOn();
      }
      return;
    case Stage::Done:
      if (key == Qt::Key_Space || key == Qt::Key_Escape || key == Qt::Key_Return || key == Qt::Key_Enter)
      {
        this->close();
      }
      return;
    case Stage::NotStarted: return;
    default: break;
  }
  if (key == Qt::Key_Escape)
  {
    this->AskToQuit();
  }
  else if (key == Qt::Key_S || key == Qt::Key_1)
  {
    this->Reply(StudyReply::Same);
  }
  else if (key == Qt::Key_D || key == Qt::Key_2)
  {
    this->Reply(StudyReply::Different);
  }
  else if (key == Qt::Key_K || key == Qt::Key_3)
  {
    this->Reply(StudyReply::DontKnow);
  }
}

void StudyWindow::closeEvent(QCloseEvent* event)
{
  if (this->Now != Stage::Done)
  {
    this->Finish(false); // closed mid-study (Y to the question, the window manager): a quit
  }
  event->accept();
  Q_EMIT this->Closed();
}

} // namespace neuroglow
