#pragma once
// Parameters of local ambient occlusion (docs/method.md): K rays per voxel,
// each sampled in S steps from offset a to radius R (millimetres, world space).

#include "RayDirections.h"
#include "Volume.h"

#include <string>

namespace neuroglow
{

struct LaoSettings
{
  int rays = 32;          // K
  double radiusMm = 16.0; // R
  double offsetMm = 0.4;  // a: skips the voxel's own immediate surroundings
  int steps = 31;         // S
  /// The fast method's step along its rays (mm), rounded so that a whole number of steps
  /// spans one slice; 0 takes one slice per step (fastest, coarsest). The reference always
  /// steps by D.
  double sweepStepMm = 0.0;
  /// AE (the glow) is integrated on a grid this many times coarser than the T1's and
  /// interpolated back; the emission comes from fMRI voxels of a few mm, so 2 loses little
  /// and is 8 times less work. 1: the T1's own grid. AL always uses the T1's grid.
  int emissionGridFactor = 1;

  /// Step D = (R - a) / S, mm.
  double StepMm() const { return (this->radiusMm - this->offsetMm) / this->steps; }

  /// Throws InputError (naming the parameter) unless K >= 1, S >= 1 and 0 <= a < R,
  /// all finite and within sane limits (K <= 4096, S <= 4096, R <= 1000 mm), the sweep step
  /// >= 0 and the emission grid factor 1..4.
  void Validate() const;
};

/// The inputs every LAO integrator takes: valid settings, a non-empty scalar extinction
/// volume and at least one weighted ray direction; throws InputError otherwise.
void ValidateLaoInputs(const Volume& tau, const LaoSettings& settings, const RayDirections& directions);

} // namespace neuroglow
