#pragma once
// The slice mosaic (the session's conventional 2D display: T1 slices, activity in red) drawn
// to fit the widget with its aspect kept, the patient's sides marked (radiological: R on the
// left). A click names the image pixel under it (PixelPicked), so the host can take that
// voxel's time course; SetMarker() draws a cross on the voxel being followed.

#include <QImage>
#include <QPoint>
#include <QWidget>

#include <optional>

namespace neuroglow
{

class SliceMosaicView : public QWidget
{
  Q_OBJECT

public:
  explicit SliceMosaicView(QWidget* parent = nullptr);
  void SetImage(const QImage& image);
  const QImage& Image() const { return this->Mosaic; }
  /// The image pixel to mark (none: no mark).
  void SetMarker(const std::optional<QPoint>& pixel);
  /// The image pixel under a widget position; empty off the image.
  std::optional<QPoint> PixelAt(const QPoint& widgetPosition) const;
  /// Writes the image shown as PNG; false (with nothing written) when it cannot.
  bool Save(const QString& path) const;
  QSize sizeHint() const override { return QSize(320, 260); }

Q_SIGNALS:
  void PixelPicked(QPoint pixel);

protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

private:
  QRectF Target() const; // where the image is drawn, widget coordinates
  QImage Mosaic;
  std::optional<QPoint> Marker;
};

} // namespace neuroglow
