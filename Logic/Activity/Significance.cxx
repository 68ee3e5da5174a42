#include "Significance.h"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>

namespace neuroglow
{

double EffectiveSamples(double n, double a, double r1)
{
  const double ar = std::clamp(a * r1, -0.95, 0.95);
  return n * (1.0 - ar) / (1.0 + ar);
}

double CcaPValue(double rho, int p, int q, double effectiveN)
{
  const double r2 = std::clamp(rho * rho, 0.0, 1.0 - 1e-15);
  const double factor = effectiveN - 1.0 - 0.5 * (p + q + 1);
  if (factor <= 0.0)
  {
    return 1.0;
  }
  const double chi2 = -factor * std::log1p(-r2);
  const boost::math::chi_squared distribution(p * q);
  return boost::math::cdf(boost::math::complement(distribution, chi2));
}

double CcaRhoReaching(double pvalue, int p, int q, double effectiveN)
{
  if (CcaPValue(1.0, p, q, effectiveN) > pvalue)
  {
    return 1.0;
  }
  double below = 0.0, above = 1.0; // CcaPValue falls with rho: bisect to 1e-9
  while (above - below > 1e-9)
  {
    const double mid = 0.5 * (below + above);
    (CcaPValue(mid, p, q, effectiveN) <= pvalue ? above : below) = mid;
  }
  return above;
}

double TPValue(double t, double dof)
{
  if (!(dof > 0.0) || !std::isfinite(t))
  {
    return std::isfinite(t) ? 1.0 : 0.0;
  }
  const boost::math::students_t distribution(dof);
  return 2.0 * boost::math::cdf(boost::math::complement(distribution, std::abs(t)));
}

double FdrThreshold(std::vector<double> pvalues, double q)
{
  std::sort(pvalues.begin(), pvalues.end());
  const double m = static_cast<double>(pvalues.size());
  double threshold = 0.0;
  for (std::size_t i = 0; i < pvalues.size(); ++i)
  {
    if (pvalues[i] <= q * (i + 1) / m)
    {
      threshold = pvalues[i];
    }
  }
  return threshold;
}

} // namespace neuroglow
