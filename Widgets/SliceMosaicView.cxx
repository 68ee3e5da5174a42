#include "SliceMosaicView.h"

#include <QMouseEvent>
#include <QPainter>

#include <cmath>

namespace neuroglow
{

SliceMosaicView::SliceMosaicView(QWidget* parent)
  : QWidget(parent)
{
  this->setObjectName("SliceMosaicView");
  this->setMinimumSize(160, 120);
  this->setCursor(Qt::CrossCursor);
}

void SliceMosaicView::SetImage(const QImage& image)
{
  this->Mosaic = image;
  this->update();
}

void SliceMosaicView::SetMarker(const std::optional<QPoint>& pixel)
{
  this->Marker = pixel;
  this->update();
}

QRectF SliceMosaicView::Target() const
{
  if (this->Mosaic.isNull())
  {
    return {};
  }
  const QRectF area = QRectF(this->rect()).adjusted(0, 14, 0, 0); // a line for the side letters
  const double scale = std::min(area.width() / this->Mosaic.width(), area.height() / this->Mosaic.height());
  const QSizeF size(this->Mosaic.width() * scale, this->Mosaic.height() * scale);
  return QRectF(area.center() - QPointF(size.width() / 2, size.height() / 2), size);
}

std::optional<QPoint> SliceMosaicView::PixelAt(const QPoint& position) const
{
  const QRectF target = this->Target();
  if (target.isEmpty() || !target.contains(position))
  {
    return std::nullopt;
  }
  const int x = static_cast<int>((position.x() - target.left()) / target.width() * this->Mosaic.width());
  const int y = static_cast<int>((position.y() - target.top()) / target.height() * this->Mosaic.height());
  return QPoint(std::min(x, this->Mosaic.width() - 1), std::min(y, this->Mosaic.height() - 1));
}

bool SliceMosaicView::Save(const QString& path) const
{
  return !this->Mosaic.isNull() && this->Mosaic.save(path, "PNG");
}

void SliceMosaicView::paintEvent(QPaintEvent*)
{
  QPainter painter(this);
  painter.fillRect(this->rect(), Qt::black);
  const QRectF target = this->Target();
  if (target.isEmpty())
  {
    painter.setPen(Qt::gray);
    painter.drawText(this->rect(), Qt::AlignCenter, tr("No session"));
    return;
  }
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  painter.drawImage(target, this->Mosaic);
  painter.setPen(Qt::white);
  painter.drawText(QRectF(target.left(), 0, 20, 14), Qt::AlignLeft, "R");
  painter.drawText(QRectF(target.right() - 20, 0, 20, 14), Qt::AlignRight, "L");
  if (this->Marker)
  {
    const double sx = target.width() / this->Mosaic.width(), sy = target.height() / this->Mosaic.height();
    const QPointF centre(target.left() + (this->Marker->x() + 0.5) * sx, target.top() + (this->Marker->y() + 0.5) * sy);
    painter.setPen(QPen(Qt::green, 1.5));
    painter.drawLine(centre - QPointF(6, 0), centre + QPointF(6, 0));
    painter.drawLine(centre - QPointF(0, 6), centre + QPointF(0, 6));
  }
}

void SliceMosaicView::mousePressEvent(QMouseEvent* event)
{
  if (const auto pixel = this->PixelAt(event->pos()); pixel && event->button() == Qt::LeftButton)
  {
    Q_EMIT this->PixelPicked(*pixel);
  }
}

} // namespace neuroglow
