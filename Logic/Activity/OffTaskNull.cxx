#include "OffTaskNull.h"

#include "RestrictedCca.h"
#include "Significance.h"

#include <algorithm>
#include <bitset>
#include <cmath>

namespace neuroglow
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

double Median(std::vector<double> v)
{
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
} // namespace

OffTaskNull::OffTaskNull(std::size_t sampleVoxels, int signals, double periodS, bool cca, bool restricted)
  : Moments(sampleVoxels, signals, Basis)
  , PeriodS(periodS)
  , Cca(cca)
  , Restricted(restricted)
{
}

Eigen::VectorXd OffTaskNull::Regressors(double t) const
{
  const double w = 2.0 * Pi / this->PeriodS;
  Eigen::VectorXd z(Basis);
  z << std::sin(1.5 * w * t), std::cos(1.5 * w * t), std::sin(2.5 * w * t), std::cos(2.5 * w * t);
  return z;
}

double OffTaskNull::EffectiveSamples() const
{
  const double n = this->Moments.Count();
  if (this->Moments.Voxels() < MinimumSample || n < this->Moments.Signals() + Basis + 3)
  {
    return 0.0;
  }
  const SlidingWindowMoments::Detrend detrend = this->Moments.PrepareDetrend();
  const Eigen::MatrixXd czz = this->Moments.RegressorCovariance();
  // The null statistics: CCA rho (and the filters it uses) against the basis; GLM t of each
  // column alone, as white noise would give it (Neff = N).
  std::vector<double> rho, t;
  std::vector<int> filters;
  const RestrictedCca solver(czz);
  if (this->Cca && !solver.Valid())
  {
    return 0.0;
  }
  SlidingWindowMoments::Small cyy, cyz;
  for (std::size_t v = 0; v < this->Moments.Voxels(); ++v)
  {
    this->Moments.VoxelCovariance(v, detrend, cyy, cyz);
    if (!(cyy(0, 0) > 0.0))
    {
      continue;
    }
    if (this->Cca)
    {
      const CcaSolution s = solver.Solve(cyy, cyz, this->Restricted);
      if (s.rho > 0.0)
      {
        rho.push_back(s.rho);
        filters.push_back(static_cast<int>(std::bitset<5>(s.subset).count()));
      }
      continue;
    }
    for (int c = 0; c < Basis; ++c)
    {
      const double crr = czz(c, c), cov = cyz(0, c), var = cyy(0, 0);
      const double residual = std::max(var - cov * cov / crr, 1e-300 * var) * n / (n - 3.0);
      t.push_back(cov / crr / std::sqrt(residual / (crr * n)));
    }
  }
  if ((this->Cca ? rho.size() : t.size() / Basis) < MinimumSample)
  {
    return 0.0;
  }
  // The median null p falls as Neff grows: bisect on it (in log Neff).
  auto medianP = [&](double neff) {
    std::vector<double> p;
    if (this->Cca)
    {
      for (std::size_t i = 0; i < rho.size(); ++i)
      {
        p.push_back(CcaPValue(rho[i], filters[i], Basis, neff));
      }
    }
    else
    {
      for (double ti : t)
      {
        p.push_back(TPValue(ti * std::sqrt(neff / n), neff - 3.0));
      }
    }
    return Median(std::move(p));
  };
  double low = std::log(std::max(4.0, 0.5 * (this->Moments.Signals() + Basis + 3))), high = std::log(10.0 * n);
  if (medianP(std::exp(high)) > 0.5)
  {
    return std::exp(high);
  }
  if (medianP(std::exp(low)) < 0.5)
  {
    return std::exp(low);
  }
  for (int i = 0; i < 24; ++i) // ln(Neff) to 3e-7 of its range
  {
    const double mid = 0.5 * (low + high);
    (medianP(std::exp(mid)) > 0.5 ? low : high) = mid;
  }
  return std::exp(0.5 * (low + high));
}

} // namespace neuroglow
