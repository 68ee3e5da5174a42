#include "SlidingWindowActivity.h"

#include "CcaBlockSolver.h"
#include "CcaBound.h"
#include "InputError.h"
#include "RestrictedCca.h"
#include "Significance.h"
#include "SpatialFilterBank.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <vtkSMPTools.h>

#include <algorithm>
#include <atomic>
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

void SlidingWindowActivity::Filter(const Volume& v, std::size_t c, double out[5]) const
{
  const std::size_t voxel = this->MaskVoxels[c];
  if (this->P == 1)
  {
    out[0] = v.Data()[voxel];
    return;
  }
  const auto& d = this->Grid.dims;
  if (this->Inside[c])
  {
    const auto f = SpatialFilterBank::ApplyInside(v.Data().data() + voxel, d[0]);
    std::copy(f.begin(), f.end(), out);
    return;
  }
  const std::size_t slice = static_cast<std::size_t>(d[0]) * d[1];
  const int k = static_cast<int>(voxel / slice), j = static_cast<int>(voxel % slice / d[0]);
  const auto f = SpatialFilterBank::Apply(v, static_cast<int>(voxel % d[0]), j, k);
  std::copy(f.begin(), f.end(), out);
}

void SlidingWindowActivity::Signals(const Volume& v, std::vector<float>& y) const
{
  const SlidingWindowMoments& m = *this->Moments;
  y.resize(m.SignalSize(), 0.0f); // lanes past the last voxel stay 0
  constexpr int L = SlidingWindowMoments::Lanes;
  vtkSMPTools::For(0, static_cast<vtkIdType>(m.Blocks()), [&](vtkIdType begin, vtkIdType end) {
    double f[5];
    for (std::size_t c = begin * L; c < std::min<std::size_t>(end * L, m.Voxels()); ++c)
    {
      this->Filter(v, c, f);
      for (int a = 0; a < this->P; ++a)
      {
        const std::size_t at = m.SignalIndex(c, a);
        y[at] = static_cast<float>(f[a] - this->ReferenceSignals[at]);
      }
    }
  });
}

void SlidingWindowActivity::StartMask(const Volume& first)
{
  std::vector<float> sorted(first.Data());
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() * 98 / 100, sorted.end());
  const float threshold = static_cast<float>(this->Settings.maskFraction) * sorted[sorted.size() * 98 / 100];
  this->BrainMask.resize(first.Data().size());
  for (std::size_t i = 0; i < first.Data().size(); ++i)
  {
    this->BrainMask[i] = std::isfinite(first.Data()[i]) && first.Data()[i] > threshold;
    if (this->BrainMask[i])
    {
      const int x = static_cast<int>(i % this->Grid.dims[0]), y = static_cast<int>(i / this->Grid.dims[0] % this->Grid.dims[1]);
      this->MaskVoxels.push_back(i);
      this->Inside.push_back(x > 0 && y > 0 && x + 1 < this->Grid.dims[0] && y + 1 < this->Grid.dims[1]);
    }
  }
  const std::size_t step = std::max<std::size_t>(1, this->MaskVoxels.size() / Ar1VoxelSample);
  for (std::size_t c = 0; c < this->MaskVoxels.size(); c += step)
  {
    this->NoiseVoxels.push_back(this->MaskVoxels[c]);
  }
  this->Moments = std::make_unique<SlidingWindowMoments>(this->MaskVoxels.size(), this->P, this->Q);
  this->ReferenceSignals.assign(this->Moments->SignalSize(), 0.0);
  double f[5];
  for (std::size_t c = 0; c < this->MaskVoxels.size(); ++c)
  {
    this->Filter(first, c, f);
    for (int a = 0; a < this->P; ++a)
    {
      this->ReferenceSignals[this->Moments->SignalIndex(c, a)] = f[a];
    }
  }
}

