#include "ShearedRayLao.h"

#include "InputError.h"

#include <vtkSMPThreadLocal.h>
#include <vtkSMPTools.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>

namespace neuroglow
{
namespace
{

/// One direction's sweep through a box of the grid, and how it discretises [a, R].
struct Sweep
{
  int lateral[2] = { 0, 1 }; // the sheared axes
  int sweep = 2;             // the axis advanced one slice per step
  int sign = 1;              // +1: slices in increasing index order
  double sigma[2] = { 0.0, 0.0 }; // sideways shift per step, voxels
  double slice = 1.0;        // mm per slice along the ray
  int substeps = 1;          // steps per slice
  double h = 1.0;            // mm per step
  int offsetWhole = 0;       // whole steps to an interval's representative sample
  double offsetFrac = 0.0;   // and the fraction of a step beyond
  int full = 0;              // whole intervals of length h inside [a, R]
  double rest = 0.0;         // length of the last, partial interval, mm
  double referenceStep = 1.0; // D
  Eigen::Vector3d indexPerMm = Eigen::Vector3d::Zero();

  /// What the reference's steps of D sum to over an interval of `length` mm at extinction
  /// tau: D (1 - exp(-tau L)) / (1 - exp(-tau D)); L / D steps when clear.
  double Weight(double tau, double length) const
  {
    if (tau * this->referenceStep < 1e-12)
    {
      return length;
    }
    return this->referenceStep * std::expm1(-tau * length) / std::expm1(-tau * this->referenceStep);
  }

  // exp(-tau h), Weight(tau, h) and Weight(tau, rest) tabulated over [0, max tau], one node's
  // three values side by side (one cache line per lookup), linear between nodes (relative
  // error below 1e-6), so a step costs no exponential.
  double tableStep = 1.0, inverseTableStep = 1.0;
  std::vector<std::array<double, 4>> table;

  void Tabulate(double maxTau)
  {
    const int nodes = 2048;
    this->tableStep = std::max(maxTau, 1e-6) / (nodes - 1);
    this->inverseTableStep = 1.0 / this->tableStep;
    this->table.resize(nodes + 1);
    for (int n = 0; n <= nodes; ++n)
    {
      const double tau = n * this->tableStep;
      this->table[n] = { { std::exp(-tau * this->h), this->Weight(tau, this->h),
        this->rest > 0.0 ? this->Weight(tau, this->rest) : 0.0, 0.0 } };
    }
  }
  /// decay, weight and partial-interval weight at extinction tau.
  void Lookup(double tau, double& decay, double& weight, double& restWeight) const
  {
    const double x = std::max(tau * this->inverseTableStep, 0.0);
    const auto i = std::min(static_cast<std::size_t>(x), this->table.size() - 2);
    const double f = x - i;
    const auto& a = this->table[i];
    const auto& b = this->table[i + 1];
    decay = a[0] + f * (b[0] - a[0]);
    weight = a[1] + f * (b[1] - a[1]);
    restWeight = a[2] + f * (b[2] - a[2]);
  }
};

/// The sweep of direction `world` (RAS unit vector); call Tabulate before integrating.
Sweep MakeSweep(const Eigen::Vector3d& world, const Geometry& g, const LaoSettings& s)
{
  Sweep w;
  w.indexPerMm = g.WorldToIndex().topLeftCorner<3, 3>() * world;
  const Eigen::Vector3d& u = w.indexPerMm;
  u.cwiseAbs().maxCoeff(&w.sweep);
  w.lateral[0] = w.sweep == 0 ? 1 : 0;
  w.lateral[1] = w.sweep == 2 ? 1 : 2;
  w.sign = u[w.sweep] > 0 ? 1 : -1;
  for (int l = 0; l < 2; ++l)
  {
    w.sigma[l] = u[w.lateral[l]] / std::abs(u[w.sweep]);
  }
  w.slice = 1.0 / std::abs(u[w.sweep]);
  w.substeps = s.sweepStepMm > 0.0 ? std::max(1, static_cast<int>(std::lround(w.slice / s.sweepStepMm))) : 1;
  w.h = w.slice / w.substeps;
  // Each interval [a + m h, a + (m+1) h] is represented by the field at the centroid of the
  // reference's samples inside it, a + m h + (h - D) / 2 (its start when h <= D).
  const double offset = (s.offsetMm + 0.5 * std::max(0.0, w.h - s.StepMm())) / w.h;
  w.offsetWhole = static_cast<int>(std::floor(offset));
  w.offsetFrac = offset - w.offsetWhole;
  const double window = s.radiusMm - s.offsetMm;
  w.full = static_cast<int>(std::floor(window / w.h + 1e-9));
  w.rest = std::max(0.0, window - w.full * w.h);
  w.referenceStep = s.StepMm();
  return w;
}

/// Indices m in [0, count) where lo <= start + steps[m] <= hi, for monotone `steps`.
std::pair<int, int> StepsWithin(const std::vector<int>& steps, int count, int start, int lo, int hi)
{
  const auto begin = steps.begin(), end = steps.begin() + count;
  std::vector<int>::const_iterator first, last;
  if (count == 0 || steps[count - 1] >= steps[0])
  {
    first = std::lower_bound(begin, end, lo - start);
    last = std::upper_bound(begin, end, hi - start);
  }
  else
  {
    first = std::lower_bound(begin, end, hi - start, std::greater<int>());
    last = std::upper_bound(begin, end, lo - start, std::greater<int>());
  }
  return { static_cast<int>(first - begin), static_cast<int>(last - begin) - 1 };
}

/// A box of the volume seen along one sweep: lateral sizes n0, n1 and slices, with strides.
struct SweptBox
{
  int n0 = 0, n1 = 0, slices = 0;
  std::size_t stride0 = 0, stride1 = 0, strideSweep = 0, base = 0;

