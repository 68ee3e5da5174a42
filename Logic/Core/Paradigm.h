#pragma once
// The block paradigm of a task fMRI run and its expected BOLD response.
// Time t is in seconds from the start of the run; volume a is taken at t = a * TR (the start
// of its acquisition), the same convention the activity analysis uses.

#include <vector>

namespace neuroglow
{

/// SPM's canonical double-gamma haemodynamic response (peak ~5 s, undershoot ~15 s), per s.
double CanonicalHrf(double tSeconds);

/// One block of the paradigm, s from the start of the run.
struct ParadigmBlock
{
  double onsetS = 0.0, durationS = 0.0;
  bool task = false;
};

struct BlockParadigm
{
  double periodS = 40.0; // one task block plus one rest block
  double taskS = 20.0;   // task block length (the rest block fills the period)
  bool taskFirst = true; // the run starts with a task block

  /// True during a task block.
  bool IsTask(double tSeconds) const;
  /// Boxcar: 1 during task, 0 during rest (0 before t = 0).
  double Boxcar(double tSeconds) const;
  /// The blocks within [fromS, toS) (from 0 at the earliest), clipped to it, in onset order.
  std::vector<ParadigmBlock> Blocks(double fromS, double toS) const;
  /// Boxcar convolved with CanonicalHrf, scaled so a sustained task block reaches 1.
  double Response(double tSeconds) const;
};

} // namespace neuroglow
