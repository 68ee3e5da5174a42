#include "SlidingWindowActivity.h"

#include "InputError.h"
#include "RestrictedCca.h"
#include "Significance.h"
#include "SpatialFilterBank.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <vtkSMPTools.h>

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>

namespace neuroglow
{
namespace
{
constexpr double Pi = 3.14159265358979323846;
constexpr int TemporalBasis = 4;
constexpr std::size_t Ar1VoxelSample = 2000;

int FiltersUsed(const CcaSolution& s)
{
  return static_cast<int>(std::bitset<5>(s.subset).count());
}
} // namespace

SlidingWindowActivity::SlidingWindowActivity(const Geometry& grid, const ActivitySettings& settings)
  : Grid(grid)
  , Settings(settings)
{
  if (!(settings.trS > 0.0) || !(settings.windowS > 0.0) || !(settings.paradigm.periodS > 0.0))
  {
    throw InputError("activity: TR, window and period must be positive");
  }
  this->Capacity = std::max(1, static_cast<int>(std::lround(settings.windowS / settings.trS)));
  const bool cca = settings.method == ActivityMethod::Cca;
  this->P = cca && settings.spatialFilters ? SpatialFilterBank::Count : 1;
  this->Q = cca ? TemporalBasis + 1 : 1; // CCA: basis + expected response (for the sign)
  this->Moments = std::make_unique<SlidingWindowMoments>(grid.VoxelCount(), this->P, this->Q);
}

SlidingWindowActivity::~SlidingWindowActivity() = default;

Eigen::VectorXd SlidingWindowActivity::Regressors(double t) const
{
  const double response = this->Settings.paradigm.Response(t);
  Eigen::VectorXd z(this->Q);
  if (this->Settings.method == ActivityMethod::Cca)
  {
    const double w = 2.0 * Pi / this->Settings.paradigm.periodS;
    z << std::sin(w * t), std::sin(2 * w * t), std::cos(w * t), std::cos(2 * w * t), response;
  }
  else
  {
    z << response;
  }
  return z;
}

std::vector<double> SlidingWindowActivity::FilteredSignals(const Volume& v) const
{
  const auto& d = this->Grid.dims;
  const int p = this->P;
  std::vector<double> y(this->Grid.VoxelCount() * p, 0.0);
  vtkSMPTools::For(0, static_cast<vtkIdType>(d[1]) * d[2], [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType row = begin; row < end; ++row)
    {
      const int j = static_cast<int>(row % d[1]), k = static_cast<int>(row / d[1]);
      for (int i = 0; i < d[0]; ++i)
      {
        const std::size_t voxel = i + static_cast<std::size_t>(d[0]) * row;
        if (!this->BrainMask[voxel])
        {
          continue;
        }
        if (p == 1)
        {
          y[voxel] = v.Data()[voxel];
          continue;
        }
        const auto f = SpatialFilterBank::Apply(v, i, j, k);
        std::copy(f.begin(), f.end(), y.begin() + voxel * p);
      }
    }
  });
  return y;
}

std::vector<float> SlidingWindowActivity::Signals(const Volume& v) const
{
  const std::vector<double> f = this->FilteredSignals(v);
  std::vector<float> y(f.size());
  for (std::size_t i = 0; i < f.size(); ++i)
  {
    y[i] = static_cast<float>(f[i] - this->ReferenceSignals[i]);
  }
  return y;
}

void SlidingWindowActivity::AddVolume(const Volume& volume, double t)
{
  if (!volume.GetGeometry().SameGrid(this->Grid, 1e-3) || volume.GetComponents() != 1)
  {
    throw InputError("activity: volume at t = " + std::to_string(t) + " s is not on the run's grid");
  }
  if (this->BrainMask.empty())
  {
    std::vector<float> sorted(volume.Data());
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() * 98 / 100, sorted.end());
    const float threshold = static_cast<float>(this->Settings.maskFraction) * sorted[sorted.size() * 98 / 100];
    this->BrainMask.resize(volume.Data().size());
    for (std::size_t i = 0; i < volume.Data().size(); ++i)
    {
      this->BrainMask[i] = std::isfinite(volume.Data()[i]) && volume.Data()[i] > threshold;
    }
    this->ReferenceSignals = this->FilteredSignals(volume);
  }
  Sample sample{ t, volume, this->Regressors(t) };
  if (static_cast<int>(this->Window.size()) == this->Capacity)
  {
    const Sample& old = this->Window.front();
    this->Moments->Accumulate(old.t, this->Signals(old.volume), old.z, -1.0, this->BrainMask);
    this->Window.pop_front();
  }
  this->Moments->Accumulate(t, this->Signals(volume), sample.z, +1.0, this->BrainMask);
  this->Window.push_back(std::move(sample));
  if (++this->UpdatesSinceRefresh >= this->Settings.refreshEvery)
  {
    // Adding and removing for ever accumulates rounding; rebuild from the window now and then.
    this->Moments->Clear();
    for (const Sample& s : this->Window)
    {
      this->Moments->Accumulate(s.t, this->Signals(s.volume), s.z, +1.0, this->BrainMask);
    }
    this->UpdatesSinceRefresh = 0;
  }
}

