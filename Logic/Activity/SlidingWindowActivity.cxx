#include "SlidingWindowActivity.h"

#include "MathConstants.h"
#include "CcaBlockSolver.h"
#include "CcaBound.h"
#include "InputError.h"
#include "NoiseAutocorrelation.h"
#include "RestrictedCca.h"
#include "Significance.h"
#include "SpatialFilterBank.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <vtkSMPTools.h>

#include <algorithm>
#include <atomic>
#include <bitset>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace neuroglow
{
namespace
{
constexpr int TemporalBasis = 4;
constexpr std::size_t Ar1VoxelSample = 2000; // voxels sampled for the noise's autocorrelation
constexpr int NoiseEstimationSamples = 256;  // the newest window volumes it is estimated from
constexpr int NoiseLags = 32;                // its largest lag (volumes)

int FiltersUsed(const CcaSolution& s)
{
  return static_cast<int>(std::bitset<5>(s.subset).count());
}
} // namespace

int DriftDegree(const ActivitySettings& settings)
{
  if (!settings.polynomialDrift)
  {
    return 1;
  }
  return settings.wholeRun ? 3 : std::min(3, 1 + static_cast<int>(std::floor(settings.windowS / 150.0)));
}

SlidingWindowActivity::SlidingWindowActivity(const Geometry& grid, const ActivitySettings& settings)
  : Grid(grid)
  , Settings(settings)
{
  if (!(settings.trS > 0.0) || (!settings.wholeRun && !(settings.windowS > 0.0)))
  {
    throw InputError("activity: TR and window must be positive");
  }
  this->Weights = settings.design.Weights(settings.contrast);
  this->Capacity = settings.wholeRun ? std::numeric_limits<int>::max()
                                     : std::max(1, static_cast<int>(std::lround(settings.windowS / settings.trS)));
  const bool cca = settings.method == ActivityMethod::Cca;
  const int perCondition = settings.temporalDerivatives ? 2 : 1;
  this->P = cca && settings.spatialFilters ? SpatialFilterBank::Count : 1;
  if (cca)
  {
    // The basis, zero columns up to four when the design gives fewer (a zero column changes
    // no canonical correlation), then the contrast's response (for the sign).
    this->Q = TemporalBasis + 1;
    const auto weighted = std::count_if(this->Weights.begin(), this->Weights.end(), [](double w) { return w != 0.0; });
    this->Temporal = settings.design.IsPeriodic() ? TemporalBasis : static_cast<int>(weighted) * perCondition;
    if (this->Temporal > TemporalBasis)
    {
      throw InputError("activity: CCA takes at most " + std::to_string(TemporalBasis) +
        " temporal regressors, and this contrast has " + std::to_string(this->Temporal) + " (" +
        std::to_string(weighted) + " conditions" + (settings.temporalDerivatives ? " with derivatives" : "") +
        "): use the GLM, or fewer conditions");
    }
  }
  else
  {
    this->Q = settings.design.ConditionCount() * perCondition;
    this->Temporal = this->Q;
    if (this->Q > SlidingWindowMoments::MaxSize)
    {
      throw InputError("activity: the GLM takes at most " + std::to_string(SlidingWindowMoments::MaxSize) +
        " regressors, and this design has " + std::to_string(this->Q));
    }
    this->GlmContrast = Eigen::VectorXd::Zero(this->Q);
    for (int c = 0; c < settings.design.ConditionCount(); ++c)
    {
      this->GlmContrast[c * perCondition] = this->Weights[c];
    }
  }
  this->MotionColumns = settings.motionRegressors ? (settings.motionDerivatives ? 12 : 6) : 0;
  this->K = this->MotionColumns + DriftDegree(settings) - 1;
  if (this->Q + this->K > SlidingWindowMoments::MaxSize)
  {
    throw InputError("activity: at most " + std::to_string(SlidingWindowMoments::MaxSize) +
      " regressors with the nuisance, and this design has " + std::to_string(this->Q) + " and " +
      std::to_string(this->K) + " nuisance: use fewer conditions or no motion derivatives");
  }
}

SlidingWindowActivity::~SlidingWindowActivity() = default;

Eigen::VectorXd SlidingWindowActivity::Regressors(double t) const
{
  const TaskDesign& design = this->Settings.design;
  const bool derivatives = this->Settings.temporalDerivatives;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(this->Q);
  int column = 0;
  auto addCondition = [&](int c) {
    z[column++] = design.Response(c, t);
    if (derivatives)
    {
      z[column++] = design.ResponseDerivative(c, t);
    }
  };
  if (this->Settings.method == ActivityMethod::Glm)
  {
    for (int c = 0; c < design.ConditionCount(); ++c)
    {
      addCondition(c);
    }
    return z;
  }
  if (design.IsPeriodic())
  {
    const double w = 2.0 * Pi / design.Paradigm()->periodS;
    z.head(TemporalBasis) << std::sin(w * t), std::sin(2 * w * t), std::cos(w * t), std::cos(2 * w * t);
  }
  else
  {
    for (int c = 0; c < design.ConditionCount(); ++c)
    {
      if (this->Weights[c] != 0.0)
      {
        addCondition(c);
      }
    }
  }
  z[TemporalBasis] = design.ContrastResponse(this->Weights, t);
  return z;
}

Eigen::VectorXd SlidingWindowActivity::RegressorsWithNuisance(double t, const RealignmentParameters& motion)
{
  Eigen::VectorXd z(this->Q + this->K);
  z.head(this->Q) = this->Regressors(t);
  for (int a = 0; a < 6 && this->MotionColumns > 0; ++a)
  {
    z[this->Q + a] = motion[a];
    if (this->MotionColumns == 12)
    {
      z[this->Q + 6 + a] = this->Window.empty() ? 0.0 : motion[a] - this->PreviousMotion[a];
    }
  }
  this->PreviousMotion = motion;
  // Powers of the run's time in units of 100 s: any origin spans the same polynomials, and
  // this scale keeps a 20 min run's cube near 1.7e3 (the sums stay far from rounding).
  const double u = t / 100.0;
  for (int d = 2; this->MotionColumns + d - 2 < this->K; ++d)
  {
    z[this->Q + this->MotionColumns + d - 2] = std::pow(u, d);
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

void SlidingWindowActivity::GatherNull(const std::vector<float>& y, std::vector<float>& out) const
{
  out.assign(this->Null->SignalSize(), 0.0f);
  for (std::size_t v = 0; v < this->NoiseMaskIndex.size(); ++v)
  {
    for (int a = 0; a < this->P; ++a)
    {
      out[this->Null->SignalIndex(v, a)] = y[this->Moments->SignalIndex(this->NoiseMaskIndex[v], a)];
    }
  }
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
      const int x = static_cast<int>(i % this->Grid.dims[0]),
                y = static_cast<int>(i / this->Grid.dims[0] % this->Grid.dims[1]);
      this->MaskVoxels.push_back(i);
      this->Inside.push_back(x > 0 && y > 0 && x + 1 < this->Grid.dims[0] && y + 1 < this->Grid.dims[1]);
    }
  }
  const std::size_t step = std::max<std::size_t>(1, this->MaskVoxels.size() / Ar1VoxelSample);
  for (std::size_t c = 0; c < this->MaskVoxels.size(); c += step)
  {
    this->NoiseVoxels.push_back(this->MaskVoxels[c]);
    this->NoiseMaskIndex.push_back(c);
  }
  this->Moments = std::make_unique<SlidingWindowMoments>(this->MaskVoxels.size(), this->P, this->Q, this->K);
  const TaskDesign& design = this->Settings.design;
  if (design.IsPeriodic() && this->Settings.noiseModel == ActivitySettings::NoiseModel::OffTaskNull &&
    this->NoiseVoxels.size() >= OffTaskNull::MinimumSample)
  {
    this->Null = std::make_unique<OffTaskNull>(this->NoiseVoxels.size(), this->P, design.Paradigm()->periodS,
      this->Settings.method == ActivityMethod::Cca, this->Settings.restricted);
  }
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

void SlidingWindowActivity::AddVolume(const Volume& volume, double t, const RealignmentParameters& motion)
{
  if (!volume.GetGeometry().SameGrid(this->Grid, 1e-3) || volume.GetComponents() != 1)
  {
    throw InputError("activity: volume at t = " + std::to_string(t) + " s is not on the run's grid");
  }
  if (this->BrainMask.empty())
  {
    this->StartMask(volume);
  }
  Sample sample{ t, this->Settings.wholeRun ? Volume() : volume, this->RegressorsWithNuisance(t, motion), {}, {} };
  for (std::size_t v : this->NoiseVoxels)
  {
    sample.noiseSample.push_back(volume.Data()[v]);
  }
  if (this->Null)
  {
    sample.nullZ = this->Null->Regressors(t);
  }
  if (static_cast<int>(this->Window.size()) == this->Capacity)
  {
    const Sample& old = this->Window.front();
    this->Signals(volume, this->SignalsIn);
    this->Signals(old.volume, this->SignalsOut);
    this->Moments->Slide(t, this->SignalsIn, sample.z, old.t, this->SignalsOut, old.z);
    if (this->Null)
    {
      this->GatherNull(this->SignalsIn, this->NullIn);
      this->GatherNull(this->SignalsOut, this->NullOut);
      this->Null->Sums().Slide(t, this->NullIn, sample.nullZ, old.t, this->NullOut, old.nullZ);
    }
    this->Window.pop_front();
  }
  else
  {
    this->Signals(volume, this->SignalsIn);
    this->Moments->Accumulate(t, this->SignalsIn, sample.z, +1.0);
    if (this->Null)
    {
      this->GatherNull(this->SignalsIn, this->NullIn);
      this->Null->Sums().Accumulate(t, this->NullIn, sample.nullZ, +1.0);
    }
  }
  this->Window.push_back(std::move(sample));
  // Adding only (whole run) accumulates no cancellation: nothing to refresh.
  if (!this->Settings.wholeRun && ++this->UpdatesSinceRefresh >= this->Settings.refreshEvery)
  {
    // Adding and removing for ever accumulates rounding; rebuild from the window now and then.
    this->Moments->Clear();
    if (this->Null)
    {
      this->Null->Sums().Clear();
    }
    for (const Sample& s : this->Window)
    {
      this->Signals(s.volume, this->SignalsIn);
      this->Moments->Accumulate(s.t, this->SignalsIn, s.z, +1.0);
      if (this->Null)
      {
        this->GatherNull(this->SignalsIn, this->NullIn);
        this->Null->Sums().Accumulate(s.t, this->NullIn, s.nullZ, +1.0);
      }
    }
    this->UpdatesSinceRefresh = 0;
  }
}

std::vector<std::pair<double, float>> SlidingWindowActivity::TimeCourse(int i, int j, int k) const
{
  std::vector<std::pair<double, float>> course;
  const auto& d = this->Grid.dims;
  if (this->Settings.wholeRun || i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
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
  return this->Samples() >= this->P + this->Temporal + 2 + this->K;
}

SlidingWindowActivity::WindowDesign SlidingWindowActivity::DesignInWindow() const
{
  const int n = this->Samples();
  WindowDesign d{ Eigen::MatrixXd(n, 2 + this->K), Eigen::MatrixXd(n, this->Q) };
  for (int s = 0; s < n; ++s)
  {
    d.nuisance(s, 0) = 1.0;
    d.nuisance(s, 1) = this->Window[s].t - this->Window.front().t;
    d.nuisance.row(s).tail(this->K) = this->Window[s].z.tail(this->K).transpose();
    d.task.row(s) = this->Window[s].z.head(this->Q).transpose();
  }
  return d;
}

NoiseAutocorrelation SlidingWindowActivity::EstimateNoise(const WindowDesign& d) const
{
  // From the last NoiseEstimationSamples of the window (a whole run's noise is taken as
  // stationary: its estimate then costs the same at every length), residuals of the whole
  // model (drift, nuisance and the task, so that activation in the sampled voxels is not
  // taken for noise), to lag a quarter of those samples, at most NoiseLags.
  const int n = this->Samples(), used = std::min(n, NoiseEstimationSamples), first = n - used;
  const std::size_t m = this->NoiseVoxels.size();
  Eigen::MatrixXd series(used, m), design(used, d.nuisance.cols() + d.task.cols());
  for (int s = 0; s < used; ++s)
  {
    const std::vector<float>& y = this->Window[first + s].noiseSample;
    for (std::size_t v = 0; v < m; ++v)
    {
      series(s, static_cast<Eigen::Index>(v)) = y[v];
    }
  }
  design << d.nuisance.bottomRows(used), d.task.bottomRows(used);
  return NoiseAutocorrelation::FromResiduals(series, design, std::min(NoiseLags, used / 4));
}

namespace
{
// The first `temporal` columns of the residualised regressors that vary in the window.
std::vector<int> VaryingColumns(const Eigen::MatrixXd& zr, int temporal)
{
  std::vector<int> columns;
  const double largest = zr.leftCols(temporal).colwise().squaredNorm().maxCoeff();
  for (int c = 0; c < temporal; ++c)
  {
    if (zr.col(c).squaredNorm() > RestrictedCca::RelativeVarianceFloor * largest)
    {
      columns.push_back(c);
    }
  }
  return columns;
}
} // namespace

void SlidingWindowActivity::CorrectForNoise(
  const WindowDesign& d, const NoiseAutocorrelation& noise, ActivityMap& map) const
{
  // CCA: a correlation with the temporal columns x (residualised on drift and nuisance, R_N)
  // has variance inflation(x) / tr(R_N V) under the noise: Bartlett's test gets that many
  // effective samples, plus the 2 of the drift its N counts (white noise: N - nuisance).
  // GLM: the contrast's estimate is w'y; var = sigma^2 w'Vw, and the residual sum of squares
  // has expectation sigma^2 tr(R V) (R: the whole design's residual-forming matrix), so the
  // OLS t is scaled by sqrt(w'w tr(R V) / ((n - rank) w'Vw)) and has Satterthwaite's dof.
  const Eigen::MatrixXd nuisanceBasis = ColumnBasis(d.nuisance);
  const Eigen::MatrixXd taskResidual = d.task - nuisanceBasis * (nuisanceBasis.transpose() * d.task);
  const double nuisanceTrace = noise.ResidualTrace(nuisanceBasis);
  map.noiseAr1 = noise.MaxLag() > 0 ? noise.Lags()[1] : 0.0;
  if (this->Settings.method == ActivityMethod::Cca)
  {
    const std::vector<int> columns = VaryingColumns(taskResidual, this->Temporal);
    const double inflation = columns.empty() ? 1.0 : noise.VarianceInflation(taskResidual(Eigen::all, columns));
    map.effectiveSamples = nuisanceTrace / inflation + 2.0;
    return;
  }
  Eigen::MatrixXd design(map.samples, d.nuisance.cols() + d.task.cols());
  design << d.nuisance, d.task;
  Eigen::VectorXd contrast = Eigen::VectorXd::Zero(design.cols());
  contrast.tail(this->Q) = this->GlmContrast;
  const Eigen::VectorXd w = design.completeOrthogonalDecomposition().pseudoInverse().transpose() * contrast;
  const Eigen::MatrixXd basis = ColumnBasis(design);
  const double ww = w.squaredNorm(), wvw = w.dot(noise.Apply(w).col(0));
  const double residualTrace = noise.ResidualTrace(basis), residualDof = map.samples - basis.cols();
  if (!(ww > 0.0) || !(wvw > 0.0) || !(residualDof > 0.0))
  {
    return; // not estimable: ComputeGlm leaves the map at 0
  }
  map.effectiveSamples = nuisanceTrace * ww / wvw + 2.0;
  map.tScale = std::sqrt(ww * residualTrace / (residualDof * wvw));
  map.tDof = residualTrace * residualTrace / noise.ResidualTraceOfSquare(basis);
}

ActivityMap SlidingWindowActivity::StartMap(bool pvalues) const
{
  ActivityMap map;
  map.value = Volume(this->Grid);
  map.pvalue = Volume(this->Grid);
  std::fill(map.pvalue.Data().begin(), map.pvalue.Data().end(), 1.0f);
  map.samples = this->Samples();
  if (!this->Ready())
  {
    return map;
  }
  const double calibrated = this->Null && pvalues ? this->Null->EffectiveSamples() : 0.0;
  if (calibrated > 0.0)
  {
    // The off-task null's samples, taken as Bartlett's N less the nuisance (as before the
    // sandwich), for both methods.
    const int nuisance = static_cast<int>(ColumnBasis(this->DesignInWindow().nuisance).cols()) - 2;
    map.offTaskCalibrated = true;
    map.effectiveSamples = calibrated - nuisance;
    map.tScale = std::sqrt(calibrated / map.samples);
    map.tDof = calibrated - 2.0 - this->Q - nuisance;
    return map;
  }
  const WindowDesign design = this->DesignInWindow();
  this->CorrectForNoise(design, this->EstimateNoise(design), map);
  return map;
}

ActivityMap SlidingWindowActivity::Compute(const MapRequest& request) const
{
  ActivityMap map = this->StartMap(request.pvalues || request.exactBelowP < 1.0);
  if (!this->Ready())
  {
    return map;
  }
  map.nuisanceRank = this->K > 0 ? this->Moments->PrepareDetrend().rank : 0;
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
  const Eigen::MatrixXd czz = this->Moments->RegressorCovariance();
  // The temporal columns that vary in the window: a condition with no event in it (or none
  // whose response reaches it) is left out, not allowed to make the basis singular.
  std::vector<int> columns;
  for (int c = 0; c < this->Temporal; ++c)
  {
    if (czz(c, c) > RestrictedCca::RelativeVarianceFloor * czz.diagonal().head(this->Temporal).maxCoeff())
    {
      columns.push_back(c);
    }
  }
  if (columns.empty())
  {
    return;
  }
  const Eigen::MatrixXd cxx = czz(columns, columns);
  const RestrictedCca solver(cxx);
  if (!solver.Valid())
  {
    return;
  }
  MapRequest exact = request;
  if (request.exactBelowP < 1.0)
  {
    exact.exactFrom = std::min(request.exactFrom,
      CcaRhoReaching(request.exactBelowP, 1, static_cast<int>(columns.size()), map.effectiveSamples));
  }
  map.exactFrom = exact.exactFrom;
  CcaBlockTask task{ exact, this->Moments->PrepareDetrend(), {}, static_cast<int>(columns.size()), map };
  for (auto& row : task.whitening) // rows and columns of the columns left out stay 0
  {
    std::fill(std::begin(row), std::end(row), 0.0);
  }
  for (std::size_t r = 0; r < columns.size(); ++r)
  {
    for (std::size_t c = 0; c < columns.size(); ++c)
    {
      task.whitening[columns[r]][columns[c]] = solver.Whitening()(r, c);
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
    const bool below = p > 1 &&
      (boundsOnly || (block.state[lane] == CcaBoundBlock::Bounded && block.bound[lane] < task.request.exactFrom));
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

void SlidingWindowActivity::Store(
  const CcaBlockTask& task, const CcaSolution& s, const double* cyz, std::size_t c) const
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
      static_cast<float>(CcaPValue(s.rho, FiltersUsed(s), task.temporalColumns, task.map.effectiveSamples));
  }
}

namespace
{
// Moore-Penrose inverse of a symmetric positive semi-definite matrix (regressors that do not
// vary in the window, or repeat others, get no weight), and its rank.
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& m, int& rank)
{
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
  const Eigen::VectorXd& values = eigen.eigenvalues();
  const double floor = RestrictedCca::RelativeVarianceFloor * std::max(0.0, values.maxCoeff());
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(values.size());
  rank = 0;
  for (int i = 0; i < values.size(); ++i)
  {
    if (values[i] > floor && values[i] > 0.0)
    {
      inverse[i] = 1.0 / values[i];
      ++rank;
    }
  }
  return eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
}
} // namespace

void SlidingWindowActivity::ComputeGlm(bool pvalues, ActivityMap& map) const
{
  // With the detrended covariances (divided by N): beta = Czz^+ Czy, the contrast's effect
  // c' beta, its variance sigma^2 c' Czz^+ c / N, sigma^2 the residual variance over
  // N - 2 - rank degrees of freedom (constant, drift and the regressors), less the nuisance's.
  int rank = 0;
  const Eigen::MatrixXd czzInverse = PseudoInverse(this->Moments->RegressorCovariance(), rank);
  rank += map.nuisanceRank;
  const Eigen::VectorXd g = czzInverse * this->GlmContrast;
  const double cvc = this->GlmContrast.dot(g);
  const double n = map.samples, residualDof = n - 2.0 - rank;
  if (!(cvc > 0.0) || !(residualDof > 0.0))
  {
    return; // the contrast is not estimable in this window (no event of its conditions)
  }
  const int q = this->Q;
  const SlidingWindowMoments::Detrend detrend = this->Moments->PrepareDetrend();
  constexpr int L = SlidingWindowMoments::Lanes;
  vtkSMPTools::For(0, static_cast<vtkIdType>(this->Moments->Blocks()), [&](vtkIdType begin, vtkIdType end) {
    double cyy[L], cyz[SlidingWindowMoments::MaxSize * L];
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, SlidingWindowMoments::MaxSize, 1> covariance(q);
    for (vtkIdType b = begin; b < end; ++b)
    {
      this->Moments->BlockCovariance(b, detrend, cyy, cyz);
      for (int lane = 0; lane < L; ++lane)
      {
        const std::size_t c = static_cast<std::size_t>(b) * L + lane;
        const double var = cyy[lane];
        if (c >= this->MaskVoxels.size() || !(var > 0.0))
        {
          continue;
        }
        for (int r = 0; r < q; ++r)
        {
          covariance[r] = cyz[r * L + lane];
        }
        const double effect = g.dot(covariance);
        const double explained = covariance.dot(czzInverse * covariance);
        const double residual = std::max(var - explained, 1e-300 * var) * n / residualDof;
        const double t = effect / std::sqrt(residual * cvc / n) * map.tScale;
        const std::size_t voxel = this->MaskVoxels[c];
        map.value.Data()[voxel] = static_cast<float>(t);
        if (pvalues)
        {
          map.pvalue.Data()[voxel] = static_cast<float>(TPValue(t, map.tDof));
        }
      }
    }
  });
}

namespace
{
// The reference's steps, straight from the definitions on the window's own series.

// Removes the least-squares fit on the window's [1, t] and nuisance from series (columns of
// n rows); Rank() counts the independent columns of that fit.
class DriftResidualiser
{
public:
  explicit DriftResidualiser(const Eigen::MatrixXd& drift)
    : Drift(drift)
    , Qr(drift.colPivHouseholderQr())
  {
  }
  Eigen::MatrixXd operator()(const Eigen::MatrixXd& m) const { return m - this->Drift * this->Qr.solve(m); }
  int Rank() const { return static_cast<int>(this->Qr.rank()); }

private:
  const Eigen::MatrixXd& Drift;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> Qr;
};

// One voxel's value and p-value in the map.
struct VoxelStatistic
{
  float value;
  float pvalue;
};

// CCA of the voxel's residualised signals yr (n x p) against the residualised temporal
// columns x, covariances / N; the sign says whether the canonical signal rises with the
// residualised expected response. Nothing where rho is 0.
std::optional<VoxelStatistic> CcaOfVoxel(const Eigen::MatrixXd& x, const Eigen::MatrixXd& yr,
  const Eigen::VectorXd& response, bool restricted, double effectiveSamples)
{
  const int n = static_cast<int>(x.rows());
  const CcaSolution s =
    RestrictedCca::Reference(x.transpose() * x / n, yr.transpose() * yr / n, yr.transpose() * x / n, restricted);
  if (s.rho <= 0.0)
  {
    return std::nullopt;
  }
  const double towardTask = (yr * s.wy.head(yr.cols())).dot(response);
  return VoxelStatistic{ static_cast<float>(towardTask >= 0.0 ? s.rho : -s.rho),
    static_cast<float>(CcaPValue(s.rho, FiltersUsed(s), static_cast<int>(x.cols()), effectiveSamples)) };
}

// Least squares of the voxel's series y on [1, t, z] (minimum-norm where z is rank
// deficient); the t of the contrast (over z), corrected to the effective samples. Nothing
// where the contrast is not estimable.
std::optional<VoxelStatistic> GlmOfVoxel(const Eigen::MatrixXd& drift, const Eigen::MatrixXd& z,
  const Eigen::VectorXd& y, const Eigen::VectorXd& contrastOverZ, const ActivityMap& noise)
{
  const int n = static_cast<int>(z.rows()), q = static_cast<int>(z.cols()), d = static_cast<int>(drift.cols());
  Eigen::MatrixXd design(n, d + q);
  design << drift, z;
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> fit(design);
  const Eigen::VectorXd coefficients = fit.solve(y);
  const Eigen::VectorXd residual = y - design * coefficients;
  const double dof = n - fit.rank();
  Eigen::VectorXd contrast = Eigen::VectorXd::Zero(d + q);
  contrast.tail(q) = contrastOverZ;
  const Eigen::MatrixXd gram = (design.transpose() * design).completeOrthogonalDecomposition().pseudoInverse();
  const double varEffect = residual.squaredNorm() / dof * contrast.dot(gram * contrast);
  if (!(varEffect > 0.0) || !(dof > 0.0))
  {
    return std::nullopt;
  }
  const double t = contrast.dot(coefficients) / std::sqrt(varEffect) * noise.tScale;
  return VoxelStatistic{ static_cast<float>(t), static_cast<float>(TPValue(t, noise.tDof)) };
}
} // namespace

ActivityMap SlidingWindowActivity::ComputeReference() const
{
  if (this->Settings.wholeRun)
  {
    throw std::logic_error("SlidingWindowActivity::ComputeReference: a whole-run window keeps no volumes");
  }
  ActivityMap map = this->StartMap(true);
  if (!this->Ready())
  {
    return map;
  }
  const int n = map.samples, p = this->P;
  const bool cca = this->Settings.method == ActivityMethod::Cca;
  // Direct: residualise every series on [1, t] and the nuisance in the window, then
  // covariances / N.
  const WindowDesign design = this->DesignInWindow();
  const Eigen::MatrixXd &drift = design.nuisance, &z = design.task;
  std::vector<std::vector<float>> signals(this->Window.size());
  for (int s = 0; s < n; ++s)
  {
    this->Signals(this->Window[s].volume, signals[s]);
  }
  const DriftResidualiser residualise(drift);
  const Eigen::MatrixXd zr = residualise(z);
  // CCA: the temporal columns that vary in the window.
  const std::vector<int> columns = VaryingColumns(zr, this->Temporal);
  const Eigen::MatrixXd x = zr(Eigen::all, columns);
  for (std::size_t c = 0; c < this->MaskVoxels.size(); ++c)
  {
    Eigen::MatrixXd y(n, p);
    for (int s = 0; s < n; ++s)
    {
      for (int a = 0; a < p; ++a)
      {
        y(s, a) = signals[s][this->Moments->SignalIndex(c, a)];
      }
    }
    std::optional<VoxelStatistic> statistic;
    if (cca && !columns.empty())
    {
      statistic = CcaOfVoxel(x, residualise(y), zr.col(TemporalBasis), this->Settings.restricted, map.effectiveSamples);
    }
    else if (!cca)
    {
      statistic = GlmOfVoxel(drift, z, y.col(0), this->GlmContrast, map);
    }
    if (statistic)
    {
      map.value.Data()[this->MaskVoxels[c]] = statistic->value;
      map.pvalue.Data()[this->MaskVoxels[c]] = statistic->pvalue;
    }
  }
  return map;
}

} // namespace neuroglow
