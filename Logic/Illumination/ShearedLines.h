#pragma once
// The geometry of the sheared-ray sweep (ShearedRayLao.h): for one direction, which grid axis
// is swept slice by slice, how its rays discretise [a, R], where its sheared lines run through
// a box of the grid and where each line keeps its results. Internal to ShearedRayLao.cxx.

#include "IndexBox.h"
#include "LaoSettings.h"
#include "Volume.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <type_traits>
#include <utility>
#include <vector>

namespace neuroglow::sheared
{

/// One direction's sweep through a box of the grid, and how it discretises [a, R].
struct Sweep
{
  int lateral[2] = { 0, 1 };      // the sheared axes
  int sweep = 2;                  // the axis advanced one slice per step
  int sign = 1;                   // +1: slices in increasing index order
  double sigma[2] = { 0.0, 0.0 }; // sideways shift per step, voxels
  double slice = 1.0;             // mm per slice along the ray
  int substeps = 1;               // steps per slice
  double h = 1.0;                 // mm per step
  int offsetWhole = 0;            // whole steps to an interval's representative sample
  double offsetFrac = 0.0;        // and the fraction of a step beyond
  int full = 0;                   // whole intervals of length h inside [a, R]
  double rest = 0.0;              // length of the last, partial interval, mm
  double referenceStep = 1.0;     // D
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

  // exp(-tau h), Weight(tau, h) and Weight(tau, rest) tabulated over [0, max tau], linear
  // between nodes (relative error below 1e-6), so a step costs no exponential. A node holds
  // each value and its difference to the next node's, all in one cache line.
  struct alignas(64) Node
  {
    double v[8]; // decay, its slope, weight, its slope, rest weight, its slope
  };
  struct alignas(32) NodeF // the same in float, for the float passes (AL)
  {
    float v[8];
  };
  double tableStep = 1.0, inverseTableStep = 1.0;
  std::vector<Node> table;
  std::vector<NodeF> tableF;

  void Tabulate(double maxTau)
  {
    const int nodes = 2048;
    this->tableStep = std::max(maxTau, 1e-6) / (nodes - 1);
    this->inverseTableStep = 1.0 / this->tableStep;
    std::vector<std::array<double, 3>> values(nodes + 1);
    for (int n = 0; n <= nodes; ++n)
    {
      const double tau = n * this->tableStep;
      values[n] = { { std::exp(-tau * this->h), this->Weight(tau, this->h),
        this->rest > 0.0 ? this->Weight(tau, this->rest) : 0.0 } };
    }
    this->table.assign(nodes, Node{});
    this->tableF.assign(nodes, NodeF{});
    for (int n = 0; n < nodes; ++n)
    {
      for (int k = 0; k < 3; ++k)
      {
        this->table[n].v[2 * k] = values[n][k];
        this->table[n].v[2 * k + 1] = values[n + 1][k] - values[n][k];
        this->tableF[n].v[2 * k] = static_cast<float>(values[n][k]);
        this->tableF[n].v[2 * k + 1] = static_cast<float>(values[n + 1][k]) - static_cast<float>(values[n][k]);
      }
    }
  }
  /// Node i's values in the precision of the pass.
  template <typename R>
  const R* NodeValues(int i) const
  {
    if constexpr (std::is_same_v<R, float>)
    {
      return this->tableF[i].v;
    }
    else
    {
      return this->table[i].v;
    }
  }
  /// Where tau falls in the table: node i and the fraction f beyond it. Clamped before the
  /// conversion (a tau beyond the table takes its last node's line); an int index converts
  /// in vector registers, a size_t does not.
  template <typename R>
  void Locate(R tau, int& i, R& f) const
  {
    const R last = static_cast<R>(this->table.size() - 1);
    const R x = std::min(std::max(tau * static_cast<R>(this->inverseTableStep), R(0)), last);
    i = static_cast<int>(x);
    f = x - static_cast<R>(i);
  }
  /// decay, weight and partial-interval weight at extinction tau.
  void Lookup(double tau, double& decay, double& weight, double& restWeight) const
  {
    int i;
    double f;
    this->Locate(tau, i, f);
    const double* a = this->table[i].v;
    decay = a[0] + f * a[1];
    weight = a[2] + f * a[3];
    restWeight = a[4] + f * a[5];
  }
};

/// The sweep of direction `world` (RAS unit vector); call Tabulate before integrating.
inline Sweep MakeSweep(const Eigen::Vector3d& world, const Geometry& g, const LaoSettings& s)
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
inline std::pair<int, int> StepsWithin(const std::vector<int>& steps, int count, int start, int lo, int hi)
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
/// slice m, line points sit at lateral n + frac for n = -1 .. n0 - 1 (and likewise across);
/// a line's cells in consecutive slices move by at most one cell (the sweep axis is the
/// direction's largest component, so |sigma| <= 1). The cells of one row of lines (one y0)
/// are stored slice after slice, so a line's results lie a row of cells apart from one step
/// to the next, not a whole slice.
struct ShearedLines
{
  int slices = 0, q = 1, steps = 0, sign = 1;
  std::vector<int> whole[2];                                        // per step
  std::vector<double> frac[2];                                      // per step
  std::vector<int> sliceWhole[2];                                   // per slice
  std::vector<int> stepSlice;                                       // slice m of step t
  std::vector<double> stepBetween;                                  // fraction of the way to slice m + 1
  int lo0 = 0, hi0 = -1, lo1 = 0, hi1 = -1, lines0 = 0, lines1 = 0; // line starts
  int cells0 = 0, cells1 = 0;                                       // result grid per slice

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
  /// Cells of one channel: all slices' result grids.
  std::size_t Plane() const { return static_cast<std::size_t>(this->cells0) * this->lines1 * this->slices; }
  /// Where the cells of the row of lines y0 start in slice m.
  std::size_t RowStart(int m, int y0) const
  {
    return (static_cast<std::size_t>(y0 - this->lo1) * this->slices + m) * this->cells0;
  }
  /// The cell of line (x0, y0) in slice m (signed: a neighbour of a line with cells there may
  /// have none, and its index is then outside the row).
  std::ptrdiff_t Cell(int m, int x0, int y0) const
  {
    return static_cast<std::ptrdiff_t>(this->RowStart(m, y0)) + (x0 + this->sliceWhole[0][m] + 1);
  }
};

} // namespace neuroglow::sheared
