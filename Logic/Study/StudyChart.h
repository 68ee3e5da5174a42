#pragma once
// Grouped bar charts with error bars as PNG, drawn into an RGB image without a window (the
// labels through VTK's FreeType text, which needs no OpenGL context): `study score` runs
// headless.

#include "SliceMosaic.h"
#include "StudyStatistics.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct BarSeries
{
  std::string name;             // the legend's entry (a condition)
  std::vector<double> values;   // one per group; NaN: no bar
  std::vector<Interval> ranges; // the error bar per group (empty: none)
};

struct BarChart
{
  std::string title, axisLabel;
  std::vector<std::string> groups; // the x axis (sets)
  std::vector<BarSeries> series;
  double low = 0.0, high = 1.0;  // the y axis
  int width = 900, height = 540; // pixels
};

MosaicImage DrawBarChart(const BarChart& chart);

} // namespace neuroglow