  SweptBox(const Geometry& g, const IndexBox& box, const Sweep& w)
  {
    const std::size_t strides[3] = { 1, static_cast<std::size_t>(g.dims[0]),
      static_cast<std::size_t>(g.dims[0]) * g.dims[1] };
    this->n0 = box.hi[w.lateral[0]] - box.lo[w.lateral[0]] + 1;
    this->n1 = box.hi[w.lateral[1]] - box.lo[w.lateral[1]] + 1;
    this->slices = box.hi[w.sweep] - box.lo[w.sweep] + 1;
    this->stride0 = strides[w.lateral[0]];
    this->stride1 = strides[w.lateral[1]];
    this->strideSweep = strides[w.sweep];
    this->base = box.lo[0] * strides[0] + box.lo[1] * strides[1] + box.lo[2] * strides[2];
  }
  std::size_t Voxel(int i, int j, int k) const
  {
    return this->base + i * this->stride0 + j * this->stride1 + k * this->strideSweep;
  }
};

/// Where the sheared lines of one sweep run. Step t = m q + r lies r/q of the way from slice m
/// to m + 1; a line starting at lateral (x0, y0) is at (x0 + whole + frac) after t steps.
/// Steps count from the grid's first slice, not the box's, so a box sweeps the very lines
/// (and samples) the whole grid would. Results are kept per slice in a grid of cells: in
/// slice m, line points sit at lateral n + frac for n = -1 .. n0 - 1 (and likewise across).
struct ShearedLines
{
  int slices = 0, q = 1, steps = 0, sign = 1;
  std::vector<int> whole[2];     // per step
  std::vector<double> frac[2];   // per step
  std::vector<int> sliceWhole[2]; // per slice
  std::vector<int> stepSlice;     // slice m of step t
  std::vector<double> stepBetween; // fraction of the way to slice m + 1
  int lo0 = 0, hi0 = -1, lo1 = 0, hi1 = -1, lines0 = 0, lines1 = 0; // line starts
  int cells0 = 0, cells1 = 0;     // result grid per slice

