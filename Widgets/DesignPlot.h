#pragma once
// The task design the operator chose, drawn before the run: one row per condition with its
// name and the sign it has in the contrast, each of its events a bar on a time axis in
// seconds from the run's first acquisition (green: weighed +, red: weighed -, grey: not in
// the contrast). Qt painting only: the host reads the design file (Widgets know no file
// format) and hands over plain DesignView data.

#include <QPair>
#include <QRectF>
#include <QString>
#include <QVector>
#include <QWidget>

namespace neuroglow
{

/// One condition as plotted.
struct PlottedCondition
{
  QString name;
  double weight = 1.0;                   // in the contrast (its sign is shown; 0: not in it)
  QVector<QPair<double, double>> events; // (onset, duration), s from the run's first acquisition
};

/// What the plot shows (the host fills it from the design it read).
struct DesignView
{
  QVector<PlottedCondition> conditions; // in the design's order, first on top
  double runS = 0.0;                    // the run's length, s (0: unknown, the axis ends with the last event)
};

class DesignPlot : public QWidget
{
  Q_OBJECT

public:
  /// An event of duration 0 (an impulse) is drawn as lasting this long, s, as TaskDesign models it.
  static constexpr double ImpulseS = 1.0;

  explicit DesignPlot(QWidget* parent = nullptr);
  void SetDesign(const DesignView& design);
  const DesignView& Design() const { return this->Shown; }
  /// The time axis' end, s: the run's length, or the end of the last event when that is later.
  double EndS() const;
  /// Where the rows are drawn, in widget pixels: 0 s at the left edge, EndS() at the right,
  /// one row of equal height per condition from the top; the labels are left of it.
  QRectF PlotArea() const;
  /// A condition's label: its sign in the contrast (+, − or 0) and its name, "+ finger".
  static QString Label(const PlottedCondition& condition);
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

protected:
  void paintEvent(QPaintEvent* event) override;

private:
  void DrawTimeAxis(QPainter& painter, const QRectF& area) const;

  DesignView Shown;
};

} // namespace neuroglow
