#pragma once
// Fast local ambient occlusion: O(N K) instead of the reference's O(N K S).
//
// For each direction d the volume is swept slice by slice along the grid axis closest to d.
// A ray that advances one slice per step (or a whole number of steps per slice, see
// LaoSettings::sweepStepMm) moves by a fixed fractional amount sideways, so all rays of one
// direction form a sheared grid of lines, and the rays from consecutive points of one line
// share all but one sample: a backward pass along each line evaluates the window [a, R] for
// every point from the next point's value,
//   F(p) = g_p + e_p (F(p+1) - g_{p+n} T(p+1, p+n)),
// where the subtracted term is the window's last (never a long prefix sum) and e_p <= 1, so
// rounding errors shrink rather than grow; T(p+1, p+n) is a product of the window's decays
// (block-wise prefix and suffix products: no division, no exponential of a long sum). Samples
// along a line are the trilinear values of the field at its points (bilinear in a slice, as
// the reference's trilinear sampling gives there); the results are interpolated back to the
// voxel centres of each slice (bilinear). Lines are gathered in tiles of neighbours, slice by
// slice, so the reads stay in cache. A direction and its opposite (FibonacciDirections has
// both) share the lines: each line's samples are walked once each way.
//
// Between its points a line treats tau (and the emission) as constant on intervals
// [a + m h, a + (m+1) h] (h = one step along d, mm), each with the value at the centroid of
// the reference's samples in it, weighted as the reference's S steps of D = (R - a) / S weigh
// such an interval: D (1 - exp(-tau h)) / (1 - exp(-tau D)). In a uniform medium this is the
// reference's sum exactly. The stated bound (tested on Colin27 and against numpy): mean
// |AL - reference| <= 0.015 with one slice per step, <= 0.01 with 0.5 mm steps.
//
// For the emission only the lines that sample an emitting voxel are swept, each only around
// the steps where it does (its samples gathered within a window's length of them, its walks
// from R before its first emitting interval to its last), and the results are interpolated
// to the voxels, and cleared, only where they were written. For AL likewise only the stretch
// of a line that sees some extinction is walked: the rest is fully lit.
//
// The passes are vectorised across lines: 8 neighbouring lines of a row run side by side as a
// structure of arrays (value u of line l at [u * 8 + l]), so every step of the backward pass
// is one vector operation over the lines instead of a chain of dependent scalar ones; the
// loops are compiled for AVX2 and for generic x86-64 and the one the processor runs is picked
// when the program loads. Without FMA contraction either way, each line's arithmetic is the
// one-line scalar pass's (LinePasses::Scalar); they differ only in rounding where a group's
// lines start or end at different steps. AL runs in float (its error bound is 0.015), AE in
// double (an update adds the glow of a difference, whose last digits must cancel).
//
// Why not rays along lattice vectors through voxel centres (no interpolation at all, the
// method note's sketch): on the real T1 such rays see the voxel values unsmoothed and are
// biased; the 26 lattice directions gave a mean AL error of 0.024 against 256 spread rays,
// the same set turned by 0.15 rad 0.005 (Testing/Benchmarks/illumination/README.md).

#include "IndexBox.h"
#include "LaoSettings.h"
#include "RayDirections.h"
#include "Volume.h"

#include <array>
#include <functional>
#include <memory>
#include <vector>

namespace neuroglow
{

/// Called with the fraction done, 0..1, on the calling thread.
using LaoProgress = std::function<void(double)>;

/// How the passes run: neighbouring lines side by side (the default), or one line at a time
/// (the plain scalar passes, which the tests compare the vectorised ones with).
enum class LinePasses
{
  Vectorised,
  Scalar
};

/// How far AE reaches from the emission: AccumulateAmbientEmission changes AE only within the
/// emitting box grown by `below` / `above` voxels along each axis (R and one step upstream
/// along some direction, plus 3 voxels for the interpolation between lines and voxels).
struct EmissionReach
{
  std::array<int, 3> below{ 0, 0, 0 }, above{ 0, 0, 0 };

