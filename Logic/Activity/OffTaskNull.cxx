#include "OffTaskNull.h"

#include "MathConstants.h"
#include "RestrictedCca.h"
#include "Significance.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <optional>
#include <vector>

namespace neuroglow
{
namespace
{
double Median(std::vector<double> v)
{
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The null statistics over the sample: CCA rho (and the filters it uses) against the
// off-task basis; GLM t of each basis column alone, as white noise would give it (Neff = N).
struct NullStatistics
{
  bool cca = true;
  double n = 0.0; // volumes in the window
  std::vector<double> rho;
  std::vector<int> filters;
  std::vector<double> t;

  std::size_t Voxels() const { return this->cca ? this->rho.size() : this->t.size() / OffTaskNull::Basis; }

  /// The median null p-value if the window had `neff` effective samples; it falls as neff grows.
  double MedianP(double neff) const
  {
    std::vector<double> p;
    if (this->cca)
    {
      for (std::size_t i = 0; i < this->rho.size(); ++i)
      {
        p.push_back(CcaPValue(this->rho[i], this->filters[i], OffTaskNull::Basis, neff));
      }
    }
    else
    {
      for (double ti : this->t)
      {
        p.push_back(TPValue(ti * std::sqrt(neff / this->n), neff - 3.0));
      }
    }
    return Median(std::move(p));
  }
};

// The GLM t of each column of the basis alone (regressor covariances czz) for one voxel.
void AppendColumnT(const SlidingWindowMoments::Small& cyy, const SlidingWindowMoments::Small& cyz,
  const Eigen::MatrixXd& czz, double n, std::vector<double>& t)
{
  for (int c = 0; c < OffTaskNull::Basis; ++c)
  {
    const double crr = czz(c, c), cov = cyz(0, c), var = cyy(0, 0);
    const double residual = std::max(var - cov * cov / crr, 1e-300 * var) * n / (n - 3.0);
    t.push_back(cov / crr / std::sqrt(residual / (crr * n)));
  }
}

// The statistics of every sampled voxel with variance; nothing when the basis is singular
// for the CCA.
std::optional<NullStatistics> CollectNullStatistics(const SlidingWindowMoments& moments, bool cca, bool restricted)
{
  NullStatistics statistics;
  statistics.cca = cca;
  statistics.n = moments.Count();
  const SlidingWindowMoments::Detrend detrend = moments.PrepareDetrend();
  const Eigen::MatrixXd czz = moments.RegressorCovariance();
  const RestrictedCca solver(czz);
  if (cca && !solver.Valid())
  {
    return std::nullopt;
  }
  SlidingWindowMoments::Small cyy, cyz;
  for (std::size_t v = 0; v < moments.Voxels(); ++v)
  {
    moments.VoxelCovariance(v, detrend, cyy, cyz);
    if (!(cyy(0, 0) > 0.0))
    {
      continue;
    }
    if (!cca)
    {
      AppendColumnT(cyy, cyz, czz, statistics.n, statistics.t);
      continue;
    }
    const CcaSolution s = solver.Solve(cyy, cyz, restricted);
    if (s.rho > 0.0)
    {
      statistics.rho.push_back(s.rho);
      statistics.filters.push_back(static_cast<int>(std::bitset<5>(s.subset).count()));
    }
  }
  return statistics;
}

// The Neff between exp(logLow) and exp(logHigh) at which the median null p is 1/2, by
// bisection on ln(Neff); the nearer end when the median stays on one side of 1/2.
double NeffAtMedianHalf(const NullStatistics& statistics, double logLow, double logHigh)
{
  if (statistics.MedianP(std::exp(logHigh)) > 0.5)
  {
    return std::exp(logHigh);
  }
  if (statistics.MedianP(std::exp(logLow)) < 0.5)
  {
    return std::exp(logLow);
  }
  for (int i = 0; i < 24; ++i) // ln(Neff) to 3e-7 of its range
  {
    const double mid = 0.5 * (logLow + logHigh);
    (statistics.MedianP(std::exp(mid)) > 0.5 ? logLow : logHigh) = mid;
  }
  return std::exp(0.5 * (logLow + logHigh));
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
  const std::optional<NullStatistics> statistics = CollectNullStatistics(this->Moments, this->Cca, this->Restricted);
  if (!statistics || statistics->Voxels() < MinimumSample)
  {
    return 0.0;
  }
  return NeffAtMedianHalf(
    *statistics, std::log(std::max(4.0, 0.5 * (this->Moments.Signals() + Basis + 3))), std::log(10.0 * n));
}

} // namespace neuroglow
