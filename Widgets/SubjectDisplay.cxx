#include "SubjectDisplay.h"

#include "ScreenPlacement.h"

#include <QPainter>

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

void SubjectDisplay::SetFeedback(const std::optional<FeedbackBar>& bar)
{
  const bool layoutChanges = bar.has_value() != this->Bar.has_value();
  this->Bar = bar;
  if (layoutChanges)
  {
    this->Place();
  }
  this->update();
}

double SubjectDisplay::FillFraction(const FeedbackBar& bar)
{
  if (!(bar.high > bar.low))
  {
    return 0.0;
  }
  return std::clamp((bar.value - bar.low) / (bar.high - bar.low), 0.0, 1.0);
}

QRect SubjectDisplay::ThermometerRect() const
{
  if (!this->Bar)
  {
    return {};
  }
  // A column at the right of the area inside the cue border, a tenth of its width.
  const int w = this->CueWidth();
  const QRect inside = this->rect().adjusted(w, w, -w, -w);
  const int column = std::max(24, inside.width() / 10);
  const int margin = std::max(4, column / 4);
  return QRect(
    inside.right() - column + 1 + margin, inside.top() + margin, column - 2 * margin, inside.height() - 2 * margin);
}

void SubjectDisplay::ShowOn(int screen, bool fullScreen)
{
  ShowOnScreen(this, screen, fullScreen);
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
    QRect area = this->rect().adjusted(w, w, -w, -w);
    if (this->Bar)
    {
      area.setRight(area.right() - std::max(24, area.width() / 10));
    }
    this->Shown->setGeometry(area);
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
  if (!this->Bar || this->Blanked)
  {
    return;
  }
  const QRect bar = this->ThermometerRect();
  painter.fillRect(bar, QColor(40, 40, 40));
  const int filled = static_cast<int>(FillFraction(*this->Bar) * bar.height() + 0.5);
  painter.fillRect(QRect(bar.left(), bar.bottom() + 1 - filled, bar.width(), filled),
    this->Bar->held ? QColor(128, 128, 128) : QColor(255, 160, 0));
  FeedbackBar atTarget = *this->Bar;
  atTarget.value = atTarget.target;
  const int targetY = bar.bottom() + 1 - static_cast<int>(FillFraction(atTarget) * bar.height() + 0.5);
  painter.fillRect(QRect(bar.left() - bar.width() / 4, targetY - 1, bar.width() + bar.width() / 2, 3), Qt::white);
}

} // namespace neuroglow
