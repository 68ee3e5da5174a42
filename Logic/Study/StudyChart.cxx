#include "StudyChart.h"

#include <vtkFreeTypeTools.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkStdString.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace neuroglow
{
namespace
{
using Colour = std::array<std::uint8_t, 3>;
// Colour-blind-safe (Okabe and Ito), one per condition.
const Colour Palette[] = { { 0, 114, 178 }, { 230, 159, 0 }, { 0, 158, 115 }, { 204, 121, 167 }, { 86, 180, 233 },
  { 213, 94, 0 }, { 240, 228, 66 } };

void Fill(MosaicImage& image, int x0, int y0, int x1, int y1, const Colour& colour)
{
  for (int y = std::max(0, std::min(y0, y1)); y <= std::min(image.height - 1, std::max(y0, y1)); ++y)
  {
    for (int x = std::max(0, std::min(x0, x1)); x <= std::min(image.width - 1, std::max(x0, x1)); ++x)
    {
      std::copy(colour.begin(), colour.end(), image.rgb.begin() + 3 * (static_cast<std::size_t>(y) * image.width + x));
    }
  }
}

// Text with its top-left corner, or its top centre when `centred`, at (x, y).
void Text(MosaicImage& image, const std::string& text, int x, int y, int size, bool centred = false)
{
  vtkNew<vtkTextProperty> property;
  property->SetFontSize(size);
  property->SetColor(0.1, 0.1, 0.1);
  property->SetJustificationToLeft();
  property->SetVerticalJustificationToBottom();
  vtkFreeTypeTools* freeType = vtkFreeTypeTools::GetInstance();
  freeType->ScaleToPowerTwoOff();
  vtkNew<vtkImageData> rendered;
  int dims[2] = { 0, 0 };
  if (text.empty() || !freeType->RenderString(property, vtkStdString(text), 72, rendered, dims))
  {
    return;
  }
  const int* extent = rendered->GetExtent();
  const int w = extent[1] - extent[0] + 1, h = extent[3] - extent[2] + 1;
  const int left = centred ? x - w / 2 : x;
  for (int ry = 0; ry < h; ++ry)
  {
    for (int rx = 0; rx < w; ++rx)
    {
      const auto* p = static_cast<const unsigned char*>(rendered->GetScalarPointer(extent[0] + rx, extent[2] + ry, 0));
      const int tx = left + rx, ty = y + (h - 1 - ry); // VTK's rows run from the bottom
      if (tx < 0 || ty < 0 || tx >= image.width || ty >= image.height || p[3] == 0)
      {
        continue;
      }
      const double alpha = p[3] / 255.0;
      std::uint8_t* q = image.rgb.data() + 3 * (static_cast<std::size_t>(ty) * image.width + tx);
      for (int c = 0; c < 3; ++c)
      {
        q[c] = static_cast<std::uint8_t>(std::lround((1.0 - alpha) * q[c] + alpha * p[c]));
      }
    }
  }
}

std::string Number(double value)
{
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", value);
  return text;
}

struct Plot
{
  int left, right, top, bottom;
  double low, high;
  int Y(double v) const
  {
    const double f = (std::clamp(v, low, high) - low) / (high - low);
    return static_cast<int>(std::lround(bottom - f * (bottom - top)));
  }
};

void Axes(MosaicImage& image, const BarChart& chart, const Plot& plot)
{
  const Colour grid{ 220, 220, 220 }, axis{ 60, 60, 60 };
  const double range = chart.high - chart.low; // ticks at whole numbers when the range is some
  const int ticks = range >= 2.0 && range <= 10.0 && range == std::floor(range) ? static_cast<int>(range) : 5;
  for (int tick = 0; tick <= ticks; ++tick)
  {
    const double v = chart.low + range * tick / ticks;
    Fill(image, plot.left, plot.Y(v), plot.right, plot.Y(v), grid);
    Text(image, Number(v), 10, plot.Y(v) - 8, 14);
  }
  Fill(image, plot.left, plot.top, plot.left + 1, plot.bottom, axis);
  Fill(image, plot.left, plot.bottom, plot.right, plot.bottom + 1, axis);
  Text(image, chart.title, image.width / 2, 8, 20, true);
  Text(image, chart.axisLabel, 10, plot.top - 26, 14);
}

void Legend(MosaicImage& image, const BarChart& chart, const Plot& plot)
{
  for (std::size_t s = 0; s < chart.series.size(); ++s)
  {
    const int y = plot.top + 24 * static_cast<int>(s);
    Fill(image, plot.right + 16, y, plot.right + 32, y + 14, Palette[s % 7]);
    Text(image, chart.series[s].name, plot.right + 40, y - 2, 14);
  }
}
} // namespace

MosaicImage DrawBarChart(const BarChart& chart)
{
  MosaicImage image;
  image.width = chart.width;
  image.height = chart.height;
  image.rgb.assign(3 * static_cast<std::size_t>(image.width) * image.height, 255);
  const Plot plot{ 70, chart.width - 200, 60, chart.height - 50, chart.low, chart.high };
  Axes(image, chart, plot);
  const int groups = std::max<int>(1, static_cast<int>(chart.groups.size()));
  const int series = std::max<int>(1, static_cast<int>(chart.series.size()));
  const double groupWidth = static_cast<double>(plot.right - plot.left) / groups;
  const double barWidth = 0.8 * groupWidth / series;
  for (int g = 0; g < groups && g < static_cast<int>(chart.groups.size()); ++g)
  {
    const double start = plot.left + g * groupWidth + 0.1 * groupWidth;
    Text(image, chart.groups[static_cast<std::size_t>(g)], static_cast<int>(start + 0.4 * groupWidth), plot.bottom + 10,
      16, true);
    for (int s = 0; s < static_cast<int>(chart.series.size()); ++s)
    {
      const BarSeries& b = chart.series[static_cast<std::size_t>(s)];
      const double v = static_cast<std::size_t>(g) < b.values.size() ? b.values[static_cast<std::size_t>(g)] : NAN;
      if (!std::isfinite(v))
      {
        continue;
      }
      const int x0 = static_cast<int>(start + s * barWidth + 2), x1 = static_cast<int>(start + (s + 1) * barWidth - 2);
      Fill(image, x0, plot.Y(v), x1, plot.Y(0.0), Palette[s % 7]); // from zero, up or down
      if (static_cast<std::size_t>(g) < b.ranges.size())
      {
        const Interval r = b.ranges[static_cast<std::size_t>(g)];
        const int xc = (x0 + x1) / 2;
        const Colour black{ 0, 0, 0 };
        Fill(image, xc, plot.Y(r.low), xc + 1, plot.Y(r.high), black);
        Fill(image, xc - 6, plot.Y(r.low), xc + 6, plot.Y(r.low), black);
        Fill(image, xc - 6, plot.Y(r.high), xc + 6, plot.Y(r.high), black);
      }
    }
  }
  Legend(image, chart, plot);
  return image;
}

} // namespace neuroglow
