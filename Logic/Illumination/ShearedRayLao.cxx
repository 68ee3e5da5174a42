#include "ShearedRayLao.h"

#include "InputError.h"
#include "ShearedLines.h"

#include <vtkSMPThreadLocal.h>
#include <vtkSMPTools.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <tuple>
#include <type_traits>

// The loops over lines side by side are compiled twice, for AVX2 and for the generic x86-64
// the project builds for, and the one the processor can run is picked when the program loads
// (GCC's function multiversioning). AVX2 without FMA: the same roundings in both.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define NEUROGLOW_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
// The helpers of those loops are inlined into them, so they are compiled for both too.
#define NEUROGLOW_INLINE __attribute__((always_inline)) inline
#else
#define NEUROGLOW_VECTOR_CLONES
#define NEUROGLOW_INLINE inline
#endif

namespace neuroglow
{
namespace
{
using namespace sheared;

constexpr int TileWidth = 32, TileHeight = 4;
/// Lines side by side in the vectorised passes: one AVX2 register of floats (AL), two of
/// doubles (AE) per value.
constexpr int VectorLanes = 8;

/// The arithmetic of the passes: float for AL (its error bound is 0.015; float carries 1e-7),
/// double for AE (an update adds the glow of a difference, whose last digits must cancel).
template <int Channels>
using Real = std::conditional_t<Channels == 1, float, double>;

/// L neighbouring lines of one row, x0 .. x0 + L - 1 at y0, integrated side by side. The group
/// runs over the union of its lines' steps; outside its own steps a line is beside the box,
/// where its samples are zero (as the one-line pass's zero padding), and keeps no results.
template <int L>
struct LineGroup
{
  int x0 = 0, y0 = 0;
  int mFirst[L], mLast[L];            // each line's slices with result cells (none: first > last)
  int mAllFirst = 0, mAllLast = -1;   // the slices where every line has cells
  int tEmitFirst = 0, tEmitLast = -1; // the steps where some line samples emission
  int tFirst = 0, count = 0;          // the group's steps
  std::size_t offset = 0;             // where its extinction samples start in the tile
};

/// The samples of a tile of neighbouring lines: per group, a run of margin + count + margin
/// steps of L values (step s of line l at [s * L + l]), zero in the margins, so both walks
/// read beyond the ends without a test; emission: the 3 channels' runs one after another.
template <int L, typename R>
struct TileSamples
{
  std::vector<LineGroup<L>> groups;
  std::vector<R> tau, emission;
  int margin = 0;

  std::size_t Run(const LineGroup<L>& g) const { return static_cast<std::size_t>(g.count + 2 * this->margin) * L; }
};

/// One group's work arrays (structure of arrays over its lines).
template <typename R>
struct PassBuffers
{
  std::vector<R> interval, source, decay, weight, restWeight, prefix, suffix;
};

/// Bilinear value of component c in slice k at lateral position (i + fi, j + fj); zero off
/// the box (beyond its last voxel centre, as the reference's trilinear sampling).
template <int Components>
double SampleSlice(const float* data, const SweptBox& b, int k, int i, double fi, int j, double fj, int c)
{
  if (i < 0 || j < 0 || i > b.n0 - 1 || j > b.n1 - 1 || (i == b.n0 - 1 && fi > 0.0) || (j == b.n1 - 1 && fj > 0.0))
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

/// Per line, the steps [first, last] at which it samples an emitting voxel (a sample at step
/// t reads cells n, n + 1 of slices m(t) and m(t) + 1); first > last for the lines that do not.
struct EmittingSteps
{
  std::vector<std::pair<int, int>> steps; // per line (ShearedLines::LineIndex); empty: every line, all along

  bool Active(const ShearedLines& lines, int x0, int y0) const
  {
    if (this->steps.empty())
    {
      return true;
    }
    const auto& r = this->steps[lines.LineIndex(x0, y0)];
    return r.first <= r.second;
  }
};

EmittingSteps MarkEmittingLines(
  const std::vector<Eigen::Vector3i>& emitters, const IndexBox& box, const Sweep& w, const ShearedLines& lines)
{
  EmittingSteps e;
  e.steps.assign(static_cast<std::size_t>(lines.lines0) * lines.lines1, { INT_MAX, INT_MIN });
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
          auto& r = e.steps[lines.LineIndex(x0, y0)];
          r = { std::min(r.first, t), std::max(r.second, t) };
        }
      }
    }
  }
  return e;
}

/// The group of lines (x0 .. x0 + L - 1, y0): where its lines have cells and sample emission,
/// and its steps (for emission only within `margin` of those that sample it: its walks read
/// the extinction no further, windows of full intervals, the interval offset and the
/// interpolation between points). False when it has nothing to do.
template <int L>
bool DescribeGroup(LineGroup<L>& g, const ShearedLines& lines, const EmittingSteps& emitting, int margin)
{
  g.tEmitFirst = emitting.steps.empty() ? 0 : INT_MAX;
  g.tEmitLast = emitting.steps.empty() ? lines.steps - 1 : INT_MIN;
  for (int l = 0; !emitting.steps.empty() && l < L && g.x0 + l <= lines.hi0; ++l)
  {
    const auto& r = emitting.steps[lines.LineIndex(g.x0 + l, g.y0)];
    g.tEmitFirst = std::min(g.tEmitFirst, r.first);
    g.tEmitLast = std::max(g.tEmitLast, r.second);
  }
  if (g.tEmitFirst > g.tEmitLast)
  {
    return false; // no line of the group samples emission
  }
  int first = INT_MAX, end = -1;
  g.mAllFirst = 0;
  g.mAllLast = lines.slices - 1;
  for (int l = 0; l < L; ++l)
  {
    const auto range = g.x0 + l <= lines.hi0 ? lines.SliceRange(g.x0 + l, g.y0) : std::pair<int, int>(1, 0);
    g.mFirst[l] = range.first;
    g.mLast[l] = range.second;
    g.mAllFirst = std::max(g.mAllFirst, range.first);
    g.mAllLast = std::min(g.mAllLast, range.second);
    if (range.first <= range.second)
    {
      // Steps from slice mFirst to the last step before slice mLast + 1.
      first = std::min(first, range.first * lines.q);
      end = std::max(end, std::min(lines.steps, (range.second + 1) * lines.q));
    }
  }
  if (margin >= 0)
  {
    first = std::max(first, g.tEmitFirst - margin);
    end = std::min(end, g.tEmitLast + margin + 1);
  }
  g.tFirst = first;
  g.count = end - first;
  return end > first;
}

