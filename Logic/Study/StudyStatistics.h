#pragma once
// The statistics `study score` reports, each small enough to check by hand: Wilson's interval
// of a proportion, d' with the log-linear correction and its standard error, the
// paired t-test and the exact Wilcoxon signed-rank test. Formulas in docs/study.md. (Quantiles:
// ReportTables.h's Quantile.)

#include <vector>

namespace neuroglow
{

struct Interval
{
  double low = 0.0, high = 0.0;
};

/// Phi(x), the standard normal distribution function.
double NormalCdf(double x);
/// Phi^-1(p) for 0 < p < 1 (Boost.Math); -inf, +inf at 0, 1.
double NormalQuantile(double p);

/// Wilson's score interval of `successes` out of `n` at two-sided level 1 - alpha (z = Phi^-1(1 - alpha/2)).
/// n = 0 gives [0, 1].
Interval WilsonInterval(int successes, int n, double z = 1.959963984540054);

struct DPrime
{
  double hitRate = 0.0, falseAlarmRate = 0.0; // log-linear corrected: (k + 0.5) / (n + 1)
  double value = 0.0;                         // z(H) - z(F)
  double standardError = 0.0;                 // Gourevitch & Galanter / Macmillan & Creelman
  Interval ci;                                // value -+ 1.96 standard errors
};
/// d' of `hits` "different" answers out of `signalTrials` different pairs and `falseAlarms`
/// out of `noiseTrials` same pairs.
DPrime ComputeDPrime(int hits, int signalTrials, int falseAlarms, int noiseTrials);

struct PairedTest
{
  int n = 0;
  double meanDifference = 0.0, sdDifference = 0.0;
  double t = 0.0, dof = 0.0, p = 1.0; // two-sided; p = NaN when n < 2 or sd = 0 with a mean != 0
  double cohenDz = 0.0;               // mean / sd of the differences
  // Wilcoxon signed-rank on the non-zero differences: W+ (sum of the positive ones' ranks,
  // mid-ranks for ties), exact two-sided p by enumerating the 2^n signs (n <= 30), else normal.
  int wilcoxonN = 0;
  double wilcoxonWPlus = 0.0, wilcoxonP = 1.0;
  bool wilcoxonExact = true;
};
/// Both tests on `differences` (second minus first, one per participant).
PairedTest ComparePaired(const std::vector<double>& differences);

} // namespace neuroglow
