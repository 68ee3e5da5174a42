#include "StudyStatistics.h"

#include "Significance.h"

#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace neuroglow
{
namespace
{
constexpr double Z95 = 1.959963984540054;

double NormalDensity(double x)
{
  return std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.14159265358979323846);
}

// Mid-ranks (1-based) of |d|, ties sharing their average rank.
std::vector<double> AbsoluteRanks(const std::vector<double>& d)
{
  std::vector<std::size_t> order(d.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(
    order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::fabs(d[a]) < std::fabs(d[b]); });
  std::vector<double> ranks(d.size());
  for (std::size_t start = 0; start < order.size();)
  {
    std::size_t end = start + 1;
    while (end < order.size() && std::fabs(d[order[end]]) == std::fabs(d[order[start]]))
    {
      ++end;
    }
    for (std::size_t n = start; n < end; ++n)
    {
      ranks[order[n]] = 0.5 * static_cast<double>(start + 1 + end);
    }
    start = end;
  }
  return ranks;
}

// Exact: the distribution of W+ over the 2^n equally likely signs, counted on doubled ranks
// (integers, since mid-ranks are halves) by dynamic programming.
double WilcoxonExactP(const std::vector<double>& ranks, double wPlus)
{
  std::vector<long> doubled;
  long total = 0;
  for (double r : ranks)
  {
    doubled.push_back(std::lround(2.0 * r));
    total += doubled.back();
  }
  std::vector<double> ways(static_cast<std::size_t>(total) + 1, 0.0);
  ways[0] = 1.0;
  for (long r : doubled)
  {
    for (long s = total; s >= r; --s)
    {
      ways[static_cast<std::size_t>(s)] += ways[static_cast<std::size_t>(s - r)];
    }
  }
  const double all = std::pow(2.0, static_cast<double>(ranks.size()));
  const long w = std::lround(2.0 * wPlus);
  double below = 0.0, above = 0.0;
  for (long s = 0; s <= total; ++s)
  {
    below += s <= w ? ways[static_cast<std::size_t>(s)] : 0.0;
    above += s >= w ? ways[static_cast<std::size_t>(s)] : 0.0;
  }
  return std::min(1.0, 2.0 * std::min(below, above) / all);
}
} // namespace

double NormalCdf(double x)
{
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

double NormalQuantile(double p)
{
  if (!(p > 0.0 && p < 1.0))
  {
    return p == 0.0 ? -std::numeric_limits<double>::infinity()
                    : (p == 1.0 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN());
  }
  return boost::math::quantile(boost::math::normal(), p);
}

Interval WilsonInterval(int successes, int n, double z)
{
  if (n <= 0)
  {
    return { 0.0, 1.0 };
  }
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  return { std::max(0.0, centre - half), std::min(1.0, centre + half) };
}

DPrime ComputeDPrime(int hits, int signalTrials, int falseAlarms, int noiseTrials)
{
  DPrime d;
  d.hitRate = (hits + 0.5) / (signalTrials + 1.0);
  d.falseAlarmRate = (falseAlarms + 0.5) / (noiseTrials + 1.0);
  const double zh = NormalQuantile(d.hitRate), zf = NormalQuantile(d.falseAlarmRate);
  d.value = zh - zf;
  const double vh = signalTrials > 0 ? d.hitRate * (1.0 - d.hitRate) / (signalTrials * std::pow(NormalDensity(zh), 2))
                                     : std::numeric_limits<double>::quiet_NaN();
  const double vf = noiseTrials > 0
    ? d.falseAlarmRate * (1.0 - d.falseAlarmRate) / (noiseTrials * std::pow(NormalDensity(zf), 2))
    : std::numeric_limits<double>::quiet_NaN();
  d.standardError = std::sqrt(vh + vf);
  d.ci = { d.value - Z95 * d.standardError, d.value + Z95 * d.standardError };
  return d;
}

PairedTest ComparePaired(const std::vector<double>& differences)
{
  PairedTest t;
  t.n = static_cast<int>(differences.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (t.n == 0)
  {
    t.p = t.wilcoxonP = nan;
    return t;
  }
  t.meanDifference = std::accumulate(differences.begin(), differences.end(), 0.0) / t.n;
  double squares = 0.0;
  for (double d : differences)
  {
    squares += (d - t.meanDifference) * (d - t.meanDifference);
  }
  t.sdDifference = t.n > 1 ? std::sqrt(squares / (t.n - 1)) : nan;
  t.dof = t.n - 1;
  if (t.n < 2 || (t.sdDifference == 0.0 && t.meanDifference != 0.0))
  {
    t.t = t.cohenDz = t.n < 2 ? nan : std::copysign(std::numeric_limits<double>::infinity(), t.meanDifference);
    t.p = nan;
  }
  else
  {
    t.t = t.sdDifference > 0.0 ? t.meanDifference / (t.sdDifference / std::sqrt(t.n)) : 0.0;
    t.p = t.sdDifference > 0.0 ? TPValue(t.t, t.dof) : 1.0;
    t.cohenDz = t.sdDifference > 0.0 ? t.meanDifference / t.sdDifference : 0.0;
  }
  std::vector<double> nonzero;
  std::copy_if(differences.begin(), differences.end(), std::back_inserter(nonzero), [](double d) { return d != 0.0; });
  t.wilcoxonN = static_cast<int>(nonzero.size());
  const std::vector<double> ranks = AbsoluteRanks(nonzero);
  for (std::size_t n = 0; n < nonzero.size(); ++n)
  {
    t.wilcoxonWPlus += nonzero[n] > 0.0 ? ranks[n] : 0.0;
  }
  if (t.wilcoxonN == 0)
  {
    t.wilcoxonP = 1.0;
  }
  else if (t.wilcoxonN <= 30)
  {
    t.wilcoxonP = WilcoxonExactP(ranks, t.wilcoxonWPlus);
  }
  else // normal approximation with the tie correction
  {
    t.wilcoxonExact = false;
    const double m = t.wilcoxonN;
    double sumSquares = 0.0; // Var(W+) = (sum of the squared ranks) / 4, ties included
    for (double r : ranks)
    {
      sumSquares += r * r;
    }
    const double mean = m * (m + 1.0) / 4.0, sd = std::sqrt(sumSquares / 4.0);
    t.wilcoxonP = std::min(1.0, 2.0 * NormalCdf(-std::fabs(t.wilcoxonWPlus - mean) / sd));
  }
  return t;
}

} // namespace neuroglow