/// The groups of tile `index` that have something to do (DescribeGroup), laid out in the
/// tile's samples; returns the tile's steps [first, last].
template <int L, typename R>
std::pair<int, int> CollectGroups(
  int index, const ShearedLines& lines, const EmittingSteps& emitting, int margin, TileSamples<L, R>& tile)
{
  tile.groups.clear();
  std::size_t size = 0;
  int tMin = lines.steps, tMax = -1;
  const int tiles0 = (lines.lines0 + TileWidth - 1) / TileWidth;
  const int tx = index % tiles0, ty = index / tiles0;
  for (int dy = 0; dy < TileHeight; ++dy)
  {
    for (int dx = 0; dx < TileWidth; dx += L)
    {
      LineGroup<L> g;
      g.x0 = lines.lo0 + tx * TileWidth + dx;
      g.y0 = lines.lo1 + ty * TileHeight + dy;
      if (g.y0 > lines.hi1 || g.x0 > lines.hi0 || !DescribeGroup<L>(g, lines, emitting, margin))
      {
        continue;
      }
      g.offset = size;
      size += tile.Run(g);
      tMin = std::min(tMin, g.tFirst);
      tMax = std::max(tMax, g.tFirst + g.count - 1);
      tile.groups.push_back(g);
    }
  }
  tile.tau.resize(size);
  return { tMin, tMax };
}

/// Trilinear at an interior point of a step (bilinear weights w, `between` the way to the
/// next slice); `components` interleaved values per voxel.
template <typename R>
struct StepWeights
{
  R w00, w10, w01, w11, between;
  bool twoSlices;
  std::size_t slice0, slice1, s0, s1;

  NEUROGLOW_INLINE R Bilinear(const float* p, std::size_t a, std::size_t b) const
  {
    return this->w00 * p[0] + this->w10 * p[a] + this->w01 * p[b] + this->w11 * p[a + b];
  }
  NEUROGLOW_INLINE R At(const float* data, int components, std::size_t lateral) const
  {
    const std::size_t a = components * this->s0, b = components * this->s1;
    const R v = this->Bilinear(data + components * (this->slice0 + lateral), a, b);
    if (this->between == 0)
    {
      return v;
    }
    return this->twoSlices
      ? (1 - this->between) * v + this->between * this->Bilinear(data + components * (this->slice1 + lateral), a, b)
      : 0;
  }
};

template <typename R>
StepWeights<R> WeightsOfStep(const ShearedLines& lines, const SweptBox& b, int t)
{
  const int m = lines.stepSlice[t];
  const double fi = lines.frac[0][t], fj = lines.frac[1][t];
  StepWeights<R> s;
  s.between = static_cast<R>(lines.stepBetween[t]);
  s.twoSlices = s.between > 0 && m + 1 < lines.slices;
  s.w00 = static_cast<R>((1.0 - fi) * (1.0 - fj));
  s.w10 = static_cast<R>(fi * (1.0 - fj));
  s.w01 = static_cast<R>((1.0 - fi) * fj);
  s.w11 = static_cast<R>(fi * fj);
  s.slice0 = b.Voxel(0, 0, lines.SliceOf(m));
  s.slice1 = s.twoSlices ? b.Voxel(0, 0, lines.SliceOf(m + 1)) : 0;
  s.s0 = b.stride0;
  s.s1 = b.stride1;
  return s;
}

/// Component c of a group's L samples at step t into out[0 .. L): the interior formula for
/// the lines inside the box's interior (all of them at once when the group is), the careful
/// one for the others, as a line alone would take them.
template <int Components, int L, typename R>
NEUROGLOW_INLINE void SampleGroupStep(const float* data, int c, const LineGroup<L>& g, const StepWeights<R>& s,
  const ShearedLines& lines, const SweptBox& b, int t, R* out)
{
  const int i = g.x0 + lines.whole[0][t], j = g.y0 + lines.whole[1][t];
  const bool rowInterior = j >= 0 && j < b.n1 - 1;
  const std::size_t row = rowInterior ? j * b.stride1 : 0;
  if (rowInterior && i >= 0 && i + L - 1 < b.n0 - 1)
  {
    // StepWeights::At for the L lines at once (the same arithmetic, in vector registers).
    const std::size_t a = Components * b.stride0, across = Components * b.stride1;
    const float* p = data + c + Components * (s.slice0 + row + i * b.stride0);
    for (int l = 0; l < L; ++l)
    {
      out[l] = s.Bilinear(p + l * a, a, across);
    }
    if (s.between != 0)
    {
      R next[L];
      const float* p1 = data + c + Components * (s.slice1 + row + i * b.stride0);
      for (int l = 0; s.twoSlices && l < L; ++l)
      {
        next[l] = s.Bilinear(p1 + l * a, a, across);
      }
      for (int l = 0; l < L; ++l)
      {
        out[l] = s.twoSlices ? (1 - s.between) * out[l] + s.between * next[l] : 0;
      }
    }
    return;
  }
  for (int l = 0; l < L; ++l)
  {
    const bool interior = rowInterior && i + l >= 0 && i + l < b.n0 - 1;
    out[l] = interior ? s.At(data + c, Components, row + (i + l) * b.stride0)
                      : static_cast<R>(SampleStep<Components>(data, c, b, lines, g.x0 + l, g.y0, t));
  }
}

/// The 3 channels of a group's emission samples at step t at once when its lines cross
/// consecutive voxels of the box's interior (the first lateral axis is the grid's x): the
/// 3 L values of each corner lie side by side, and are split by channel after (the same
/// arithmetic as per channel). out[c * channelStride + l]; false when not applicable.
template <int L, typename R>
NEUROGLOW_INLINE bool SampleGroupRgb(const float* data, const LineGroup<L>& g, const StepWeights<R>& s,
  const ShearedLines& lines, const SweptBox& b, int t, R* out, std::size_t channelStride)
{
  const int i = g.x0 + lines.whole[0][t], j = g.y0 + lines.whole[1][t];
  if (b.stride0 != 1 || j < 0 || j >= b.n1 - 1 || i < 0 || i + L - 1 >= b.n0 - 1)
  {
    return false;
  }
  const std::size_t across = 3 * b.stride1, lateral = j * b.stride1 + i;
  const float* p = data + 3 * (s.slice0 + lateral);
  R v[3 * L];
  for (int k = 0; k < 3 * L; ++k)
  {
    v[k] = s.Bilinear(p + k, 3, across);
  }
  if (s.between != 0)
  {
    const float* p1 = data + 3 * (s.slice1 + lateral);
    for (int k = 0; k < 3 * L; ++k)
    {
      v[k] = s.twoSlices ? (1 - s.between) * v[k] + s.between * s.Bilinear(p1 + k, 3, across) : 0;
    }
  }
  for (int c = 0; c < 3; ++c)
  {
    for (int l = 0; l < L; ++l)
    {
      out[c * channelStride + l] = v[3 * l + c];
    }
  }
  return true;
}