  ShearedLines(const Sweep& w, const SweptBox& b, const IndexBox& box, const Geometry& g)
    : slices(b.slices)
    , q(w.substeps)
    , steps(b.slices * w.substeps)
    , sign(w.sign)
  {
    const int phase = w.sign > 0 ? box.lo[w.sweep] : g.dims[w.sweep] - 1 - box.hi[w.sweep];
    for (int l = 0; l < 2; ++l)
    {
      this->whole[l].resize(this->steps);
      this->frac[l].resize(this->steps);
      this->sliceWhole[l].resize(this->slices);
      const double origin = std::floor(phase * w.sigma[l]);
      for (int t = 0; t < this->steps; ++t)
      {
        const double x = (phase + static_cast<double>(t) / this->q) * w.sigma[l];
        const double f = std::floor(x);
        this->whole[l][t] = static_cast<int>(f - origin);
        this->frac[l][t] = x - f;
      }
      for (int m = 0; m < this->slices; ++m)
      {
        this->sliceWhole[l][m] = this->whole[l][m * this->q];
      }
    }
    this->stepSlice.resize(this->steps);
    this->stepBetween.resize(this->steps);
    for (int t = 0; t < this->steps; ++t)
    {
      this->stepSlice[t] = t / this->q;
      this->stepBetween[t] = static_cast<double>(t % this->q) / this->q;
    }
    this->lo0 = -1 - std::max(this->sliceWhole[0].front(), this->sliceWhole[0].back());
    this->hi0 = b.n0 - 1 - std::min(this->sliceWhole[0].front(), this->sliceWhole[0].back());
    this->lo1 = -1 - std::max(this->sliceWhole[1].front(), this->sliceWhole[1].back());
    this->hi1 = b.n1 - 1 - std::min(this->sliceWhole[1].front(), this->sliceWhole[1].back());
    this->lines0 = this->hi0 - this->lo0 + 1;
    this->lines1 = this->hi1 - this->lo1 + 1;
    this->cells0 = b.n0 + 1;
    this->cells1 = b.n1 + 1;
  }
  int SliceOf(int m) const { return this->sign > 0 ? m : this->slices - 1 - m; }
  std::size_t LineIndex(int x0, int y0) const
  {
    return static_cast<std::size_t>(y0 - this->lo1) * this->lines0 + (x0 - this->lo0);
  }
  /// Slices [first, last] in which line (x0, y0) has result cells (empty if first > last).
  std::pair<int, int> SliceRange(int x0, int y0) const
  {
    const auto r0 = StepsWithin(this->sliceWhole[0], this->slices, x0, -1, this->cells0 - 2);
    const auto r1 = StepsWithin(this->sliceWhole[1], this->slices, y0, -1, this->cells1 - 2);
    return { std::max(r0.first, r1.first), std::min(r0.second, r1.second) };
  }
  std::size_t Cell(int m, int x0, int y0) const
  {
    return (static_cast<std::size_t>(m) * this->cells1 + (y0 + this->sliceWhole[1][m] + 1)) * this->cells0 +
      (x0 + this->sliceWhole[0][m] + 1);
  }
};

/// The samples of a tile of neighbouring lines, each line's run of steps (zero-padded) side
/// by side.
struct TileSamples
{
  struct Line
  {
    int x0, y0, mFirst, mLast, tFirst;
    std::size_t count, offset; // steps; where its samples start (times the channel count)
  };
  std::vector<Line> lines;
  std::vector<double> tau, emission; // emission: per line, its 3 channels one after another
};

/// One line's work arrays.
struct LineBuffers
{
  std::vector<double> prefix, suffix, decay, weight, restWeight, reversed, reversedEmission;
  std::vector<double> source[3];
};

/// Buffers kept across the directions of one call (no allocation, no page faults per
/// direction).
struct SweepWorkspace
{
  std::vector<float> result;
  vtkSMPThreadLocal<LineBuffers> lines;
  vtkSMPThreadLocal<TileSamples> tiles;
};

constexpr int TileWidth = 32, TileHeight = 4;

/// Each interval's representative value (linear between the line's points); zero beyond.
void IntervalValues(const Sweep& w, const double* points, std::size_t count, std::vector<double>& values)
{
  const double f = w.offsetFrac;
  for (std::size_t u = 0; u < values.size(); ++u)
  {
    const std::size_t p = u + w.offsetWhole;
    values[u] = p + 1 < count ? (1.0 - f) * points[p] + f * points[p + 1] : 0.0;
  }
}

/// Bilinear value of component c in slice k at lateral position (i + fi, j + fj); zero off
/// the box (beyond its last voxel centre, as the reference's trilinear sampling).
template <int Components>
double SampleSlice(const float* data, const SweptBox& b, int k, int i, double fi, int j, double fj, int c)
{
  if (i < 0 || j < 0 || i > b.n0 - 1 || j > b.n1 - 1 || (i == b.n0 - 1 && fi > 0.0) ||
    (j == b.n1 - 1 && fj > 0.0))
  {
    return 0.0;
  }
  const int i1 = std::min(i + 1, b.n0 - 1), j1 = std::min(j + 1, b.n1 - 1);
  auto at = [&](int x, int y) { return static_cast<double>(data[Components * b.Voxel(x, y, k) + c]); };
  return (1.0 - fj) * ((1.0 - fi) * at(i, j) + fi * at(i1, j)) + fj * ((1.0 - fi) * at(i, j1) + fi * at(i1, j1));
}

/// The field at step t of line (x0, y0): bilinear in a slice, linear between slices (the
/// reference's trilinear sampling there); zero beyond the box. The careful version for the
/// box's edges.
template <int Components>
double SampleStep(const float* data, int c, const SweptBox& b, const ShearedLines& lines, int x0, int y0, int t)
{
  const int m = lines.stepSlice[t];
  const int i = x0 + lines.whole[0][t], j = y0 + lines.whole[1][t];
  const double fi = lines.frac[0][t], fj = lines.frac[1][t];
  const double v = SampleSlice<Components>(data, b, lines.SliceOf(m), i, fi, j, fj, c);
  const double f = lines.stepBetween[t];
  if (f == 0.0)
  {
    return v;
  }
  if (m + 1 >= lines.slices)
  {
    return 0.0;
  }
  return (1.0 - f) * v + f * SampleSlice<Components>(data, b, lines.SliceOf(m + 1), i, fi, j, fj, c);
}

/// The lines that sample an emitting voxel (a sample at step t reads cells n, n + 1 of slices
/// m(t) and m(t) + 1).
std::vector<char> MarkEmittingLines(const std::vector<Eigen::Vector3i>& emitters, const IndexBox& box,
  const Sweep& w, const ShearedLines& lines)
{
  std::vector<char> active(static_cast<std::size_t>(lines.lines0) * lines.lines1, 0);
  for (const Eigen::Vector3i& v : emitters)
  {
    if (!box.Contains(v[0], v[1], v[2]))
    {
      continue;
    }
    const Eigen::Vector3i rel = v - Eigen::Vector3i(box.lo[0], box.lo[1], box.lo[2]);
    const int i = rel[w.lateral[0]], j = rel[w.lateral[1]];
    const int m = lines.SliceOf(rel[w.sweep]); // SliceOf is its own inverse
    const int q = lines.q;
    for (int t = std::max(0, (m - 1) * q + 1); t <= std::min(lines.steps - 1, m * q + q - 1); ++t)
    {
      for (int d = 0; d < 4; ++d)
      {
        const int x0 = i - (d & 1) - lines.whole[0][t], y0 = j - (d >> 1) - lines.whole[1][t];
        if (x0 >= lines.lo0 && x0 <= lines.hi0 && y0 >= lines.lo1 && y0 <= lines.hi1)
        {
          active[lines.LineIndex(x0, y0)] = 1;
        }
      }
    }
  }
  return active;
}

/// Collects the lines of tile `index` (those with result cells, and if `active` is given only
/// the active ones) and gathers their samples slice by slice: the lines of a tile cross each
/// slice close together, so the reads stay in cache. Interior samples share one set of
/// bilinear weights per step: four loads per slice.
template <int Channels>
void GatherTile(int index, const ShearedLines& lines, const SweptBox& b, const float* tauData,
  const float* emissionData, const std::vector<char>& active, int pad, TileSamples& tile)
{
  tile.lines.clear();
  std::size_t size = 0;
  int tMin = lines.steps, tMax = -1;
  const int tiles0 = (lines.lines0 + TileWidth - 1) / TileWidth;
  const int tx = index % tiles0, ty = index / tiles0;
  for (int dy = 0; dy < TileHeight; ++dy)
  {
    for (int dx = 0; dx < TileWidth; ++dx)
    {
      const int x0 = lines.lo0 + tx * TileWidth + dx, y0 = lines.lo1 + ty * TileHeight + dy;
      if (x0 > lines.hi0 || y0 > lines.hi1 || (!active.empty() && !active[lines.LineIndex(x0, y0)]))
      {
        continue;
      }
      const auto range = lines.SliceRange(x0, y0);
      if (range.first > range.second)
      {
        continue;
      }
      // Steps from slice mFirst to the last step before slice mLast + 1.
      TileSamples::Line l{ x0, y0, range.first, range.second, range.first * lines.q, 0, size };
      l.count = std::min(lines.steps, (range.second + 1) * lines.q) - l.tFirst;
      size += (l.count + pad + 1) * Channels;
      tMin = std::min(tMin, l.tFirst);
      tMax = std::max(tMax, l.tFirst + static_cast<int>(l.count) - 1);
      tile.lines.push_back(l);
    }
  }
  // Every line's steps are written below; only its padding needs zeros.
  tile.tau.resize(size / Channels);
  tile.emission.resize(Channels == 3 ? size : 0);
  for (const auto& l : tile.lines)
  {
    std::fill_n(tile.tau.begin() + l.offset / Channels + l.count, pad + 1, 0.0);
    for (int c = 0; Channels == 3 && c < 3; ++c)
    {
      std::fill_n(tile.emission.begin() + l.offset + c * (l.count + pad + 1) + l.count, pad + 1, 0.0);
    }
  }
  for (int t = tMin; t <= tMax; ++t)
  {
    const int m = lines.stepSlice[t];
    const double between = lines.stepBetween[t];
    const bool twoSlices = between > 0.0 && m + 1 < lines.slices;
    const double fi = lines.frac[0][t], fj = lines.frac[1][t];
    const double w00 = (1.0 - fi) * (1.0 - fj), w10 = fi * (1.0 - fj), w01 = (1.0 - fi) * fj, w11 = fi * fj;
    const std::size_t slice0 = b.Voxel(0, 0, lines.SliceOf(m));
    const std::size_t slice1 = twoSlices ? b.Voxel(0, 0, lines.SliceOf(m + 1)) : 0;
    // Trilinear at an interior point; `components` interleaved values per voxel.
    auto trilinear = [&](const float* data, int components, std::size_t lateral) {
      const std::size_t s0 = components * b.stride0, s1 = components * b.stride1;
      auto bilinear = [&](std::size_t at) {
        const float* p = data + components * at;
        return w00 * p[0] + w10 * p[s0] + w01 * p[s1] + w11 * p[s0 + s1];
      };
      const double v = bilinear(slice0 + lateral);
      if (between == 0.0)
      {
        return v;
      }
      return twoSlices ? (1.0 - between) * v + between * bilinear(slice1 + lateral) : 0.0;
    };
    for (const auto& l : tile.lines)
    {
      if (t < l.tFirst || t >= l.tFirst + static_cast<int>(l.count))
      {
        continue;
      }
      const int i = l.x0 + lines.whole[0][t], j = l.y0 + lines.whole[1][t];
      const std::size_t step = t - l.tFirst, run = l.count + pad + 1;
      const bool interior = i >= 0 && j >= 0 && i < b.n0 - 1 && j < b.n1 - 1;
      const std::size_t lateral = interior ? i * b.stride0 + j * b.stride1 : 0;
      tile.tau[l.offset / Channels + step] =
        interior ? trilinear(tauData, 1, lateral) : SampleStep<1>(tauData, 0, b, lines, l.x0, l.y0, t);
      for (int c = 0; Channels == 3 && c < 3; ++c)
      {
        tile.emission[l.offset + c * run + step] = interior ? trilinear(emissionData + c, 3, lateral)
                                                            : SampleStep<3>(emissionData, c, b, lines, l.x0, l.y0, t);
      }
    }
  }
}

/// The backward pass of one line (see the header) over points [bottom, top) of `count`
/// samples (zero-padded by `pad`): keep(p, values) receives each point's window sums, one per
/// channel (AL not yet normalised). For emission, buf.source holds the interval values.
template <int Channels, typename Keep>
void BackwardPass(const double* centres, std::size_t count, int pad, std::size_t bottom, std::size_t top,
  const Sweep& w, LineBuffers& buf, Keep&& keep)
{
  const std::size_t total = count + pad, points = total + 1;
  for (auto* v : { &buf.prefix, &buf.suffix, &buf.decay, &buf.weight, &buf.restWeight })
  {
    v->resize(points); // every element read below is written first
  }
  // Interval values, their decay and weights, and the block-wise prefix products of the
  // decay, in one pass. T(p+1, p+full) is the product of decay over the full - 1 intervals
  // between: block-wise prefix and suffix products (blocks of that length), two per window,
  // no division and no exponential of a long sum.
  const std::size_t span = std::max(w.full - 1, 0);
  for (std::size_t u = 0, r = 0; u < total; ++u)
  {
    const std::size_t at = u + w.offsetWhole;
    const double t = at + 1 < points ? (1.0 - w.offsetFrac) * centres[at] + w.offsetFrac * centres[at + 1] : 0.0;
    w.Lookup(t, buf.decay[u], buf.weight[u], buf.restWeight[u]);
    if (span > 0)
    {
      buf.prefix[u] = r == 0 ? buf.decay[u] : buf.prefix[u - 1] * buf.decay[u];
      r = r + 1 == span ? 0 : r + 1;
    }
  }
  // The suffix products beyond `top` now; those below it inside the backward loop, one step
  // behind their use.
  if (span > 0)
  {
    std::size_t r = (total - 1) % span; // position of u within its block
    for (std::size_t u = total; u-- > top; r = r == 0 ? span - 1 : r - 1)
    {
      buf.suffix[u] = r + 1 == span || u + 1 == total ? buf.decay[u] : buf.suffix[u + 1] * buf.decay[u];
    }
  }
  // F = sum_{u=p}^{p+full-1} src_u g_u T(p, u); beyond `top` all is clear (the AL window
  // fully lit) and, for emission, dark.
  double F[Channels], value[Channels];
  for (int c = 0; c < Channels; ++c)
  {
    F[c] = Channels == 1 ? w.full * w.h : 0.0;
  }
  std::size_t block = span > 0 ? top % span : 0; // (p + 1) % span
  for (std::size_t p = top; p-- > bottom; block = block == 0 ? (span > 0 ? span - 1 : 0) : block - 1)
  {
    const std::size_t end = p + w.full; // the partial interval
    double tailT = 1.0;                 // T(p, end)
    if (w.full > 0)
    {
      const double nextT = span == 0 ? 1.0
        : block == 0                  ? buf.suffix[p + 1]
                                      : buf.suffix[p + 1] * buf.prefix[p + span]; // T(p+1, end)
      for (int c = 0; c < Channels; ++c)
      {
        const double src = Channels == 1 ? 1.0 : buf.source[c][p];
        const double srcEnd = Channels == 1 ? 1.0 : buf.source[c][end];
        F[c] = src * buf.weight[p] + buf.decay[p] * (F[c] - srcEnd * buf.weight[end] * nextT);
      }
      tailT = buf.decay[p] * nextT;
    }
    if (span > 0) // p's own suffix product, for the step below (block == 0: p ends a block)
    {
      buf.suffix[p] = block == 0 || p + 1 == total ? buf.decay[p] : buf.suffix[p + 1] * buf.decay[p];
    }
    for (int c = 0; c < Channels; ++c)
    {
      const double srcEnd = Channels == 1 ? 1.0 : buf.source[c][end];
      value[c] = F[c] + srcEnd * buf.restWeight[end] * tailT;
    }
    keep(p, value);
  }
}

/// Whether step t of a line lies on a slice (only there is a result kept), and which (m).
inline bool OnSlice(const ShearedLines& lines, int t, int& m)
{
  if (lines.q == 1)
  {
    m = t;
    return true;
  }
  m = t / lines.q;
  return t % lines.q == 0;
}

/// One walk along a line: `centres` (and for emission `emission`, its 3 channels in runs of
/// count + pad + 1 values) in walking order, forwards or backwards along the line's steps.
/// Sets (or adds) scale * result in the line's cells; AL is normalised by `window` = R - a.
/// For emission only the stretch from R before the first emitting interval to the last is
/// walked (the rest sees none: its cells stay as they are).
template <int Channels>
void WalkLine(const double* centres, const double* emission, const TileSamples::Line& l, const Sweep& w,
  const ShearedLines& lines, int pad, double window, double scale, bool backwards, bool add, LineBuffers& buf,
  std::vector<float>& result)
{
  const std::size_t count = l.count, points = count + pad + 1;
  std::size_t top = count, bottom = 0;
  if constexpr (Channels == 3)
  {
    std::size_t first = points, last = 0;
    for (int c = 0; c < 3; ++c)
    {
      buf.source[c].resize(points);
      IntervalValues(w, emission + c * points, points, buf.source[c]);
      for (std::size_t u = 0; u < points; ++u)
      {
        if (buf.source[c][u] != 0.0)
        {
          first = std::min(first, u);
          last = std::max(last, u);
        }
      }
    }
    if (first == points)
    {
      return; // nothing glows on this line
    }
    top = std::min(count, last + 1);
    bottom = first > static_cast<std::size_t>(w.full) ? first - w.full : 0;
  }
  BackwardPass<Channels>(centres, count, pad, bottom, top, w, buf, [&](std::size_t p, const double* value) {
    int m;
    const std::size_t step = backwards ? count - 1 - p : p;
    if (OnSlice(lines, l.tFirst + static_cast<int>(step), m))
    {
      const std::size_t cell = lines.Cell(m, l.x0, l.y0);
      for (int c = 0; c < Channels; ++c)
      {
        const float v = static_cast<float>(scale * (Channels == 1 ? value[c] / window : value[c]));
        float& target = result[Channels * cell + c];
        target = add ? target + v : v;
      }
    }
  });
}

/// True when the line's extinction is zero all along; AL is then 1 in all its cells (times
/// `weight`), written here.
bool ClearLine(const TileSamples::Line& l, const double* centres, const ShearedLines& lines, double weight,
  std::vector<float>& result)
{
  if (!std::all_of(centres, centres + l.count, [](double t) { return t == 0.0; }))
  {
    return false;
  }
  for (int m = l.mFirst; m <= l.mLast; ++m)
  {
    result[lines.Cell(m, l.x0, l.y0)] = static_cast<float>(weight);
  }
  return true;
}

/// One line for one direction: its results into its cells of `result`.
template <int Channels>
void IntegrateLine(const TileSamples::Line& l, const TileSamples& tile, const Sweep& w, const ShearedLines& lines,
  int pad, double window, LineBuffers& buf, std::vector<float>& result)
{
  const double* centres = tile.tau.data() + l.offset / Channels;
  if (Channels == 1 && ClearLine(l, centres, lines, 1.0, result))
  {
    return;
  }
  const double* emission = Channels == 3 ? tile.emission.data() + l.offset : nullptr;
  WalkLine<Channels>(centres, emission, l, w, lines, pad, window, 1.0, false, false, buf, result);
}

/// One line for a direction and its opposite at once (the same line walked both ways):
/// weightForward * result(d) + weightBackward * result(-d) into its cells. Before the line's
/// first sample the fields are zero (the line is outside the box there), as after its last.
template <int Channels>
void IntegrateLinePair(const TileSamples::Line& l, const TileSamples& tile, const Sweep& w, const ShearedLines& lines,
  int pad, double window, double weightForward, double weightBackward, LineBuffers& buf, std::vector<float>& result)
{
  const std::size_t count = l.count, points = count + pad + 1;
  const double* centres = tile.tau.data() + l.offset / Channels;
  if (Channels == 1 && ClearLine(l, centres, lines, weightForward + weightBackward, result))
  {
    return;
  }
  const double* emission = Channels == 3 ? tile.emission.data() + l.offset : nullptr;
  WalkLine<Channels>(centres, emission, l, w, lines, pad, window, weightForward, false, false, buf, result);
  buf.reversed.assign(points, 0.0);
  std::reverse_copy(centres, centres + count, buf.reversed.begin());
  if (Channels == 3)
  {
    buf.reversedEmission.assign(3 * points, 0.0);
    for (int c = 0; c < 3; ++c)
    {
      std::reverse_copy(emission + c * points, emission + c * points + count, buf.reversedEmission.begin() + c * points);
    }
  }
  WalkLine<Channels>(buf.reversed.data(), Channels == 3 ? buf.reversedEmission.data() : nullptr, l, w, lines, pad,
    window, weightBackward, true, true, buf, result);
}

/// The result grid back to the voxel centres of each slice (centre i lies between line
/// points n = i-1 and n = i), adding weight * value to `out`.
/// Line starts [lo0, hi0] x [lo1, hi1] whose results are interpolated (the rest are zero).
struct LineBounds
{
  int lo0, hi0, lo1, hi1;
};

/// Calls f(m, first cell, last cell, row) for the cell rows of each slice that the
/// interpolation to voxels reads for lines within `bounds`: voxel i reads cells i and i + 1,
/// which belong to lines x0 = i - shift - 1 and i - shift.
template <typename F>
void ForReadCells(const ShearedLines& lines, const SweptBox& b, const LineBounds& bounds, F&& f)
{
  for (int m = 0; m < lines.slices; ++m)
  {
    const int c0 = std::max(0, bounds.lo0 + lines.sliceWhole[0][m]);
    const int c1 = std::min(b.n0, bounds.hi0 + lines.sliceWhole[0][m] + 2);
    const int r0 = std::max(0, bounds.lo1 + lines.sliceWhole[1][m]);
    const int r1 = std::min(b.n1, bounds.hi1 + lines.sliceWhole[1][m] + 2);
    for (int row = r0; row <= r1; ++row)
    {
      f(m, c0, c1, row);
    }
  }
}

template <int Channels>
void InterpolateToVoxels(const std::vector<float>& result, const ShearedLines& lines, const SweptBox& b,
  const LineBounds& bounds, double weight, Volume& out)
{
  float* target = out.Data().data();
  const int g0 = lines.cells0, g1 = lines.cells1;
  vtkSMPTools::For(0, lines.slices, [&](int m0, int m1) {
    for (int m = m0; m < m1; ++m)
    {
      const int k = lines.SliceOf(m);
      const double f0 = lines.frac[0][m * lines.q], f1 = lines.frac[1][m * lines.q];
      // Voxel i reads cells i and i + 1, which belong to lines x0 = i - shift - 1 and i - shift.
      const int i0 = std::max(0, bounds.lo0 + lines.sliceWhole[0][m]);
      const int i1 = std::min(b.n0 - 1, bounds.hi0 + lines.sliceWhole[0][m] + 1);
      const int j0 = std::max(0, bounds.lo1 + lines.sliceWhole[1][m]);
      const int j1 = std::min(b.n1 - 1, bounds.hi1 + lines.sliceWhole[1][m] + 1);
      for (int j = j0; j <= j1; ++j)
      {
        for (int i = i0; i <= i1; ++i)
        {
          const std::size_t c00 = (static_cast<std::size_t>(m) * g1 + j) * g0 + i;
          const std::size_t c01 = c00 + g0;
          for (int c = 0; c < Channels; ++c)
          {
            const float r00 = result[Channels * c00 + c], r10 = result[Channels * (c00 + 1) + c];
            const float r01 = result[Channels * c01 + c], r11 = result[Channels * (c01 + 1) + c];
            if (Channels == 3 && r00 == 0.0f && r10 == 0.0f && r01 == 0.0f && r11 == 0.0f)
            {
              continue; // out of the glow's reach
            }
            const double v = f1 * (f0 * r00 + (1.0 - f0) * r10) + (1.0 - f1) * (f0 * r01 + (1.0 - f0) * r11);
            target[Channels * b.Voxel(i, j, k) + c] += static_cast<float>(weight * v);
          }
        }
      }
    }
  });
}

/// One direction over `box`: the lines, tile by tile, then back to the voxels. With
/// `oppositeWeight` >= 0 the opposite direction is swept along the same lines too, with that
/// weight.
template <int Channels>
void SweepDirection(const Volume& tau, const Volume* emission, const IndexBox& box, const Sweep& w,
  const LaoSettings& s, double weight, Volume& out, SweepWorkspace& workspace,
  const std::vector<Eigen::Vector3i>* emitters = nullptr, double oppositeWeight = -1.0)
{
  const SweptBox b(tau.GetGeometry(), box, w);
  const ShearedLines lines(w, b, box, tau.GetGeometry());
  // The result grid is reused across directions. For AL every cell is written by its line;
  // for emission only the emitting lines are swept, so the cells the interpolation reads
  // (around those lines) are cleared first.
  const std::size_t cells = static_cast<std::size_t>(lines.cells0) * lines.cells1 * lines.slices * Channels;
  if (Channels == 3 && !emitters)
  {
    workspace.result.assign(cells, 0.0f); // every line swept, the dark ones not written
  }
  else
  {
    workspace.result.resize(cells);
  }
  const std::vector<char> active = emitters ? MarkEmittingLines(*emitters, box, w, lines) : std::vector<char>();
  LineBounds bounds{ lines.lo0, lines.hi0, lines.lo1, lines.hi1 };
  if (emitters)
  {
    bounds = { lines.hi0 + 1, lines.lo0 - 1, lines.hi1 + 1, lines.lo1 - 1 };
    for (int y0 = lines.lo1; y0 <= lines.hi1; ++y0)
    {
      for (int x0 = lines.lo0; x0 <= lines.hi0; ++x0)
      {
        if (active[lines.LineIndex(x0, y0)])
        {
          bounds = { std::min(bounds.lo0, x0), std::max(bounds.hi0, x0), std::min(bounds.lo1, y0),
            std::max(bounds.hi1, y0) };
        }
      }
    }
    if (bounds.lo0 > bounds.hi0)
    {
      return; // no line carries emission in this direction
    }
    ForReadCells(lines, b, bounds, [&](int m, int c0, int c1, int row) {
      const std::size_t at = (static_cast<std::size_t>(m) * lines.cells1 + row) * lines.cells0;
      std::fill(workspace.result.begin() + Channels * (at + c0), workspace.result.begin() + Channels * (at + c1 + 1), 0.0f);
    });
  }
  const int pad = w.full + w.offsetWhole + 4;
  const double window = s.radiusMm - s.offsetMm;
  const float* tauData = tau.Data().data();
  const float* emissionData = emission ? emission->Data().data() : nullptr;
  const int tiles = ((lines.lines0 + TileWidth - 1) / TileWidth) * ((lines.lines1 + TileHeight - 1) / TileHeight);
  vtkSMPTools::For(0, tiles, [&](int first, int last) {
    LineBuffers& buf = workspace.lines.Local();
    TileSamples& tile = workspace.tiles.Local();
    for (int index = first; index < last; ++index)
    {
      GatherTile<Channels>(index, lines, b, tauData, emissionData, active, pad, tile);
      for (const auto& l : tile.lines)
      {
        if (oppositeWeight >= 0.0)
        {
          IntegrateLinePair<Channels>(l, tile, w, lines, pad, window, weight, oppositeWeight, buf, workspace.result);
        }
        else
        {
          IntegrateLine<Channels>(l, tile, w, lines, pad, window, buf, workspace.result);
        }
      }
    }
  });
  InterpolateToVoxels<Channels>(workspace.result, lines, b, bounds, oppositeWeight >= 0.0 ? 1.0 : weight, out);
}

/// For each direction, the index of its opposite in the set (FibonacciDirections puts it K/2
/// further), or -1: a direction and its opposite are swept once, along the same lines.
std::vector<int> OppositePartners(const RayDirections& directions)
{
  const int k = directions.Count();
  std::vector<int> partner(k, -1);
  for (int i = 0; k % 2 == 0 && i < k; ++i)
  {
    const int j = (i + k / 2) % k;
    if ((directions.world[i] + directions.world[j]).norm() < 1e-12)
    {
      partner[i] = j;
    }
  }
  return partner;
}

} // namespace

Volume AmbientLightFast(const Volume& tau, const LaoSettings& settings, const RayDirections& directions,
  const LaoProgress& progress)
{
  ValidateLaoInputs(tau, settings, directions);
  Volume light(tau.GetGeometry());
  const double maxTau = *std::max_element(tau.Data().begin(), tau.Data().end());
  SweepWorkspace workspace;
  const IndexBox whole = IndexBox::Whole(tau.GetGeometry().dims);
  const int k = directions.Count();
  const std::vector<int> partner = OppositePartners(directions);
  int done = 0;
  for (int i = 0; i < k; ++i)
  {
    if (partner[i] >= 0 && partner[i] < i)
    {
      continue; // swept with its partner
    }
    Sweep w = MakeSweep(directions.world[i], tau.GetGeometry(), settings);
    w.Tabulate(maxTau);
    const double opposite = partner[i] >= 0 ? directions.weights[partner[i]] : -1.0;
    SweepDirection<1>(tau, nullptr, whole, w, settings, directions.weights[i], light, workspace, nullptr, opposite);
    done += partner[i] >= 0 ? 2 : 1;
    if (progress)
    {
      progress(static_cast<double>(done) / k);
    }
  }
  return light;
}

namespace
{

/// AE of `emission` (zero outside `emitters`) added to `glow`; `onlyEmittingLines` restricts
/// each sweep to the lines that sample an emitting voxel.
void SweepEmission(const Volume& tau, const Volume& emission, const IndexBox& emitters, const LaoSettings& settings,
  const RayDirections& directions, float scale, Volume& glow, bool onlyEmittingLines)
{
  ValidateLaoInputs(tau, settings, directions);
  const Geometry& g = tau.GetGeometry();
  if (emission.GetComponents() != 3 || !emission.GetGeometry().SameGrid(g) || glow.GetComponents() != 3 ||
    !glow.GetGeometry().SameGrid(g))
  {
    throw InputError("LAO: emission and its ambient light must be RGB on the extinction's grid");
  }
  const IndexBox source = emitters.Clipped(g.dims);
  if (source.Empty())
  {
    return;
  }
  std::vector<Eigen::Vector3i> emitting;
  for (int k = source.lo[2]; onlyEmittingLines && k <= source.hi[2]; ++k)
  {
    for (int j = source.lo[1]; j <= source.hi[1]; ++j)
    {
      for (int i = source.lo[0]; i <= source.hi[0]; ++i)
      {
        if (emission.At(i, j, k, 0) != 0.0f || emission.At(i, j, k, 1) != 0.0f || emission.At(i, j, k, 2) != 0.0f)
        {
          emitting.emplace_back(i, j, k);
        }
      }
    }
  }
  // Per direction the voxels the emission can reach: up to R (plus a step) upstream of an
  // emitter, with a margin of 3 voxels for the interpolation along and across the lines.
  std::vector<Sweep> sweeps;
  std::vector<IndexBox> boxes;
  IndexBox reach;
  for (int k = 0; k < directions.Count(); ++k)
  {
    sweeps.push_back(MakeSweep(directions.world[k], g, settings));
    const Eigen::Vector3d upstream = -(settings.radiusMm + sweeps.back().h) * sweeps.back().indexPerMm;
    IndexBox box;
    for (int c = 0; c < 3; ++c)
    {
      box.lo[c] = static_cast<int>(std::floor(std::min<double>(source.lo[c], source.lo[c] + upstream[c]))) - 3;
      box.hi[c] = static_cast<int>(std::ceil(std::max<double>(source.hi[c], source.hi[c] + upstream[c]))) + 3;
    }
    boxes.push_back(box.Clipped(g.dims));
    reach = reach.United(boxes.back());
  }
  // The tables need the largest extinction the sweeps can meet.
  double maxTau = 0.0;
  for (int k = reach.lo[2]; k <= reach.hi[2]; ++k)
  {
    for (int j = reach.lo[1]; j <= reach.hi[1]; ++j)
    {
      const float* row = tau.Data().data() + tau.Offset(reach.lo[0], j, k);
      maxTau = std::max<double>(maxTau, *std::max_element(row, row + (reach.hi[0] - reach.lo[0] + 1)));
    }
  }
  SweepWorkspace workspace;
  const std::vector<int> partner = OppositePartners(directions);
  for (int k = 0; k < directions.Count(); ++k)
  {
    const int j = partner[k];
    if (j >= 0 && j < k)
    {
      continue; // swept with its opposite
    }
    sweeps[k].Tabulate(maxTau);
    SweepDirection<3>(tau, &emission, j >= 0 ? boxes[k].United(boxes[j]) : boxes[k], sweeps[k], settings,
      scale * directions.weights[k], glow, workspace, onlyEmittingLines ? &emitting : nullptr,
      j >= 0 ? scale * directions.weights[j] : -1.0);
  }
}

} // namespace

void AccumulateAmbientEmission(const Volume& tau, const Volume& emission, const IndexBox& emitters,
  const LaoSettings& settings, const RayDirections& directions, float scale, Volume& glow)
{
  SweepEmission(tau, emission, emitters, settings, directions, scale, glow, true);
}

Volume AmbientEmissionFast(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions)
{
  Volume glow(tau.GetGeometry(), 3);
  SweepEmission(tau, emission, IndexBox::Whole(tau.GetGeometry().dims), settings, directions, 1.0f, glow, false);
  return glow;
}

} // namespace neuroglow
