#include "DesignPlot.h"

#include <QFontMetrics>
#include <QPainter>

#include <algorithm>

namespace neuroglow
{
namespace
{
constexpr int RowHeightPx = 18;   // per condition (the plot grows with the design)
constexpr int AxisHeightPx = 16;  // the time labels under the rows
constexpr int TickSpacingPx = 50; // labelled ticks at least this far apart

QColor BarColour(double weight)
{
  return weight > 0.0 ? QColor(0, 160, 0) : weight < 0.0 ? QColor(210, 0, 0) : QColor(150, 150, 150);
}

// The smallest round step (s) that keeps labelled ticks TickSpacingPx apart.
double TickStepS(double endS, double widthPx)
{
  for (double step : { 1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1200.0, 1800.0 })
  {
    if (step / endS * widthPx >= TickSpacingPx)
    {
      return step;
    }
  }
  return 3600.0;
}
} // namespace

DesignPlot::DesignPlot(QWidget* parent)
  : QWidget(parent)
{
  this->setObjectName("DesignPlot");
  this->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
}

void DesignPlot::SetDesign(const DesignView& design)
{
  this->Shown = design;
  this->updateGeometry(); // its height follows the number of conditions
  this->update();
}

double DesignPlot::EndS() const
{
  double end = this->Shown.runS;
  for (const PlottedCondition& c : this->Shown.conditions)
  {
    for (const auto& [onset, duration] : c.events)
    {
      end = std::max(end, onset + std::max(duration, ImpulseS));
    }
  }
  return end > 0.0 ? end : 1.0;
}

QString DesignPlot::Label(const PlottedCondition& condition)
{
  const QString sign = condition.weight > 0.0 ? "+" : condition.weight < 0.0 ? QString(QChar(0x2212)) : "0";
  return sign + " " + condition.name;
}

QRectF DesignPlot::PlotArea() const
{
  // The label column is as wide as the longest label, up to a third of the plot.
  const QFontMetrics metrics(this->font());
  int labels = 0;
  for (const PlottedCondition& c : this->Shown.conditions)
  {
    labels = std::max(labels, metrics.horizontalAdvance(Label(c)));
  }
  const int left = std::min(labels + 10, this->width() / 3);
  return QRectF(this->rect()).adjusted(left, 4, -8, -AxisHeightPx);
}

QSize DesignPlot::sizeHint() const
{
  const int rows = std::max(1, static_cast<int>(this->Shown.conditions.size()));
  return QSize(300, 4 + rows * RowHeightPx + AxisHeightPx);
}

QSize DesignPlot::minimumSizeHint() const
{
  return QSize(120, this->sizeHint().height());
}

void DesignPlot::paintEvent(QPaintEvent*)
{
  QPainter painter(this);
  painter.fillRect(this->rect(), this->palette().base());
  const QRectF area = this->PlotArea();
  const auto& conditions = this->Shown.conditions;
  painter.setPen(this->palette().text().color());
  if (conditions.isEmpty())
  {
    painter.drawText(this->rect(), Qt::AlignCenter, tr("No task design"));
    return;
  }
  const double endS = this->EndS(), rowHeight = area.height() / conditions.size();
  auto x = [&](double s) { return area.left() + area.width() * std::clamp(s, 0.0, endS) / endS; };
  for (int n = 0; n < conditions.size(); ++n)
  {
    const PlottedCondition& c = conditions[n];
    const QRectF row(area.left(), area.top() + n * rowHeight, area.width(), rowHeight);
    painter.setPen(this->palette().text().color());
    painter.drawText(QRectF(0, row.top(), area.left() - 6, rowHeight), Qt::AlignRight | Qt::AlignVCenter, Label(c));
    for (const auto& [onset, duration] : c.events)
    {
      const double a = x(onset), b = x(onset + std::max(duration, ImpulseS));
      if (onset < endS && onset + std::max(duration, ImpulseS) > 0.0)
      {
        painter.fillRect(QRectF(a, row.top() + 2, std::max(b - a, 1.0), rowHeight - 4), BarColour(c.weight));
      }
    }
    if (n > 0) // between the rows
    {
      painter.setPen(this->palette().mid().color());
      painter.drawLine(QPointF(area.left(), row.top()), QPointF(area.right(), row.top()));
    }
  }
  painter.setPen(this->palette().text().color());
  painter.drawRect(area);
  this->DrawTimeAxis(painter, area);
}

void DesignPlot::DrawTimeAxis(QPainter& painter, const QRectF& area) const
{
  // Ticks under the rows (none through them: a gap stays the background), labelled in s.
  const double endS = this->EndS(), step = TickStepS(endS, area.width());
  for (double s = 0.0; s <= endS + 1e-9; s += step)
  {
    const double x = area.left() + area.width() * s / endS;
    painter.drawLine(QPointF(x, area.bottom()), QPointF(x, area.bottom() + 3));
    const QString text = s == 0.0 ? QString("0 s") : QString::number(s, 'g', 6);
    const Qt::Alignment align = x + 30 > this->width() ? Qt::AlignRight : Qt::AlignHCenter;
    const QRectF box = align == Qt::AlignRight ? QRectF(x - 60, area.bottom() + 2, 60, AxisHeightPx - 2)
                                               : QRectF(x - 30, area.bottom() + 2, 60, AxisHeightPx - 2);
    painter.drawText(box, align | Qt::AlignTop, text);
  }
}

} // namespace neuroglow