/// Collects the groups of tile `index` and gathers their samples slice by slice: the lines of
/// a tile cross each slice close together, so the reads stay in cache. Emission is read only
/// in the steps where some line of a group samples it (it is zero elsewhere).
template <int Channels, int L, typename R = Real<Channels>>
NEUROGLOW_VECTOR_CLONES void GatherTile(int index, const ShearedLines& lines, const SweptBox& b, const float* tauData,
  const float* emissionData, const EmittingSteps& emitting, int emissionMargin, TileSamples<L, R>& tile)
{
  const auto steps = CollectGroups<L, R>(index, lines, emitting, emissionMargin, tile);
  const std::size_t margin = static_cast<std::size_t>(tile.margin) * L;
  tile.emission.assign(Channels == 3 ? 3 * tile.tau.size() : 0, R(0));
  for (const auto& g : tile.groups)
  {
    // Every step of the run is written below; only the margins need zeros.
    std::fill_n(tile.tau.begin() + g.offset, margin, R(0));
    std::fill_n(tile.tau.begin() + g.offset + tile.Run(g) - margin, margin, R(0));
  }
  for (int t = steps.first; t <= steps.second; ++t)
  {
    const StepWeights<R> s = WeightsOfStep<R>(lines, b, t);
    for (const auto& g : tile.groups)
    {
      if (t < g.tFirst || t >= g.tFirst + g.count)
      {
        continue;
      }
      const std::size_t at = margin + static_cast<std::size_t>(t - g.tFirst) * L;
      SampleGroupStep<1, L, R>(tauData, 0, g, s, lines, b, t, tile.tau.data() + g.offset + at);
      R* out = tile.emission.data() + 3 * g.offset + at;
      if (Channels == 1 || t < g.tEmitFirst || t > g.tEmitLast ||
        SampleGroupRgb<L, R>(emissionData, g, s, lines, b, t, out, tile.Run(g)))
      {
        continue;
      }
      for (int c = 0; c < 3; ++c)
      {
        SampleGroupStep<3, L, R>(emissionData, c, g, s, lines, b, t, out + c * tile.Run(g));
      }
    }
  }
}

/// The walk along a group's lines in one direction: step s of the walk reads run step
/// margin + s forwards, margin + count - 1 - s backwards.
struct Walk
{
  int count, total, margin;
  bool backwards;

  int RunStep(int s) const { return this->backwards ? this->margin + this->count - 1 - s : this->margin + s; }
  /// The group's step of walk point p.
  int Step(int tFirst, int p) const { return tFirst + (this->backwards ? this->count - 1 - p : p); }
};

/// Each interval's representative value per line (linear between the line's points), in walk
/// order, into values[u * L + l] for u in [u0, u1); zero beyond the line.
template <int L, typename R>
NEUROGLOW_INLINE void IntervalValues(
  const Sweep& w, const Walk& walk, const R* __restrict run, R* __restrict values, int u0, int u1)
{
  const R f = static_cast<R>(w.offsetFrac), g = static_cast<R>(1.0 - w.offsetFrac);
  for (int u = u0; u < u1; ++u)
  {
    const R* a = run + static_cast<std::size_t>(walk.RunStep(u + w.offsetWhole)) * L;
    const R* b = run + static_cast<std::size_t>(walk.RunStep(u + w.offsetWhole + 1)) * L;
    for (int l = 0; l < L; ++l)
    {
      values[u * L + l] = g * a[l] + f * b[l];
    }
  }
}

/// First and last u in [u0, u1) where some line has a non-zero value in one of `channels`
/// planes of `stride` values; first > last when none.
template <int L, typename R>
NEUROGLOW_INLINE std::pair<int, int> NonZeroStretch(const R* values, int channels, std::size_t stride, int u0, int u1)
{
  int first = u1, last = -1;
  for (int u = u0; u < u1; ++u)
  {
    bool any = false;
    for (int c = 0; c < channels; ++c)
    {
      for (int l = 0; l < L; ++l)
      {
        any |= values[c * stride + u * L + l] != 0;
      }
    }
    if (any)
    {
      first = std::min(first, u);
      last = u;
    }
  }
  return { first, last };
}

