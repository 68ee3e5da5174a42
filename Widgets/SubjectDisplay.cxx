#include "SubjectDisplay.h"

#include <QGuiApplication>
#include <QPainter>
#include <QScreen>
#include <QWindow>

#include <algorithm>

namespace neuroglow
{

SubjectDisplay::SubjectDisplay(QWidget* parent)
  : QWidget(parent, Qt::Window)
{
  this->setObjectName("NeuroGlowSubjectDisplay");
  this->setWindowTitle(tr("NeuroGlow subject display"));
  this->resize(640, 480);
}

SubjectDisplay::~SubjectDisplay()
{
  if (this->Shown)
  {
    this->Shown->hide();
    this->Shown->setParent(nullptr);
  }
}

void SubjectDisplay::SetView(QWidget* view)
{
  if (this->Shown && this->Shown != view)
  {
    this->Shown->hide();
    this->Shown->setParent(nullptr);
  }
  this->Shown = view;
  if (view)
  {
    view->setParent(this);
    this->Place();
    view->setVisible(!this->Blanked);
  }
}

void SubjectDisplay::SetCue(SubjectCue cue)
{
  if (cue != this->Current)
  {
    this->Current = cue;
    this->update();
  }
}

void SubjectDisplay::SetBlank(bool blank)
{
  this->Blanked = blank;
  if (this->Shown)
  {
    this->Shown->setVisible(!blank);
  }
  this->update();
}

void SubjectDisplay::ShowOn(int screen, bool fullScreen)
{
  const auto screens = QGuiApplication::screens();
  QScreen* target = screen >= 0 && screen < screens.size() ? screens[screen] : QGuiApplication::primaryScreen();
  this->show(); // a native window exists from here, so that it can be moved to its screen
  if (target && this->windowHandle())
  {
    this->windowHandle()->setScreen(target);
    this->move(target->geometry().topLeft());
  }
  fullScreen ? this->showFullScreen() : this->showNormal();
  this->raise();
}

int SubjectDisplay::CueWidth() const
{
  return std::max(8, std::min(this->width(), this->height()) / 12);
}

void SubjectDisplay::Place()
{
  if (this->Shown)
  {
    const int w = this->CueWidth();
    this->Shown->setGeometry(this->rect().adjusted(w, w, -w, -w));
  }
}

void SubjectDisplay::resizeEvent(QResizeEvent*)
{
  this->Place();
}

void SubjectDisplay::paintEvent(QPaintEvent*)
{
  QPainter painter(this);
  const QColor cue = this->Current == SubjectCue::Task ? QColor(0, 200, 0)
    : this->Current == SubjectCue::Rest                ? QColor(220, 0, 0)
                                                       : QColor(Qt::black);
  painter.fillRect(this->rect(), cue);
  const int w = this->CueWidth();
  painter.fillRect(this->rect().adjusted(w, w, -w, -w), Qt::black);
}

} // namespace neuroglow
