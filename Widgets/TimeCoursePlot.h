#pragma once
// One voxel's signal through the sliding window against the paradigm: task blocks shaded
// green behind the line, the time axis in seconds from the run's start. Qt painting only.

#include <QString>
#include <QVector>
#include <QWidget>

namespace neuroglow
{

/// What the plot shows (the host fills it from the session).
struct TimeCourseView
{
  QVector<double> timeS, value;        // the window's samples, oldest first
  QVector<QPair<double, double>> task; // task blocks (start, end), s, over the same span
  QString caption;                     // which voxel, its map value
};

class TimeCoursePlot : public QWidget
{
  Q_OBJECT

public:
  explicit TimeCoursePlot(QWidget* parent = nullptr);
  void SetCourse(const TimeCourseView& course);
  const TimeCourseView& Course() const { return this->Shown; }
  QSize sizeHint() const override { return QSize(300, 140); }

protected:
  void paintEvent(QPaintEvent* event) override;

private:
  TimeCourseView Shown;
};

} // namespace neuroglow