std::vector<std::pair<double, float>> SlidingWindowActivity::TimeCourse(int i, int j, int k) const
{
  std::vector<std::pair<double, float>> course;
  const auto& d = this->Grid.dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    return course;
  }
  for (const Sample& s : this->Window)
  {
    course.emplace_back(s.t, s.volume.At(i, j, k));
  }
  return course;
}

bool SlidingWindowActivity::Ready() const
{
  const int q = this->Settings.method == ActivityMethod::Cca ? TemporalBasis : 1;
  return this->Samples() >= this->P + q + 2;
}

double SlidingWindowActivity::EstimateNoiseAr1() const
{
  // Median lag-1 autocorrelation of the detrended raw series over an even sample of the mask.
  const int n = this->Samples();
  if (n < 4)
  {
    return 0.0;
  }
  std::vector<std::size_t> voxels;
  for (std::size_t v = 0; v < this->BrainMask.size(); ++v)
  {
    if (this->BrainMask[v])
    {
      voxels.push_back(v);
    }
  }
  const std::size_t step = std::max<std::size_t>(1, voxels.size() / Ar1VoxelSample);
  Eigen::MatrixXd drift(n, 2);
  for (int s = 0; s < n; ++s)
  {
    drift(s, 0) = 1.0;
    drift(s, 1) = this->Window[s].t - this->Window.front().t;
  }
  const Eigen::MatrixXd residualMaker = Eigen::MatrixXd::Identity(n, n) -
    drift * drift.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(n, n));
  std::vector<double> r1;
  Eigen::VectorXd y(n);
  for (std::size_t idx = 0; idx < voxels.size(); idx += step)
  {
    for (int s = 0; s < n; ++s)
    {
      y[s] = this->Window[s].volume.Data()[voxels[idx]];
    }
    const Eigen::VectorXd e = residualMaker * y;
    const double denominator = e.squaredNorm();
    if (denominator > 0.0)
    {
      r1.push_back(e.head(n - 1).dot(e.tail(n - 1)) / denominator);
    }
  }
  if (r1.empty())
  {
    return 0.0;
  }
  std::nth_element(r1.begin(), r1.begin() + r1.size() / 2, r1.end());
  return std::clamp(r1[r1.size() / 2], 0.0, 0.95);
}

ActivityMap SlidingWindowActivity::StartMap() const
{
  ActivityMap map;
  map.value = Volume(this->Grid);
  map.pvalue = Volume(this->Grid);
  std::fill(map.pvalue.Data().begin(), map.pvalue.Data().end(), 1.0f);
  map.samples = this->Samples();
  if (this->Ready())
  {
    map.noiseAr1 = this->EstimateNoiseAr1();
    const double lag1 = std::cos(2.0 * Pi * this->Settings.trS / this->Settings.paradigm.periodS);
    map.effectiveSamples = EffectiveSamples(map.samples, map.noiseAr1, lag1);
  }
  return map;
}

