#pragma once
// A small chart drawn as inline SVG for the report (no script, no CSS: SVG Tiny elements only,
// so that a browser and Qt's SVG renderer, which the PDF path rasterises with, draw the same):
// lines over an x axis (volumes, s), horizontal threshold lines, marked points, histogram bars
// and vertical marks. Each line carries its exact values in a data-values attribute, so a
// reader (and a test) can take the numbers back from the picture.

#include <string>
#include <vector>

namespace neuroglow
{

class SvgChart
{
public:
  SvgChart(std::string id, std::string title, std::string xLabel, std::string yLabel);

  void AddLine(
    const std::string& name, const std::string& colour, const std::vector<double>& x, const std::vector<double>& y);
  /// A horizontal line across the plot at `y`, labelled (a threshold).
  void AddLevel(double y, const std::string& colour, const std::string& label);
  /// Marked points (e.g. censored volumes); `kind` becomes the markers' class.
  void AddMarks(
    const std::string& kind, const std::string& colour, const std::vector<double>& x, const std::vector<double>& y);
  /// Bars from edges[b] to edges[b + 1] of height counts[b] (a histogram).
  void AddBars(const std::string& colour, const std::vector<double>& edges, const std::vector<double>& counts);
  /// A vertical line at `x`, labelled (a percentile).
  void AddMark(double x, const std::string& colour, const std::string& label);

  /// The chart as one <svg> element, `width` x `height` pixels.
  std::string Svg(int width = 720, int height = 220) const;

private:
  struct Line
  {
    std::string name, colour;
    std::vector<double> x, y;
  };
  struct Level
  {
    double at;
    std::string colour, label;
    bool vertical;
  };
  struct Marks
  {
    std::string kind, colour;
    std::vector<double> x, y;
  };
  struct Bars
  {
    std::string colour;
    std::vector<double> edges, counts;
  };
  struct Range
  {
    double x0, x1, y0, y1;
  };
  Range DataRange() const;
  std::string Axes(const Range& r, int width, int height) const;

  std::string Id, Title, XLabel, YLabel;
  std::vector<Line> Lines;
  std::vector<Level> Levels;
  std::vector<Marks> MarkSets;
  std::vector<Bars> BarSets;
};

/// `text` with &, <, >, " and ' as entities: safe as HTML/SVG text and attribute values.
std::string EscapeMarkup(const std::string& text);

/// A number as the report prints it (up to `digits` significant digits).
std::string FormatNumber(double value, int digits = 6);

} // namespace neuroglow
