#include "TissueContrast.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace neuroglow
{
namespace
{
constexpr int Bins = 256;

// Air and bone lie below this fraction of the bright end of the tissue histogram. Otsu's
// threshold would be the textbook choice, but it lumps the small, dark CSF class in with
// the background, and CSF is what EPI shows brightest.
constexpr double BackgroundFraction = 0.08;
constexpr double BrightPercentile = 0.995;
} // namespace

TissueClasses ClassifyT1(const Volume& t1)
{
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (float v : t1.Data())
  {
    if (std::isfinite(v))
    {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  TissueClasses classes;
  if (!(hi > lo))
  {
    classes.backgroundThreshold = hi;
    classes.centres = { hi, hi, hi };
    return classes;
  }
  const double width = (hi - lo) / Bins;
  std::vector<double> histogram(Bins, 0.0);
  for (float v : t1.Data())
  {
    if (std::isfinite(v))
    {
      histogram[std::min(Bins - 1, static_cast<int>((v - lo) / width))] += 1.0;
    }
  }
  // Background threshold from the bright end of the non-empty part of the histogram.
  double nonEmpty = 0.0;
  for (int b = 1; b < Bins; ++b)
  {
    nonEmpty += histogram[b];
  }
  int bright = Bins - 1;
  for (double seen = 0.0; bright > 1; --bright)
  {
    seen += histogram[bright];
    if (seen >= (1.0 - BrightPercentile) * nonEmpty)
    {
      break;
    }
  }
  const int threshold = static_cast<int>(BackgroundFraction * bright);
  classes.backgroundThreshold = lo + (threshold + 0.5) * width;

  // 1D k-means with three classes on the tissue part of the histogram; start at quartiles.
  std::array<double, 3> c{};
  double tissue = 0.0;
  for (int b = threshold + 1; b < Bins; ++b)
  {
    tissue += histogram[b];
  }
  double seen = 0.0;
  int q = 0;
  for (int b = threshold + 1; b < Bins && q < 3; ++b)
  {
    seen += histogram[b];
    while (q < 3 && seen >= tissue * (q + 1) / 4.0)
    {
      c[q++] = b;
    }
  }
  for (int iteration = 0; iteration < 100; ++iteration)
  {
    std::array<double, 3> sum{}, count{};
    for (int b = threshold + 1; b < Bins; ++b)
    {
      int nearest = 0;
      for (int k = 1; k < 3; ++k)
      {
        if (std::abs(b - c[k]) < std::abs(b - c[nearest]))
        {
          nearest = k;
        }
      }
      sum[nearest] += b * histogram[b];
      count[nearest] += histogram[b];
    }
    std::array<double, 3> next = c;
    for (int k = 0; k < 3; ++k)
    {
      if (count[k] > 0.0)
      {
        next[k] = sum[k] / count[k];
      }
    }
    std::sort(next.begin(), next.end());
    if (next == c)
    {
      break;
    }
    c = next;
  }
  for (int k = 0; k < 3; ++k)
  {
    classes.centres[k] = lo + (c[k] + 0.5) * width;
  }
  return classes;
}

Volume EpiContrastFromT1(const Volume& t1, const TissueClasses& classes)
{
  // Control points (T1 intensity -> EPI contrast). Above white matter (fat, vessels on a
  // T1) the EPI is dark again: fat is suppressed in EPI.
  const double bg = classes.backgroundThreshold;
  const auto& c = classes.centres;
  const double top = c[2] + 2.0 * (c[2] - c[1]);
  const std::array<double, 6> x{ bg, c[0], c[1], c[2], top, top + 1.0 };
  const std::array<double, 6> y{ 0.0, 1.0, 0.75, 0.55, 0.25, 0.25 };
  Volume epi(t1.GetGeometry(), 1);
  const auto& in = t1.Data();
  auto& out = epi.Data();
  for (std::size_t i = 0; i < in.size(); ++i)
  {
    const double v = in[i];
    if (!(v > bg))
    {
      out[i] = 0.0f;
      continue;
    }
    std::size_t s = 1;
    while (s < x.size() - 1 && v > x[s])
    {
      ++s;
    }
    const double span = x[s] - x[s - 1];
    const double f = span > 0.0 ? std::clamp((v - x[s - 1]) / span, 0.0, 1.0) : 1.0;
    out[i] = static_cast<float>(y[s - 1] + f * (y[s] - y[s - 1]));
  }
  return epi;
}

} // namespace neuroglow