ActivityMap SlidingWindowActivity::Compute(bool pvalues) const
{
  ActivityMap map = this->StartMap();
  if (!this->Ready())
  {
    return map;
  }
  const Eigen::MatrixXd czz = this->Moments->RegressorCovariance();
  const bool cca = this->Settings.method == ActivityMethod::Cca;
  const RestrictedCca solver(cca ? Eigen::MatrixXd(czz.topLeftCorner(TemporalBasis, TemporalBasis))
                                 : Eigen::MatrixXd::Identity(1, 1));
  const int p = this->P;
  const double n = map.samples, neff = map.effectiveSamples;
  auto& value = map.value.Data();
  auto& pvalue = map.pvalue.Data();
  const SlidingWindowMoments::Detrend detrend = this->Moments->PrepareDetrend();
  vtkSMPTools::For(0, static_cast<vtkIdType>(value.size()), [&](vtkIdType begin, vtkIdType end) {
    SlidingWindowMoments::Small cyy, cyz;
    for (vtkIdType v = begin; v < end; ++v)
    {
      if (!this->BrainMask[v])
      {
        continue;
      }
      this->Moments->VoxelCovariance(v, detrend, cyy, cyz);
      if (cca)
      {
        const CcaSolution s = solver.Solve(cyy, cyz.leftCols(TemporalBasis), this->Settings.restricted);
        if (s.rho <= 0.0)
        {
          continue;
        }
        const double towardTask = s.wy.head(p).dot(cyz.col(TemporalBasis));
        value[v] = static_cast<float>(towardTask >= 0.0 ? s.rho : -s.rho);
        if (pvalues)
        {
          pvalue[v] = static_cast<float>(CcaPValue(s.rho, FiltersUsed(s), TemporalBasis, neff));
        }
      }
      else
      {
        const double crr = czz(0, 0), cyr = cyz(0, 0), var = cyy(0, 0);
        if (!(crr > 0.0) || !(var > 0.0))
        {
          continue;
        }
        const double beta = cyr / crr;
        const double residual = std::max(var - cyr * cyr / crr, 1e-300 * var) * n / (n - 3.0);
        const double t = beta / std::sqrt(residual / (crr * n)) * std::sqrt(neff / n);
        value[v] = static_cast<float>(t);
        if (pvalues)
        {
          pvalue[v] = static_cast<float>(TPValue(t, neff - 3.0));
        }
      }
    }
  });
  return map;
}

ActivityMap SlidingWindowActivity::ComputeReference() const
{
  ActivityMap map = this->StartMap();
  if (!this->Ready())
  {
    return map;
  }
  const int n = map.samples, p = this->P, q = this->Q;
  const bool cca = this->Settings.method == ActivityMethod::Cca;
  // Direct: residualise every series on [1, t] in the window, then covariances / N.
  Eigen::MatrixXd drift(n, 2), z(n, q);
  for (int s = 0; s < n; ++s)
  {
    drift(s, 0) = 1.0;
    drift(s, 1) = this->Window[s].t;
    z.row(s) = this->Window[s].z.transpose();
  }
  const auto qr = drift.colPivHouseholderQr();
  auto residualise = [&](const Eigen::MatrixXd& m) -> Eigen::MatrixXd { return m - drift * qr.solve(m); };
  const Eigen::MatrixXd zr = residualise(z);
  std::vector<std::vector<float>> signals;
  for (const Sample& s : this->Window)
  {
    signals.push_back(this->Signals(s.volume));
  }
  for (std::size_t v = 0; v < this->BrainMask.size(); ++v)
  {
    if (!this->BrainMask[v])
    {
      continue;
    }
    Eigen::MatrixXd y(n, p);
    for (int s = 0; s < n; ++s)
    {
      for (int a = 0; a < p; ++a)
      {
        y(s, a) = signals[s][v * p + a];
      }
    }
    const Eigen::MatrixXd yr = residualise(y);
    if (cca)
    {
      const Eigen::MatrixXd cxx = zr.leftCols(TemporalBasis).transpose() * zr.leftCols(TemporalBasis) / n;
      const Eigen::MatrixXd cyy = yr.transpose() * yr / n;
      const Eigen::MatrixXd cyx = yr.transpose() * zr.leftCols(TemporalBasis) / n;
      const CcaSolution s = RestrictedCca::Reference(cxx, cyy, cyx, this->Settings.restricted);
      if (s.rho <= 0.0)
      {
        continue;
      }
      const double towardTask = (yr * s.wy.head(p)).dot(zr.col(TemporalBasis));
      map.value.Data()[v] = static_cast<float>(towardTask >= 0.0 ? s.rho : -s.rho);
      map.pvalue.Data()[v] = static_cast<float>(CcaPValue(s.rho, FiltersUsed(s), TemporalBasis, map.effectiveSamples));
    }
    else
    {
      // Least squares on [1, t, r]; t of the r coefficient.
      Eigen::MatrixXd design(n, 3);
      design << drift, z.col(0);
      const Eigen::VectorXd coefficients = design.colPivHouseholderQr().solve(y.col(0));
      const Eigen::VectorXd residual = y.col(0) - design * coefficients;
      const double sigma2 = residual.squaredNorm() / (n - 3.0);
      const double varBeta = sigma2 * (design.transpose() * design).inverse()(2, 2);
      if (!(varBeta > 0.0))
      {
        continue;
      }
      const double t = coefficients[2] / std::sqrt(varBeta) * std::sqrt(map.effectiveSamples / n);
      map.value.Data()[v] = static_cast<float>(t);
      map.pvalue.Data()[v] = static_cast<float>(TPValue(t, map.effectiveSamples - 3.0));
    }
  }
  return map;
}

} // namespace neuroglow