/// Decay and weights of intervals [lo, hi) and the block-wise prefix products of the decay
/// (blocks of `span` from u = lo). T(p+1, p+full) is the product of decay over the full - 1
/// intervals between: block-wise prefix and suffix products, two per window, no division and
/// no exponential of a long sum.
template <int L, typename R>
NEUROGLOW_INLINE void DecayAndWeights(const Sweep& w, const R* __restrict interval, int lo, int hi, int span,
  R* __restrict decay, R* __restrict weight, R* __restrict restWeight, R* __restrict prefix)
{
  for (int u = lo; u < hi; ++u)
  {
    // Sweep::Lookup for the L lines: the table positions in vector registers, the loads one
    // by one (no gathers), the interpolation in vector registers again.
    const std::size_t at = static_cast<std::size_t>(u) * L;
    int node[L];
    R f[L], a[6][L];
    for (int l = 0; l < L; ++l)
    {
      w.Locate<R>(interval[at + l], node[l], f[l]);
    }
    for (int l = 0; l < L; ++l)
    {
      const R* n = w.NodeValues<R>(node[l]);
      for (int k = 0; k < 6; ++k)
      {
        a[k][l] = n[k];
      }
    }
    for (int l = 0; l < L; ++l)
    {
      decay[at + l] = a[0][l] + f[l] * a[1][l];
      weight[at + l] = a[2][l] + f[l] * a[3][l];
      restWeight[at + l] = a[4][l] + f[l] * a[5][l];
    }
    if (span > 0)
    {
      const bool start = (u - lo) % span == 0;
      for (int l = 0; l < L; ++l)
      {
        const std::size_t v = static_cast<std::size_t>(u) * L + l;
        prefix[v] = start ? decay[v] : prefix[v - L] * decay[v];
      }
    }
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

/// Sets (or adds) factor * values[c * L + l] into the cells of the group's lines at step t,
/// for the lines with cells in that slice.
template <int Channels, int L, typename R>
NEUROGLOW_INLINE void KeepResults(const LineGroup<L>& g, const ShearedLines& lines, int t, const R* values, R factor,
  bool add, std::vector<float>& result)
{
  int m;
  if (!OnSlice(lines, t, m))
  {
    return;
  }
  const std::ptrdiff_t plane = static_cast<std::ptrdiff_t>(lines.Plane());
  const bool all = m >= g.mAllFirst && m <= g.mAllLast;
  for (int c = 0; c < Channels; ++c)
  {
    const std::ptrdiff_t cell = c * plane + lines.Cell(m, g.x0, g.y0);
    float v[L];
    for (int l = 0; l < L; ++l)
    {
      v[l] = static_cast<float>(factor * values[c * L + l]);
    }
    if (all) // every line has its cell here: vector stores
    {
      float* target = result.data() + cell;
      if (add)
      {
        for (int l = 0; l < L; ++l)
        {
          target[l] += v[l];
        }
      }
      else
      {
        std::copy_n(v, L, target);
      }
      continue;
    }
    for (int l = 0; l < L; ++l)
    {
      if (m >= g.mFirst[l] && m <= g.mLast[l])
      {
        float& target = result[cell + l];
        target = add ? target + v[l] : v[l];
      }
    }
  }
}

/// Where a walk keeps its results: factor * window sum, set or added.
template <typename R>
struct Keeping
{
  R factor;
  bool add;
};

/// The suffix products of the block (from `lo`, of `span`) holding `top`, from its end: those
/// below `top` the backward loop makes, one step behind their use.
template <int L, typename R>
NEUROGLOW_INLINE void TopBlockSuffix(
  const R* __restrict decay, R* __restrict suffix, int lo, int top, int span, int total)
{
  const int topBlockEnd = span > 0 ? std::min(total, lo + ((top - lo) / span + 1) * span) : top;
  for (int u = topBlockEnd; span > 0 && u-- > top;)
  {
    const bool end = (u + 1 - lo) % span == 0 || u + 1 == total;
    for (int l = 0; l < L; ++l)
    {
      suffix[u * L + l] = end ? decay[u * L + l] : suffix[(u + 1) * L + l] * decay[u * L + l];
    }
  }
}

/// The backward pass of a group's lines (see the header) over points [bottom, top) of a walk
/// with `total` intervals: each point's window sums (AL not yet normalised) go to its cells.
/// buf.interval holds the extinction's interval values, buf.source (emission) the emission's
/// per channel.
template <int Channels, int L, typename R>
NEUROGLOW_INLINE void BackwardPass(const LineGroup<L>& g, const ShearedLines& lines, const Sweep& w, const Walk& walk,
  int bottom, int top, const Keeping<R>& keeping, PassBuffers<R>& buf, std::vector<float>& result)
{
  const int total = walk.total;
  const int span = std::max(w.full - 1, 0);
  // The intervals the points read, [p, p + full]; the products' blocks start at `bottom`.
  const int lo = bottom, hi = std::min(total, top + w.full + 1);
  R* __restrict decay = buf.decay.data();
  R* __restrict weight = buf.weight.data();
  R* __restrict restWeight = buf.restWeight.data();
  R* __restrict prefix = buf.prefix.data();
  R* __restrict suffix = buf.suffix.data();
  const R* __restrict source = buf.source.data();
  const std::size_t plane = static_cast<std::size_t>(total) * L;
  DecayAndWeights<L, R>(w, buf.interval.data(), lo, hi, span, decay, weight, restWeight, prefix);
  TopBlockSuffix<L, R>(decay, suffix, lo, top, span, total);
  // F = sum_{u=p}^{p+full-1} src_u g_u T(p, u); beyond `top` all is clear (the AL window
  // fully lit) and, for emission, dark.
  R F[Channels * L], value[Channels * L], nextT[L], tailT[L];
  std::fill_n(F, Channels * L, static_cast<R>(Channels == 1 ? w.full * w.h : 0.0));
  for (int p = top; p-- > bottom;)
  {
    const std::size_t at = static_cast<std::size_t>(p) * L, end = static_cast<std::size_t>(p + w.full) * L;
    const bool blockStart = span == 0 || (p + 1 - lo) % span == 0; // the window [p+1, p+span] is one block
    for (int l = 0; l < L; ++l)
    {
      nextT[l] = span == 0 ? R(1) : blockStart ? suffix[at + L + l] : suffix[at + L + l] * prefix[at + span * L + l];
      tailT[l] = w.full > 0 ? decay[at + l] * nextT[l] : R(1);
    }
    for (int c = 0; w.full > 0 && c < Channels; ++c)
    {
      for (int l = 0; l < L; ++l)
      {
        const R src = Channels == 1 ? R(1) : source[c * plane + at + l];
        const R srcEnd = Channels == 1 ? R(1) : source[c * plane + end + l];
        F[c * L + l] = src * weight[at + l] + decay[at + l] * (F[c * L + l] - srcEnd * weight[end + l] * nextT[l]);
      }
    }
    for (int l = 0; span > 0 && l < L; ++l) // p's own suffix product, for the step below
    {
      suffix[at + l] = blockStart || p + 1 == total ? decay[at + l] : suffix[at + L + l] * decay[at + l];
    }
    for (int c = 0; c < Channels; ++c)
    {
      for (int l = 0; l < L; ++l)
      {
        const R srcEnd = Channels == 1 ? R(1) : source[c * plane + end + l];
        value[c * L + l] = F[c * L + l] + srcEnd * restWeight[end + l] * tailT[l];
      }
    }
    KeepResults<Channels, L, R>(g, lines, walk.Step(g.tFirst, p), value, keeping.factor, keeping.add, result);
  }
}

/// Slices [first, last] of the on-slice steps of walk points [bottom, top) (empty: first > last).
inline std::pair<int, int> SlicesOfStretch(const Walk& walk, int tFirst, int bottom, int top, int q)
{
  if (bottom >= top)
  {
    return { 1, 0 };
  }
  const int a = walk.Step(tFirst, bottom), b = walk.Step(tFirst, top - 1);
  return { (std::min(a, b) + q - 1) / q, std::max(a, b) / q };
}

/// The emission's interval values of a walk where they can be non-zero (its samples are zero
/// but at the group's emitting steps; interval u reads walk points u + offset and u + offset
/// + 1), into buf.source; returns the intervals [first, last] that are.
template <int L, typename R>
NEUROGLOW_INLINE std::pair<int, int> EmissionIntervals(const LineGroup<L>& g, const TileSamples<L, R>& tile,
  const Sweep& w, const Walk& walk, PassBuffers<R>& buf, std::pair<int, int>& computed)
{
  int e0 = g.tEmitFirst - g.tFirst, e1 = g.tEmitLast - g.tFirst;
  if (walk.backwards)
  {
    std::tie(e0, e1) = std::make_pair(g.count - 1 - e1, g.count - 1 - e0);
  }
  computed = { std::max(0, e0 - w.offsetWhole - 1), std::min(walk.total, e1 - w.offsetWhole + 1) };
  const std::size_t plane = static_cast<std::size_t>(walk.total) * L;
  buf.source.resize(3 * plane);
  for (int c = 0; c < 3; ++c)
  {
    IntervalValues<L, R>(w, walk, tile.emission.data() + 3 * g.offset + c * tile.Run(g), buf.source.data() + c * plane,
      computed.first, computed.second);
  }
  return NonZeroStretch<L, R>(buf.source.data(), 3, plane, computed.first, computed.second);
}

/// Zeroes the emission's interval values in [bottom, hi) outside `computed`.
template <int L, typename R>
NEUROGLOW_INLINE void ZeroOtherIntervals(
  PassBuffers<R>& buf, std::size_t plane, int bottom, int hi, std::pair<int, int> computed)
{
  for (int c = 0; c < 3; ++c)
  {
    R* source = buf.source.data() + c * plane;
    std::fill(source + static_cast<std::size_t>(bottom) * L,
      source + static_cast<std::size_t>(std::max(bottom, computed.first)) * L, R(0));
    std::fill(source + static_cast<std::size_t>(std::min(hi, std::max(computed.second, bottom))) * L,
      source + static_cast<std::size_t>(hi) * L, R(0));
  }
}

/// One walk along a group's lines: sets (or adds) scale * result in their cells; AL is
/// normalised by `window` = R - a. Only the stretch that sees extinction (AL) or emission
/// (AE) is walked: beyond it AL is fully lit (1, written here) and AE dark (its cells stay).
/// Returns the slices where AE was written.
template <int Channels, int L, typename R = Real<Channels>>
NEUROGLOW_VECTOR_CLONES std::pair<int, int> WalkGroup(const LineGroup<L>& g, const TileSamples<L, R>& tile,
  const Sweep& w, const ShearedLines& lines, int pad, double window, double scale, bool backwards, bool add,
  PassBuffers<R>& buf, std::vector<float>& result)
{
  const Walk walk{ g.count, g.count + pad, tile.margin, backwards };
  const std::size_t plane = static_cast<std::size_t>(walk.total) * L;
  for (auto* v : { &buf.interval, &buf.decay, &buf.weight, &buf.restWeight, &buf.prefix, &buf.suffix })
  {
    v->resize(plane); // every element read is written first
  }
  std::pair<int, int> stretch, computed;
  if constexpr (Channels == 3)
  {
    stretch = EmissionIntervals<L, R>(g, tile, w, walk, buf, computed);
  }
  else
  {
    IntervalValues<L, R>(w, walk, tile.tau.data() + g.offset, buf.interval.data(), 0, walk.total);
    stretch = NonZeroStretch<L, R>(buf.interval.data(), 1, plane, 0, walk.total);
  }
  // Points whose window [p, p + full] holds a non-zero interval.
  const int top = std::min(g.count, stretch.second + 1);
  const int bottom = stretch.first > w.full ? stretch.first - w.full : 0;
  const int hi = std::min(walk.total, top + w.full + 1); // the intervals the pass reads: [bottom, hi)
  if (Channels == 3 && bottom < top)
  {
    IntervalValues<L, R>(w, walk, tile.tau.data() + g.offset, buf.interval.data(), bottom, hi);
    ZeroOtherIntervals<L, R>(buf, plane, bottom, hi, computed);
  }
  R lit[L];
  std::fill_n(lit, L, R(1));
  for (int p = 0; Channels == 1 && p < g.count; ++p)
  {
    if (p < bottom || p >= top)
    {
      KeepResults<1, L, R>(g, lines, walk.Step(g.tFirst, p), lit, static_cast<R>(scale), add, result);
    }
  }
  if (bottom >= top)
  {
    return { 1, 0 }; // nothing to see along these lines
  }
  // AL is normalised by the window here (a product: no division per step).
  const Keeping<R> keeping{ static_cast<R>(Channels == 1 ? scale / window : scale), add };
  BackwardPass<Channels, L, R>(g, lines, w, walk, bottom, top, keeping, buf, result);
  return SlicesOfStretch(walk, g.tFirst, bottom, top, lines.q);
}

/// One group of lines for one direction (or, with weightBackward >= 0, for a direction and
/// its opposite at once: the same lines walked both ways, weightForward * result(d) +
/// weightBackward * result(-d) into their cells). Returns the slices where results were
/// written (AE).
template <int Channels, int L, typename R = Real<Channels>>
std::pair<int, int> IntegrateGroup(const LineGroup<L>& g, const TileSamples<L, R>& tile, const Sweep& w,
  const ShearedLines& lines, int pad, double window, double weightForward, double weightBackward, PassBuffers<R>& buf,
  std::vector<float>& result)
{
  const bool pair = weightBackward >= 0.0;
  auto written =
    WalkGroup<Channels, L, R>(g, tile, w, lines, pad, window, pair ? weightForward : 1.0, false, false, buf, result);
  if (pair)
  {
    const auto back =
      WalkGroup<Channels, L, R>(g, tile, w, lines, pad, window, weightBackward, true, true, buf, result);
    if (back.first <= back.second)
    {
      written = written.first <= written.second
        ? std::pair<int, int>(std::min(written.first, back.first), std::max(written.second, back.second))
        : back;
    }
  }
  return written;
}

/// Line starts [lo0, hi0] x [lo1, hi1] whose results are interpolated (the rest are zero).
struct LineBounds
{
  int lo0, hi0, lo1, hi1;
};

/// Row j of slice m of the result grid back to its voxel centres i0..i1 (centre i lies
/// between line points n = i-1 and n = i), adding weight * value to `target`.
template <int Channels>
NEUROGLOW_INLINE void InterpolateRow(const std::vector<float>& result, const ShearedLines& lines, const SweptBox& b,
  int m, int j, int i0, int i1, double weight, float* target)
{
  const std::size_t plane = lines.Plane();
  const double f0 = lines.frac[0][m * lines.q], f1 = lines.frac[1][m * lines.q];
  // The bilinear weights times `weight`, for the four cells around a voxel, in the passes'
  // precision (AE in double: an update's glow must add to the last glow as a recomputation).
  using R = Real<Channels>;
  const R w00 = static_cast<R>(weight * f1 * f0), w10 = static_cast<R>(weight * f1 * (1.0 - f0));
  const R w01 = static_cast<R>(weight * (1.0 - f1) * f0), w11 = static_cast<R>(weight * (1.0 - f1) * (1.0 - f0));
  float* row = target + Channels * b.Voxel(0, j, lines.SliceOf(m));
  const std::size_t stride = Channels * b.stride0;
  // Voxel row j reads cell rows j and j + 1: the rows of lines j - shift - 1 and j - shift.
  const std::size_t a0 = lines.RowStart(m, j - lines.sliceWhole[1][m] - 1);
  const std::size_t a1 = lines.RowStart(m, j - lines.sliceWhole[1][m]);
  R v[Channels][64];
  for (int start = i0; start <= i1; start += 64) // in chunks of a row that stay in registers and L1
  {
    const int n = std::min(64, i1 - start + 1);
    for (int c = 0; c < Channels; ++c)
    {
      const float* r0 = result.data() + c * plane + a0 + start;
      const float* r1 = result.data() + c * plane + a1 + start;
      for (int i = 0; i < n; ++i)
      {
        v[c][i] = w00 * r0[i] + w10 * r0[i + 1] + w01 * r1[i] + w11 * r1[i + 1];
      }
    }
    float* out = row + start * stride;
    for (int i = 0; i < n; ++i)
    {
      for (int c = 0; c < Channels; ++c)
      {
        out[i * stride + c] = static_cast<float>(out[i * stride + c] + v[c][i]);
      }
    }
  }
}

/// Slice m back to the voxels, for the lines within `bounds` (AL: all of them).
template <int Channels>
NEUROGLOW_VECTOR_CLONES void InterpolateSlice(const std::vector<float>& result, const ShearedLines& lines,
  const SweptBox& b, const LineBounds& bounds, double weight, int m, float* target)
{
  // Voxel i reads cells i and i + 1, which belong to lines x0 = i - shift - 1 and i - shift.
  const int i0 = std::max(0, bounds.lo0 + lines.sliceWhole[0][m]);
  const int i1 = std::min(b.n0 - 1, bounds.hi0 + lines.sliceWhole[0][m] + 1);
  const int j0 = std::max(0, bounds.lo1 + lines.sliceWhole[1][m]);
  const int j1 = std::min(b.n1 - 1, bounds.hi1 + lines.sliceWhole[1][m] + 1);
  for (int j = j0; j <= j1; ++j)
  {
    InterpolateRow<Channels>(result, lines, b, m, j, i0, i1, weight, target);
  }
}

template <int Channels>
void InterpolateToVoxels(const std::vector<float>& result, const ShearedLines& lines, const SweptBox& b,
  const LineBounds& bounds, double weight, Volume& out)
{
  float* target = out.Data().data();
  vtkSMPTools::For(0, lines.slices, [&](int m0, int m1) {
    for (int m = m0; m < m1; ++m)
    {
      InterpolateSlice<Channels>(result, lines, b, bounds, weight, m, target);
    }
  });
}

/// For emission, where results were written: per slice m and row of lines y0, the lines
/// [first, last] of the groups whose walks wrote there (rows[m * lines1 + y0 - lo1]). The
/// emission's result grid is zero elsewhere: only these cells are interpolated, and cleared
/// after (so the grid is zero again for the next direction).
struct WrittenCells
{
  int groupsPerRow = 0;
  std::vector<std::pair<int, int>> groups; // per group: its slices [first, last]
  std::vector<std::pair<int, int>> rows;

  void Start(const ShearedLines& lines, int lanes)
  {
    const int tiles0 = (lines.lines0 + TileWidth - 1) / TileWidth;
    this->groupsPerRow = tiles0 * (TileWidth / lanes);
    this->groups.assign(static_cast<std::size_t>(this->groupsPerRow) * lines.lines1, { 1, 0 });
  }
  std::pair<int, int>& Group(const ShearedLines& lines, int x0, int y0, int lanes)
  {
    return this->groups[static_cast<std::size_t>(y0 - lines.lo1) * this->groupsPerRow + (x0 - lines.lo0) / lanes];
  }
  /// The rows from the groups' slices.
  void Finish(const ShearedLines& lines, int lanes)
  {
    this->rows.assign(static_cast<std::size_t>(lines.slices) * lines.lines1, { INT_MAX, INT_MIN });
    for (int y = 0; y < lines.lines1; ++y)
    {
      for (int col = 0; col < this->groupsPerRow; ++col)
      {
        const auto slices = this->groups[static_cast<std::size_t>(y) * this->groupsPerRow + col];
        const int x0 = lines.lo0 + col * lanes, x1 = std::min(x0 + lanes - 1, lines.hi0);
        for (int m = slices.first; m <= slices.second; ++m)
        {
          auto& r = this->rows[static_cast<std::size_t>(m) * lines.lines1 + y];
          r = { std::min(r.first, x0), std::max(r.second, x1) };
        }
      }
    }
  }
  /// Lines of row y0 (any) written in slice m, as [first, last].
  std::pair<int, int> Row(const ShearedLines& lines, int m, int y0) const
  {
    if (y0 < lines.lo1 || y0 > lines.hi1)
    {
      return { INT_MAX, INT_MIN };
    }
    return this->rows[static_cast<std::size_t>(m) * lines.lines1 + (y0 - lines.lo1)];
  }
};

/// Buffers kept across the directions of one call (no allocation, no page faults per
/// direction). Results: one plane of cells per channel (ShearedLines::Plane); for emission
/// all zero between directions.
template <int L, typename R>
struct SweepWorkspace
{
  std::vector<float> result;
  WrittenCells written;
  vtkSMPThreadLocal<PassBuffers<R>> passes;
  vtkSMPThreadLocal<TileSamples<L, R>> tiles;
};

/// Slice m of the emission's result grid back to the voxels where it was written.
NEUROGLOW_VECTOR_CLONES void InterpolateWrittenSlice(const std::vector<float>& result, const ShearedLines& lines,
  const SweptBox& b, const WrittenCells& written, double weight, int m, float* target)
{
  for (int j = 0; j < b.n1; ++j)
  {
    // Voxel row j reads cell rows j and j + 1: line rows j - shift - 1 and j - shift.
    const int y0 = j - lines.sliceWhole[1][m] - 1;
    const auto a = written.Row(lines, m, y0), c = written.Row(lines, m, y0 + 1);
    const int first = std::min(a.first, c.first), last = std::max(a.second, c.second);
    if (first > last)
    {
      continue;
    }
    const int i0 = std::max(0, first + lines.sliceWhole[0][m]);
    const int i1 = std::min(b.n0 - 1, last + lines.sliceWhole[0][m] + 1);
    InterpolateRow<3>(result, lines, b, m, j, i0, i1, weight, target);
  }
}

/// The emission's results to the voxels, then their cells cleared.
void InterpolateWrittenCells(std::vector<float>& result, const ShearedLines& lines, const SweptBox& b,
  const WrittenCells& written, double weight, Volume& out)
{
  float* target = out.Data().data();
  const std::size_t plane = lines.Plane();
  vtkSMPTools::For(0, lines.slices, [&](int m0, int m1) {
    for (int m = m0; m < m1; ++m)
    {
      InterpolateWrittenSlice(result, lines, b, written, weight, m, target);
      for (int y0 = lines.lo1; y0 <= lines.hi1; ++y0)
      {
        const auto r = written.Row(lines, m, y0);
        if (r.first > r.second)
        {
          continue; // nothing written in this row (its range is the empty sentinel)
        }
        const int c0 = std::max(0, r.first + lines.sliceWhole[0][m] + 1);
        const int c1 = std::min(lines.cells0 - 1, r.second + lines.sliceWhole[0][m] + 1);
        if (c0 > c1)
        {
          continue;
        }
        const std::size_t at = lines.RowStart(m, y0);
        for (std::size_t c = 0; c < 3; ++c)
        {
          std::fill(result.begin() + c * plane + at + c0, result.begin() + c * plane + at + c1 + 1, 0.0f);
        }
      }
    }
  });
}

/// One direction over `box`: the lines, tile by tile, then back to the voxels. With
/// `oppositeWeight` >= 0 the opposite direction is swept along the same lines too, with that
/// weight. Emission only along the lines through `emitters` if given.
template <int Channels, int L>
void SweepDirection(const Volume& tau, const Volume* emission, const IndexBox& box, const Sweep& w,
  const LaoSettings& s, double weight, Volume& out, SweepWorkspace<L, Real<Channels>>& workspace,
  const std::vector<Eigen::Vector3i>* emitters = nullptr, double oppositeWeight = -1.0)
{
  const SweptBox b(tau.GetGeometry(), box, w);
  const ShearedLines lines(w, b, box, tau.GetGeometry());
  // The result grid is reused across directions. For AL every cell is written by its line;
  // for emission the grid is zero and only the cells written are read and cleared again.
  workspace.result.resize(lines.Plane() * Channels);
  const EmittingSteps emitting = emitters ? MarkEmittingLines(*emitters, box, w, lines) : EmittingSteps();
  if (Channels == 3)
  {
    workspace.written.Start(lines, L);
  }
  const int pad = w.full + w.offsetWhole + 4;
  const double window = s.radiusMm - s.offsetMm;
  const float* tauData = tau.Data().data();
  const float* emissionData = emission ? emission->Data().data() : nullptr;
  const int margin = Channels == 3 && emitters ? w.full + w.offsetWhole + 2 : -1;
  const int tiles = ((lines.lines0 + TileWidth - 1) / TileWidth) * ((lines.lines1 + TileHeight - 1) / TileHeight);
  vtkSMPTools::For(0, tiles, [&](int first, int last) {
    auto& buf = workspace.passes.Local();
    auto& tile = workspace.tiles.Local();
    tile.margin = pad + w.offsetWhole + 1; // both walks read up to pad + offset beyond the ends
    for (int index = first; index < last; ++index)
    {
      GatherTile<Channels, L>(index, lines, b, tauData, emissionData, emitting, margin, tile);
      for (const auto& g : tile.groups)
      {
        const auto slices =
          IntegrateGroup<Channels, L>(g, tile, w, lines, pad, window, weight, oppositeWeight, buf, workspace.result);
        if (Channels == 3)
        {
          workspace.written.Group(lines, g.x0, g.y0, L) = slices; // each group has its own entry
        }
      }
    }
  });
  const double scale = oppositeWeight >= 0.0 ? 1.0 : weight;
  if (Channels == 3)
  {
    workspace.written.Finish(lines, L);
    InterpolateWrittenCells(workspace.result, lines, b, workspace.written, scale, out);
  }
  else
  {
    InterpolateToVoxels<1>(
      workspace.result, lines, b, LineBounds{ lines.lo0, lines.hi0, lines.lo1, lines.hi1 }, scale, out);
  }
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

template <int L>
Volume SweepLight(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, const LaoProgress& progress)
{
  Volume light(tau.GetGeometry());
  const double maxTau = *std::max_element(tau.Data().begin(), tau.Data().end());
  SweepWorkspace<L, float> workspace;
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
    SweepDirection<1, L>(tau, nullptr, whole, w, settings, directions.weights[i], light, workspace, nullptr, opposite);
    done += partner[i] >= 0 ? 2 : 1;
    if (progress)
    {
      progress(static_cast<double>(done) / k);
    }
  }
  return light;
}

} // namespace

IndexBox EmissionReach::Around(const IndexBox& emitters, const std::array<int, 3>& dims) const
{
  if (emitters.Empty())
  {
    return {};
  }
  IndexBox box;
  for (int a = 0; a < 3; ++a)
  {
    box.lo[a] = emitters.lo[a] - this->below[a];
    box.hi[a] = emitters.hi[a] + this->above[a];
  }
  return box.Clipped(dims);
}

EmissionReach AmbientEmissionReach(const Geometry& grid, const LaoSettings& settings, const RayDirections& directions)
{
  // As SweepEmission's boxes: per direction, up to R plus a step upstream of an emitter, with
  // a margin of 3 voxels for the interpolation along and across the lines.
  EmissionReach reach;
  for (int k = 0; k < directions.Count(); ++k)
  {
    const Sweep w = MakeSweep(directions.world[k], grid, settings);
    const Eigen::Vector3d upstream = -(settings.radiusMm + w.h) * w.indexPerMm;
    for (int a = 0; a < 3; ++a)
    {
      reach.below[a] = std::max(reach.below[a], 3 - static_cast<int>(std::floor(std::min(0.0, upstream[a]))));
      reach.above[a] = std::max(reach.above[a], 3 + static_cast<int>(std::ceil(std::max(0.0, upstream[a]))));
    }
  }
  return reach;
}

Volume AmbientLightFast(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, const LaoProgress& progress)
{
  return AmbientLightFast(tau, settings, directions, progress, LinePasses::Vectorised);
}

Volume AmbientLightFast(const Volume& tau, const LaoSettings& settings, const RayDirections& directions,
  const LaoProgress& progress, LinePasses passes)
{
  ValidateLaoInputs(tau, settings, directions);
  return passes == LinePasses::Scalar ? SweepLight<1>(tau, settings, directions, progress)
                                      : SweepLight<VectorLanes>(tau, settings, directions, progress);
}

namespace
{

/// The emitting voxels of `source` (non-zero in some channel).
std::vector<Eigen::Vector3i> EmittingVoxels(const Volume& emission, const IndexBox& source)
{
  std::vector<Eigen::Vector3i> emitting;
  for (int k = source.lo[2]; k <= source.hi[2]; ++k)
  {
    for (int j = source.lo[1]; j <= source.hi[1]; ++j)
    {
      for (int i = source.lo[0]; i <= source.hi[0]; ++i)
      {
        const float* v = emission.Data().data() + emission.Offset(i, j, k);
        if (v[0] != 0.0f || v[1] != 0.0f || v[2] != 0.0f)
        {
          emitting.emplace_back(i, j, k);
        }
      }
    }
  }
  return emitting;
}

/// Per direction the voxels the emission of `source` can reach: up to R (plus a step)
/// upstream of an emitter, with a margin of 3 voxels for the interpolation along and across
/// the lines.
IndexBox DirectionReach(const IndexBox& source, const Sweep& w, const LaoSettings& settings, const Geometry& g)
{
  const Eigen::Vector3d upstream = -(settings.radiusMm + w.h) * w.indexPerMm;
  IndexBox box;
  for (int c = 0; c < 3; ++c)
  {
    box.lo[c] = static_cast<int>(std::floor(std::min<double>(source.lo[c], source.lo[c] + upstream[c]))) - 3;
    box.hi[c] = static_cast<int>(std::ceil(std::max<double>(source.hi[c], source.hi[c] + upstream[c]))) + 3;
  }
  return box.Clipped(g.dims);
}

/// The largest extinction in `box`.
double MaxWithin(const Volume& tau, const IndexBox& box)
{
  double maxTau = 0.0;
  for (int k = box.lo[2]; k <= box.hi[2]; ++k)
  {
    for (int j = box.lo[1]; j <= box.hi[1]; ++j)
    {
      const float* row = tau.Data().data() + tau.Offset(box.lo[0], j, k);
      maxTau = std::max<double>(maxTau, *std::max_element(row, row + (box.hi[0] - box.lo[0] + 1)));
    }
  }
  return maxTau;
}

/// One emitting cluster: its box, its emitting voxels and its reach per direction.
struct Cluster
{
  IndexBox source;
  std::vector<Eigen::Vector3i> emitting;
  std::vector<IndexBox> boxes;
};

} // namespace

/// The sweeps, their tables and the buffers kept between calls.
struct AmbientEmissionSweeper::State
{
  LaoSettings settings;
  RayDirections directions;
  Geometry grid;
  std::vector<sheared::Sweep> sweeps;
  std::vector<int> partner;
  EmissionReach reach;
  std::unique_ptr<SweepWorkspace<VectorLanes, double>> vector = std::make_unique<SweepWorkspace<VectorLanes, double>>();
  std::unique_ptr<SweepWorkspace<1, double>> scalar = std::make_unique<SweepWorkspace<1, double>>();

  State(const Geometry& g, const LaoSettings& s, const RayDirections& d, double maxTau)
    : settings(s)
    , directions(d)
    , grid(g)
    , partner(OppositePartners(d))
    , reach(AmbientEmissionReach(g, s, d))
  {
    for (int k = 0; k < d.Count(); ++k)
    {
      this->sweeps.push_back(MakeSweep(d.world[k], g, s));
      if (this->partner[k] < 0 || this->partner[k] > k) // the directions swept (with their opposites)
      {
        this->sweeps.back().Tabulate(maxTau);
      }
    }
  }
  State(const State& other)
    : State(other.grid, other.settings, other.directions, 0.0)
  {
    this->sweeps = other.sweeps; // the tables; the buffers are new
  }

  template <int L>
  void Run(SweepWorkspace<L, double>& workspace, const Volume& tau, const Volume& emission,
    const std::vector<IndexBox>& emitters, float scale, Volume& glow, bool onlyEmittingLines) const;
};

template <int L>
void AmbientEmissionSweeper::State::Run(SweepWorkspace<L, double>& workspace, const Volume& tau, const Volume& emission,
  const std::vector<IndexBox>& emitters, float scale, Volume& glow, bool onlyEmittingLines) const
{
  std::vector<Cluster> clusters;
  for (const IndexBox& box : emitters)
  {
    Cluster c;
    c.source = box.Clipped(this->grid.dims);
    if (c.source.Empty())
    {
      continue;
    }
    if (onlyEmittingLines)
    {
      c.emitting = EmittingVoxels(emission, c.source);
    }
    for (const auto& w : this->sweeps)
    {
      c.boxes.push_back(DirectionReach(c.source, w, this->settings, this->grid));
    }
    clusters.push_back(std::move(c));
  }
  const RayDirections& d = this->directions;
  for (int k = 0; k < d.Count() && !clusters.empty(); ++k)
  {
    const int j = this->partner[k];
    if (j >= 0 && j < k)
    {
      continue; // swept with its opposite
    }
    for (const Cluster& c : clusters)
    {
      SweepDirection<3, L>(tau, &emission, j >= 0 ? c.boxes[k].United(c.boxes[j]) : c.boxes[k], this->sweeps[k],
        this->settings, scale * d.weights[k], glow, workspace, onlyEmittingLines ? &c.emitting : nullptr,
        j >= 0 ? scale * d.weights[j] : -1.0);
    }
  }
}

AmbientEmissionSweeper::AmbientEmissionSweeper() = default;

AmbientEmissionSweeper::AmbientEmissionSweeper(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions)
{
  ValidateLaoInputs(tau, settings, directions);
  const double maxTau = *std::max_element(tau.Data().begin(), tau.Data().end());
  this->S = std::make_unique<State>(tau.GetGeometry(), settings, directions, maxTau);
}

AmbientEmissionSweeper::AmbientEmissionSweeper(const AmbientEmissionSweeper& other)
  : S(other.S ? std::make_unique<State>(*other.S) : nullptr)
{
}

AmbientEmissionSweeper& AmbientEmissionSweeper::operator=(const AmbientEmissionSweeper& other)
{
  if (this != &other)
  {
    this->S = other.S ? std::make_unique<State>(*other.S) : nullptr;
  }
  return *this;
}

AmbientEmissionSweeper::AmbientEmissionSweeper(AmbientEmissionSweeper&&) noexcept = default;
AmbientEmissionSweeper& AmbientEmissionSweeper::operator=(AmbientEmissionSweeper&&) noexcept = default;
AmbientEmissionSweeper::~AmbientEmissionSweeper() = default;

const EmissionReach& AmbientEmissionSweeper::Reach() const
{
  if (!this->S)
  {
    throw InputError("LAO: the emission sweeps are not prepared");
  }
  return this->S->reach;
}

void AmbientEmissionSweeper::Accumulate(const Volume& tau, const Volume& emission,
  const std::vector<IndexBox>& clusters, float scale, Volume& glow, LinePasses passes)
{
  this->Run(tau, emission, clusters, scale, glow, passes, true);
}

void AmbientEmissionSweeper::Run(const Volume& tau, const Volume& emission, const std::vector<IndexBox>& clusters,
  float scale, Volume& glow, LinePasses passes, bool onlyEmittingLines)
{
  const Geometry& g = tau.GetGeometry();
  if (!this->S || !g.SameGrid(this->S->grid) || tau.GetComponents() != 1)
  {
    throw InputError("LAO: the emission sweeps were prepared for another extinction grid");
  }
  if (emission.GetComponents() != 3 || !emission.GetGeometry().SameGrid(g) || glow.GetComponents() != 3 ||
    !glow.GetGeometry().SameGrid(g))
  {
    throw InputError("LAO: emission and its ambient light must be RGB on the extinction's grid");
  }
  if (passes == LinePasses::Scalar)
  {
    this->S->template Run<1>(*this->S->scalar, tau, emission, clusters, scale, glow, onlyEmittingLines);
  }
  else
  {
    this->S->template Run<VectorLanes>(*this->S->vector, tau, emission, clusters, scale, glow, onlyEmittingLines);
  }
}

void AccumulateAmbientEmission(const Volume& tau, const Volume& emission, const IndexBox& emitters,
  const LaoSettings& settings, const RayDirections& directions, float scale, Volume& glow)
{
  AccumulateAmbientEmission(tau, emission, std::vector<IndexBox>{ emitters }, settings, directions, scale, glow);
}

void AccumulateAmbientEmission(const Volume& tau, const Volume& emission, const std::vector<IndexBox>& clusters,
  const LaoSettings& settings, const RayDirections& directions, float scale, Volume& glow, LinePasses passes)
{
  ValidateLaoInputs(tau, settings, directions);
  // The tables need the largest extinction the sweeps can meet: within the clusters' reach.
  const EmissionReach reach = AmbientEmissionReach(tau.GetGeometry(), settings, directions);
  double maxTau = 0.0;
  for (const IndexBox& box : clusters)
  {
    const IndexBox around = reach.Around(box.Clipped(tau.GetGeometry().dims), tau.GetGeometry().dims);
    maxTau = around.Empty() ? maxTau : std::max(maxTau, MaxWithin(tau, around));
  }
  AmbientEmissionSweeper sweeper;
  sweeper.S = std::make_unique<AmbientEmissionSweeper::State>(tau.GetGeometry(), settings, directions, maxTau);
  sweeper.Accumulate(tau, emission, clusters, scale, glow, passes);
}

Volume AmbientEmissionFast(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions, LinePasses passes)
{
  Volume glow(tau.GetGeometry(), 3);
  AmbientEmissionSweeper sweeper(tau, settings, directions);
  sweeper.Run(tau, emission, { IndexBox::Whole(tau.GetGeometry().dims) }, 1.0f, glow, passes, false);
  return glow;
}

} // namespace neuroglow
