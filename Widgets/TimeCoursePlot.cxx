#include "TimeCoursePlot.h"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>

namespace neuroglow
{

TimeCoursePlot::TimeCoursePlot(QWidget* parent)
  : QWidget(parent)
{
  this->setObjectName("TimeCoursePlot");
  this->setMinimumHeight(110);
}

void TimeCoursePlot::SetCourse(const TimeCourseView& course)
{
  this->Shown = course;
  this->update();
}

void TimeCoursePlot::paintEvent(QPaintEvent*)
{
  QPainter painter(this);
  painter.fillRect(this->rect(), this->palette().base());
  const QRectF area = QRectF(this->rect()).adjusted(6, 18, -6, -16);
  painter.setPen(this->palette().text().color());
  painter.drawText(QRectF(6, 0, this->width() - 12, 16), Qt::AlignLeft, this->Shown.caption);
  painter.drawRect(area);
  const auto& t = this->Shown.timeS;
  const auto& v = this->Shown.value;
  if (t.size() < 2 || v.size() != t.size())
  {
    painter.drawText(area, Qt::AlignCenter, tr("No time course yet"));
    return;
  }
  const double t0 = t.front(), t1 = std::max(t.back(), t0 + 1e-6);
  auto x = [&](double s) { return area.left() + area.width() * (s - t0) / (t1 - t0); };
  for (const auto& [start, end] : this->Shown.task)
  {
    const double a = std::max(start, t0), b = std::min(end, t1);
    if (b > a)
    {
      painter.fillRect(QRectF(x(a), area.top(), x(b) - x(a), area.height()), QColor(0, 160, 0, 60));
    }
  }
  const auto [low, high] = std::minmax_element(v.begin(), v.end());
  const double span = std::max(*high - *low, 1e-6);
  QPainterPath path;
  for (int n = 0; n < t.size(); ++n)
  {
    const QPointF p(x(t[n]), area.bottom() - (v[n] - *low) / span * area.height());
    n == 0 ? path.moveTo(p) : path.lineTo(p);
  }
  painter.setPen(QPen(Qt::red, 1.5));
  painter.drawPath(path);
  painter.setPen(this->palette().text().color());
  painter.drawText(QRectF(area.left(), area.bottom() + 1, 80, 14), Qt::AlignLeft, QString("%1 s").arg(t0, 0, 'f', 0));
  painter.drawText(
    QRectF(area.right() - 80, area.bottom() + 1, 80, 14), Qt::AlignRight, QString("%1 s").arg(t1, 0, 'f', 0));
}

} // namespace neuroglow
