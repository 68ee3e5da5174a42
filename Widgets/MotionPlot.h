#pragma once
// A small line chart of the motion estimates: three translations (mm) and three rotations
// (degrees) on one axis, FD (mm) below, one point per processed volume. Qt painting only.

#include "SessionPanel.h"

#include <QWidget>

namespace neuroglow
{

class MotionPlot : public QWidget
{
  Q_OBJECT

public:
  explicit MotionPlot(QWidget* parent = nullptr);
  void SetRows(const QVector<MotionRow>& rows);
  int RowCount() const { return this->Rows.size(); }
  /// The largest |value| on the parameter axis (mm or degrees), for the axis label.
  double ParameterRange() const;
  QSize sizeHint() const override { return QSize(300, 160); }

protected:
  void paintEvent(QPaintEvent* event) override;

private:
  QVector<MotionRow> Rows;
};

} // namespace neuroglow