  /// The voxels whose AE emission inside `emitters` can change, clipped to `dims`.
  IndexBox Around(const IndexBox& emitters, const std::array<int, 3>& dims) const;
};

/// The reach of AE on `grid` for these settings and directions (independent of the extinction).
EmissionReach AmbientEmissionReach(const Geometry& grid, const LaoSettings& settings, const RayDirections& directions);

/// AL on tau's grid for any ray directions. Multi-threaded over the lines of each direction
/// (vtkSMPTools).
Volume AmbientLightFast(
  const Volume& tau, const LaoSettings& settings, const RayDirections& directions, const LaoProgress& progress = {});
Volume AmbientLightFast(const Volume& tau, const LaoSettings& settings, const RayDirections& directions,
  const LaoProgress& progress, LinePasses passes);

/// Adds `scale` * AE of `emission` (RGB on tau's grid) to `glow` (RGB, same grid). Emission
/// must be zero outside `emitters`: only the sub-volume within reach of that box (R upstream
/// along each direction) is swept, and in it only the lines that sample an emitting voxel,
/// so a small emitting region costs little.
void AccumulateAmbientEmission(const Volume& tau, const Volume& emission, const IndexBox& emitters,
  const LaoSettings& settings, const RayDirections& directions, float scale, Volume& glow);

/// The same for emission in several disjoint boxes (emission zero outside their union), each
/// swept with its own reach: two separate clusters cost their own neighbourhoods, not the
/// box around both. The boxes must not overlap (a voxel in two would be counted twice).
void AccumulateAmbientEmission(const Volume& tau, const Volume& emission, const std::vector<IndexBox>& clusters,
  const LaoSettings& settings, const RayDirections& directions, float scale, Volume& glow,
  LinePasses passes = LinePasses::Vectorised);

/// The AE sweeps of one extinction volume prepared once and kept from one update to the
/// next: the per-direction tables of decay and weights (made for the volume's largest
/// extinction) and the work buffers, so that an update computes no exponential and, after
/// the first, allocates almost nothing. For one user at a time; a copy gets its own buffers.
class AmbientEmissionSweeper
{
public:
  AmbientEmissionSweeper();
  AmbientEmissionSweeper(const Volume& tau, const LaoSettings& settings, const RayDirections& directions);
  AmbientEmissionSweeper(const AmbientEmissionSweeper& other);
  AmbientEmissionSweeper& operator=(const AmbientEmissionSweeper& other);
  AmbientEmissionSweeper(AmbientEmissionSweeper&&) noexcept;
  AmbientEmissionSweeper& operator=(AmbientEmissionSweeper&&) noexcept;
  ~AmbientEmissionSweeper();

  bool Prepared() const { return this->S != nullptr; }
  /// Adds `scale` * AE of `emission` (RGB on tau's grid, zero outside the disjoint boxes
  /// `clusters`) to `glow`, as AccumulateAmbientEmission; `tau` is the volume prepared for.
  void Accumulate(const Volume& tau, const Volume& emission, const std::vector<IndexBox>& clusters, float scale,
    Volume& glow, LinePasses passes = LinePasses::Vectorised);
  /// How far AE reaches from the emission on this grid.
  const EmissionReach& Reach() const;

private:
  void Run(const Volume& tau, const Volume& emission, const std::vector<IndexBox>& clusters, float scale, Volume& glow,
    LinePasses passes, bool onlyEmittingLines);
  struct State;
  std::unique_ptr<State> S;

  friend void AccumulateAmbientEmission(const Volume&, const Volume&, const std::vector<IndexBox>&, const LaoSettings&,
    const RayDirections&, float, Volume&, LinePasses);
  friend Volume AmbientEmissionFast(const Volume&, const Volume&, const LaoSettings&, const RayDirections&, LinePasses);
};

/// AE of `emission` on the whole grid with every line swept: the full recomputation the
/// sparse path is compared with (same result).
Volume AmbientEmissionFast(const Volume& tau, const Volume& emission, const LaoSettings& settings,
  const RayDirections& directions, LinePasses passes = LinePasses::Vectorised);

} // namespace neuroglow
