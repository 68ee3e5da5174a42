#pragma once
// A small line chart of the motion estimates: three translations (mm) and three rotations
// (degrees) on one axis, FD (mm) below with the censoring threshold as a dashed line, one
// point per processed volume; volumes over the threshold or with a spike are marked with a
// red tick on the FD axis. Qt painting only.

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
  /// FD above this (mm) marks a volume for censoring (0: no line).
  void SetFdThreshold(double mm);
  /// Volumes marked (censored or spike), for tests.
  int MarkedCount() const;
  int RowCount() const { return this->Rows.size(); }
  /// The largest |value| on the parameter axis (mm or degrees), for the axis label.
  double ParameterRange() const;
  QSize sizeHint() const override { return QSize(300, 160); }

protected:
  void paintEvent(QPaintEvent* event) override;

private:
  QVector<MotionRow> Rows;
  double FdThresholdMm = 0.0;
};

} // namespace neuroglow
