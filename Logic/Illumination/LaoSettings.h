#pragma once
// Parameters of local ambient occlusion (../shared/notes/method.md): K rays per voxel,
// each sampled in S steps from offset a to radius R (millimetres, world space).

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

  /// Step D = (R - a) / S, mm.
  double StepMm() const { return (this->radiusMm - this->offsetMm) / this->steps; }

  /// Throws InputError (naming the parameter) unless K >= 1, S >= 1 and 0 <= a < R,
  /// all finite and within sane limits (K <= 4096, S <= 4096, R <= 1000 mm).
  void Validate() const;
};

} // namespace neuroglow
