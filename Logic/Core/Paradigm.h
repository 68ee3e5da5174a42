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

/// The default block design (TaskDesign's, the session's, the simulator's): 40 s periods of
/// equal task and rest blocks, task first.
struct BlockParadigm
{
  static constexpr double DefaultPeriodS = 40.0;

  double periodS = DefaultPeriodS;     // one task block plus one rest block
  double taskS = 0.5 * DefaultPeriodS; // task block length (the rest block fills the period)
  bool taskFirst = true;               // the run starts with a task block

  /// Equal task and rest blocks of `periodS` (the usual block design and the default's shape).
  static BlockParadigm EqualBlocks(double periodS, bool taskFirst = true);

  /// The paradigm's angular frequency, radians per s (2 Pi / period).
  double AngularFrequency() const;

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
