#include "MotionPlot.h"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace neuroglow
{

MotionPlot::MotionPlot(QWidget* parent)
  : QWidget(parent)
{
  this->setObjectName("MotionPlot");
  this->setMinimumHeight(120);
}

void MotionPlot::SetRows(const QVector<MotionRow>& rows)
{
  this->Rows = rows;
  this->update();
}

void MotionPlot::SetFdThreshold(double mm)
{
  this->FdThresholdMm = mm;
  this->update();
}

int MotionPlot::MarkedCount() const
{
  return static_cast<int>(
    std::count_if(this->Rows.begin(), this->Rows.end(), [](const MotionRow& r) { return r.censored || r.spike; }));
}

double MotionPlot::ParameterRange() const
{
  double range = 0.5; // never zoom in below half a mm / degree: noise would look like motion
  for (const MotionRow& r : this->Rows)
  {
    for (int a = 0; a < 3; ++a)
    {
      range = std::max({ range, std::abs(r.t[a]), std::abs(r.rDeg[a]) });
    }
  }
  return range;
}

void MotionPlot::paintEvent(QPaintEvent*)
{
  QPainter painter(this);
  painter.fillRect(this->rect(), this->palette().base());
  const int n = this->Rows.size();
  const QRectF area = QRectF(this->rect()).adjusted(40, 6, -6, -6);
  const QRectF top(area.left(), area.top(), area.width(), area.height() * 0.65);
  const QRectF bottom(area.left(), top.bottom() + 6, area.width(), area.bottom() - top.bottom() - 6);
  painter.setPen(this->palette().text().color());
  const double range = this->ParameterRange();
  painter.drawText(QRectF(0, top.top(), 38, 14), Qt::AlignRight, QString::number(range, 'g', 2));
  painter.drawText(QRectF(0, top.center().y() - 7, 38, 14), Qt::AlignRight, "mm/°");
  painter.drawText(QRectF(0, bottom.top(), 38, 14), Qt::AlignRight, "FD");
  painter.drawRect(top);
  painter.drawRect(bottom);
  if (n < 2)
  {
    return;
  }
  auto x = [&](int i) { return area.left() + area.width() * i / (n - 1); };
  const QColor colours[6] = { Qt::red, Qt::darkGreen, Qt::blue, Qt::magenta, Qt::darkCyan, Qt::darkYellow };
  for (int p = 0; p < 6; ++p)
  {
    QPainterPath path;
    for (int i = 0; i < n; ++i)
    {
      const double v = p < 3 ? this->Rows[i].t[p] : this->Rows[i].rDeg[p - 3];
      const QPointF point(x(i), top.center().y() - v / range * top.height() / 2);
      i == 0 ? path.moveTo(point) : path.lineTo(point);
    }
    painter.setPen(QPen(colours[p], 1.2));
    painter.drawPath(path);
  }
  double fdMax = std::max(0.5, 1.25 * this->FdThresholdMm);
  for (const MotionRow& r : this->Rows)
  {
    fdMax = std::max(fdMax, r.fdMm);
  }
  if (this->FdThresholdMm > 0.0)
  {
    const double y = bottom.bottom() - this->FdThresholdMm / fdMax * bottom.height();
    painter.setPen(QPen(Qt::red, 1.0, Qt::DashLine));
    painter.drawLine(QPointF(bottom.left(), y), QPointF(bottom.right(), y));
  }
  painter.setPen(QPen(Qt::red, 2.0));
  for (int i = 0; i < n; ++i)
  {
    if (this->Rows[i].censored || this->Rows[i].spike)
    {
      painter.drawLine(QPointF(x(i), bottom.bottom()), QPointF(x(i), bottom.bottom() - 6));
    }
  }
  QPainterPath fd;
  for (int i = 0; i < n; ++i)
  {
    const QPointF point(x(i), bottom.bottom() - this->Rows[i].fdMm / fdMax * bottom.height());
    i == 0 ? fd.moveTo(point) : fd.lineTo(point);
  }
  painter.setPen(QPen(this->palette().text().color(), 1.2));
  painter.drawPath(fd);
}

} // namespace neuroglow