void SlidingWindowActivity::AddVolume(const Volume& volume, double t)
{
  if (!volume.GetGeometry().SameGrid(this->Grid, 1e-3) || volume.GetComponents() != 1)
  {
    throw InputError("activity: volume at t = " + std::to_string(t) + " s is not on the run's grid");
  }
  if (this->BrainMask.empty())
  {
    this->StartMask(volume);
  }
  Sample sample{ t, volume, this->Regressors(t), {} };
  for (std::size_t v : this->NoiseVoxels)
  {
    sample.noiseSample.push_back(volume.Data()[v]);
  }
  if (static_cast<int>(this->Window.size()) == this->Capacity)
  {
    const Sample& old = this->Window.front();
    this->Signals(volume, this->SignalsIn);
    this->Signals(old.volume, this->SignalsOut);
    this->Moments->Slide(t, this->SignalsIn, sample.z, old.t, this->SignalsOut, old.z);
    this->Window.pop_front();
  }
  else
  {
    this->Signals(volume, this->SignalsIn);
    this->Moments->Accumulate(t, this->SignalsIn, sample.z, +1.0);
  }
  this->Window.push_back(std::move(sample));
  if (++this->UpdatesSinceRefresh >= this->Settings.refreshEvery)
  {
    // Adding and removing for ever accumulates rounding; rebuild from the window now and then.
    this->Moments->Clear();
    for (const Sample& s : this->Window)
    {
      this->Signals(s.volume, this->SignalsIn);
      this->Moments->Accumulate(s.t, this->SignalsIn, s.z, +1.0);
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
  // Median lag-1 autocorrelation of the detrended raw series over an even sample of the
  // mask (each window volume keeps its values at the sampled voxels: Sample::noiseSample).
  const int n = this->Samples();
  if (n < 4)
  {
    return 0.0;
  }
  // Least squares on [1, t]: the coefficients are rows of (D'D)^-1 D' applied to y.
  Eigen::MatrixXd drift(n, 2);
  for (int s = 0; s < n; ++s)
  {
    drift(s, 0) = 1.0;
    drift(s, 1) = this->Window[s].t - this->Window.front().t;
  }
  const Eigen::MatrixXd projector = (drift.transpose() * drift).inverse() * drift.transpose(); // 2 x n
  const std::size_t m = this->NoiseVoxels.size();
  std::vector<double> a(m, 0.0), b(m, 0.0), previous(m), lagged(m, 0.0), squares(m, 0.0);
  for (int s = 0; s < n; ++s)
  {
    const float* y = this->Window[s].noiseSample.data();
    for (std::size_t v = 0; v < m; ++v)
    {
      a[v] += projector(0, s) * y[v];
      b[v] += projector(1, s) * y[v];
    }
  }
  for (int s = 0; s < n; ++s)
  {
    const float* y = this->Window[s].noiseSample.data();
    const double t = drift(s, 1);
    for (std::size_t v = 0; v < m; ++v)
    {
      const double e = y[v] - a[v] - b[v] * t;
      lagged[v] += s > 0 ? previous[v] * e : 0.0;
      squares[v] += e * e;
      previous[v] = e;
    }
  }
  std::vector<double> r1;
  for (std::size_t v = 0; v < m; ++v)
  {
    if (squares[v] > 0.0)
    {
      r1.push_back(lagged[v] / squares[v]);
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

ActivityMap SlidingWindowActivity::Compute(const MapRequest& request) const
{
  ActivityMap map = this->StartMap();
  if (!this->Ready())
  {
    return map;
  }
  if (this->Settings.method == ActivityMethod::Cca)
  {
    this->ComputeCca(request, map);
  }
  else
  {
    this->ComputeGlm(request.pvalues, map);
  }
  return map;
}

namespace
{
// One voxel of a CCA block: its whitened covariances for the exact solver.
WhitenedCovariance Gather(const CcaBoundBlock& block, int p, int lane)
{
  WhitenedCovariance c;
  c.p = p;
  for (int a = 0; a < p; ++a)
  {
    for (int b = a; b < p; ++b)
    {
      c.cyy[a][b] = c.cyy[b][a] = block.cyy[CcaBoundBlock::Packed(a, b, p)][lane];
    }
    for (int col = 0; col < TemporalBasis; ++col)
    {
      c.z[a][col] = block.z[a][col][lane];
    }
  }
  return c;
}

// p = 1 (the voxel alone): one canonical correlation, rho^2 = ||Cyx Cxx^-1/2||^2 / Cyy,
// computed as RestrictedCca does; the weight is positive, so the sign is that of Cyr.
CcaSolution SingleSignal(const CcaBoundBlock& block, int lane)
{
  CcaSolution s;
  const double inverse = 1.0 / std::sqrt(block.cyy[0][lane]);
  double k[TemporalBasis];
  for (int c = 0; c < TemporalBasis; ++c)
  {
    k[c] = block.z[0][c][lane] * inverse;
  }
  s.rho = std::sqrt(std::clamp(k[0] * k[0] + k[1] * k[1] + k[2] * k[2] + k[3] * k[3], 0.0, 1.0));
  s.wy[0] = inverse;
  s.subset = 1;
  return s;
}
} // namespace

void SlidingWindowActivity::ComputeCca(const MapRequest& request, ActivityMap& map) const
{
  map.exactFrom = request.exactFrom;
  const Eigen::MatrixXd czz = this->Moments->RegressorCovariance();
  const RestrictedCca solver(czz.topLeftCorner(TemporalBasis, TemporalBasis));
  if (!solver.Valid())
  {
    return;
  }
  CcaBlockTask task{ request, this->Moments->PrepareDetrend(), {}, map };
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      task.whitening[r][c] = solver.Whitening()(r, c);
    }
  }
  std::atomic<long> bounded{ 0 };
  vtkSMPTools::For(0, static_cast<vtkIdType>(this->Moments->Blocks()), [&](vtkIdType begin, vtkIdType end) {
    long boundedHere = 0;
    for (vtkIdType b = begin; b < end; ++b)
    {
      boundedHere += this->ComputeCcaBlock(task, b);
    }
    bounded += boundedHere;
  });
  map.boundedVoxels = bounded;
}

long SlidingWindowActivity::ComputeCcaBlock(const CcaBlockTask& task, std::size_t b) const
{
  constexpr int L = SlidingWindowMoments::Lanes;
  const int p = this->P, q = this->Q;
  CcaBoundBlock block;
  double cyz[5 * (TemporalBasis + 1) * L];
  this->Moments->BlockCovariance(b, task.detrend, &block.cyy[0][0], cyz);
  WhitenCcaBlock(cyz, q, task.whitening, p, block);
  ComputeCcaBound(block, p);
  // Which lanes need the exact CCA; for five filters, those are solved together.
  const bool boundsOnly = std::isinf(task.request.exactFrom);
  long bounded = 0;
  bool exact[L] = {};
  unsigned quarters = 0;
  for (int lane = 0; lane < L; ++lane)
  {
    const bool brain = b * L + lane < this->MaskVoxels.size() && block.state[lane] != CcaBoundBlock::NoVariance;
    const bool below = p > 1 && (boundsOnly || (block.state[lane] == CcaBoundBlock::Bounded && block.bound[lane] < task.request.exactFrom));
    exact[lane] = brain && !below; // below: cannot reach exactFrom, left at 0 (p = 1: the bound is exact)
    bounded += brain && below;
    quarters |= exact[lane] ? 1u << (lane / 4) : 0u;
  }
  CcaBlockSolution solution;
  if (p == RestrictedCca::MaxSignals && quarters != 0)
  {
    SolveCcaBlock(block, this->Settings.restricted, quarters, solution);
  }
  for (int lane = 0; lane < L; ++lane)
  {
    if (!exact[lane])
    {
      continue;
    }
    CcaSolution s;
    if (p == 1)
    {
      s = SingleSignal(block, lane);
    }
    else if (p == RestrictedCca::MaxSignals && !solution.fallback[lane])
    {
      s.rho = solution.rho[lane];
      s.subset = solution.subset[lane];
      for (int a = 0; a < p; ++a)
      {
        s.wy[a] = solution.wy[a][lane];
      }
    }
    else
    {
      s = RestrictedCca::SolveWhitened(Gather(block, p, lane), this->Settings.restricted);
    }
    this->Store(task, s, cyz, b * L + lane);
  }
  return bounded;
}

void SlidingWindowActivity::Store(const CcaBlockTask& task, const CcaSolution& s, const double* cyz, std::size_t c) const
{
  constexpr int L = SlidingWindowMoments::Lanes;
  if (s.rho <= 0.0)
  {
    return;
  }
  // The sign: does the canonical signal rise with the expected response?
  double towardTask = 0.0;
  for (int a = 0; a < this->P; ++a)
  {
    towardTask += s.wy[a] * cyz[(a * this->Q + TemporalBasis) * L + c % L];
  }
  const std::size_t voxel = this->MaskVoxels[c];
  task.map.value.Data()[voxel] = static_cast<float>(towardTask >= 0.0 ? s.rho : -s.rho);
  if (task.request.pvalues)
  {
    task.map.pvalue.Data()[voxel] =
      static_cast<float>(CcaPValue(s.rho, FiltersUsed(s), TemporalBasis, task.map.effectiveSamples));
  }
}

void SlidingWindowActivity::ComputeGlm(bool pvalues, ActivityMap& map) const
{
  const double crr = this->Moments->RegressorCovariance()(0, 0);
  const double n = map.samples, neff = map.effectiveSamples;
  const SlidingWindowMoments::Detrend detrend = this->Moments->PrepareDetrend();
  constexpr int L = SlidingWindowMoments::Lanes;
  vtkSMPTools::For(0, static_cast<vtkIdType>(this->Moments->Blocks()), [&](vtkIdType begin, vtkIdType end) {
    double cyy[L], cyr[L];
    for (vtkIdType b = begin; b < end; ++b)
    {
      this->Moments->BlockCovariance(b, detrend, cyy, cyr);
      for (int lane = 0; lane < L; ++lane)
      {
        const std::size_t c = static_cast<std::size_t>(b) * L + lane;
        const double var = cyy[lane], cov = cyr[lane];
        if (c >= this->MaskVoxels.size() || !(crr > 0.0) || !(var > 0.0))
        {
          continue;
        }
        const double beta = cov / crr;
        const double residual = std::max(var - cov * cov / crr, 1e-300 * var) * n / (n - 3.0);
        const double t = beta / std::sqrt(residual / (crr * n)) * std::sqrt(neff / n);
        const std::size_t voxel = this->MaskVoxels[c];
        map.value.Data()[voxel] = static_cast<float>(t);
        if (pvalues)
        {
          map.pvalue.Data()[voxel] = static_cast<float>(TPValue(t, neff - 3.0));
        }
      }
    }
  });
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
  std::vector<std::vector<float>> signals(this->Window.size());
  for (std::size_t s = 0; s < this->Window.size(); ++s)
  {
    this->Signals(this->Window[s].volume, signals[s]);
  }
  for (std::size_t c = 0; c < this->MaskVoxels.size(); ++c)
  {
    const std::size_t v = this->MaskVoxels[c];
    Eigen::MatrixXd y(n, p);
    for (int s = 0; s < n; ++s)
    {
      for (int a = 0; a < p; ++a)
      {
        y(s, a) = signals[s][this->Moments->SignalIndex(c, a)];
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
