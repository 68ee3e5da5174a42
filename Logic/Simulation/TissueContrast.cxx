#include "TissueContrast.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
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

// The T1's intensity histogram over its finite voxels: Bins bins of `width` from `lo`.
struct IntensityHistogram
{
  float lo = 0.0f;
  double width = 0.0;
  std::vector<double> counts;

  /// T1 intensity at the centre of (fractional) bin `bin`.
  double Intensity(double bin) const { return this->lo + (bin + 0.5) * this->width; }
};

// The smallest and largest finite voxel values (hi < lo when there are none).
std::pair<float, float> FiniteRange(const Volume& t1)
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
  return { lo, hi };
}

IntensityHistogram HistogramOf(const Volume& t1, float lo, float hi)
{
  IntensityHistogram histogram;
  histogram.lo = lo;
  histogram.width = (hi - lo) / Bins;
  histogram.counts.assign(Bins, 0.0);
  for (float v : t1.Data())
  {
    if (std::isfinite(v))
    {
      histogram.counts[std::min(Bins - 1, static_cast<int>((v - lo) / histogram.width))] += 1.0;
    }
  }
  return histogram;
}

// The last background bin: BackgroundFraction of the bright end, which is the
// BrightPercentile of the non-empty part of the histogram (bin 0 left out).
int BackgroundBin(const std::vector<double>& counts)
{
  double nonEmpty = 0.0;
  for (int b = 1; b < Bins; ++b)
  {
    nonEmpty += counts[b];
  }
  int bright = Bins - 1;
  for (double seen = 0.0; bright > 1; --bright)
  {
    seen += counts[bright];
    if (seen >= (1.0 - BrightPercentile) * nonEmpty)
    {
      break;
    }
  }
  return static_cast<int>(BackgroundFraction * bright);
}

// The quartiles (in bins) of the tissue part of the histogram, above bin `background`.
std::array<double, 3> TissueQuartiles(const std::vector<double>& counts, int background)
{
  double tissue = 0.0;
  for (int b = background + 1; b < Bins; ++b)
  {
    tissue += counts[b];
  }
  std::array<double, 3> quartiles{};
  double seen = 0.0;
  int q = 0;
  for (int b = background + 1; b < Bins && q < 3; ++b)
  {
    seen += counts[b];
    while (q < 3 && seen >= tissue * (q + 1) / 4.0)
    {
      quartiles[q++] = b;
    }
  }
  return quartiles;
}

int NearestCentre(int bin, const std::array<double, 3>& centres)
{
  int nearest = 0;
  for (int k = 1; k < 3; ++k)
  {
    if (std::abs(bin - centres[k]) < std::abs(bin - centres[nearest]))
    {
      nearest = k;
    }
  }
  return nearest;
}

// 1D k-means with three classes on the histogram above bin `background`, from `start`
// (in bins); the centres come back sorted, in bins.
std::array<double, 3> KMeansCentres(
  const std::vector<double>& counts, int background, const std::array<double, 3>& start)
{
  std::array<double, 3> c = start;
  for (int iteration = 0; iteration < 100; ++iteration)
  {
    std::array<double, 3> sum{}, count{};
    for (int b = background + 1; b < Bins; ++b)
    {
      const int nearest = NearestCentre(b, c);
      sum[nearest] += b * counts[b];
      count[nearest] += counts[b];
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
  return c;
}
} // namespace

TissueClasses ClassifyT1(const Volume& t1)
{
  const auto [lo, hi] = FiniteRange(t1);
  TissueClasses classes;
  if (!(hi > lo))
  {
    classes.backgroundThreshold = hi;
    classes.centres = { hi, hi, hi };
    return classes;
  }
  const IntensityHistogram histogram = HistogramOf(t1, lo, hi);
  const int background = BackgroundBin(histogram.counts);
  classes.backgroundThreshold = histogram.Intensity(background);
  const std::array<double, 3> centres =
    KMeansCentres(histogram.counts, background, TissueQuartiles(histogram.counts, background));
  for (int k = 0; k < 3; ++k)
  {
    classes.centres[k] = histogram.Intensity(centres[k]);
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
