#pragma once
// What the subject does when, as the analysis models it: named conditions, each a list of
// events (onset and duration in s on the run's clock, which starts at the run's first
// acquisition), or the periodic block shortcut (BlockParadigm: one condition, "task", for
// ever). A condition's expected BOLD response is its boxcar convolved with CanonicalHrf,
// scaled so that a sustained event reaches 1. A contrast weighs the conditions; the default
// (empty weights) is every condition +1 against the implicit baseline, the time in which no
// event runs. Rest, baseline, fixation and null rows of a design file are that baseline:
// they are not conditions (DesignFiles.h).

#include "Paradigm.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

struct DesignEvent
{
  double onsetS = 0.0, durationS = 0.0;
  int condition = 0; // index into TaskDesign::Conditions()
};

class TaskDesign
{
public:
  /// The default block paradigm (BlockParadigm's: equal blocks of its DefaultPeriodS, task first).
  TaskDesign();
  static TaskDesign Periodic(const BlockParadigm& blocks);
  /// Throws InputError when there is no condition, an event names no condition, or an onset
  /// or duration is not finite or a duration negative.
  static TaskDesign FromEvents(std::vector<std::string> conditions, std::vector<DesignEvent> events);

  bool IsPeriodic() const { return this->Blocks.has_value(); }
  /// The block paradigm of a periodic design (nullptr otherwise).
  const BlockParadigm* Paradigm() const { return this->Blocks ? &*this->Blocks : nullptr; }
  const std::vector<std::string>& Conditions() const { return this->Names; }
  int ConditionCount() const { return static_cast<int>(this->Names.size()); }

  /// The events within [fromS, toS), clipped to it, in onset order (periodic: its task blocks).
  std::vector<DesignEvent> Events(double fromS, double toS) const;
  /// Whether an event of `condition` runs at t (s).
  bool Active(int condition, double tSeconds) const;
  /// Expected BOLD response of a condition at t (s); a sustained event reaches 1. An event of
  /// duration 0 (an impulse) is modelled as lasting 1 s.
  double Response(int condition, double tSeconds) const;
  /// d Response / dt (per s): the temporal-derivative regressor (absorbs small HRF delays).
  double ResponseDerivative(int condition, double tSeconds) const;

  /// Contrast weights per condition from "A", "A-B", "A+B-C" (condition names; a name that
  /// itself holds + or - is matched whole first). "" gives every condition +1. Throws
  /// InputError naming an unknown condition and listing the known ones.
  std::vector<double> Contrast(const std::string& spec) const;
  /// The weights in use: `weights`, or every condition +1 when empty. Throws InputError when
  /// their number is not the number of conditions or all are 0.
  std::vector<double> Weights(const std::vector<double>& weights) const;
  /// sum_c w_c Response(c, t): the response the contrast expects (gives a map its sign).
  double ContrastResponse(const std::vector<double>& weights, double tSeconds) const;
  /// The subject's cue: an event of a condition with positive weight runs at t.
  bool IsTask(const std::vector<double>& weights, double tSeconds) const;

  /// BIDS events.tsv rows (onset, duration, trial_type) for [fromS, toS); a periodic design
  /// also lists its rest blocks (as "rest", which reading takes as the baseline).
  void WriteEventsTsv(std::ostream& out, double fromS, double toS) const;

private:
  struct Empty
  {
  };
  explicit TaskDesign(Empty) {}

  std::optional<BlockParadigm> Blocks;
  std::vector<std::string> Names;
  std::vector<DesignEvent> Sorted; // events by onset (not used when periodic)
  double LongestS = 0.0;           // the longest event's duration

  /// Events of `condition` that can affect the response at t (onset within one HRF length plus
  /// the longest event before it).
  template <typename Visit>
  void ForEventsNear(int condition, double tSeconds, Visit&& visit) const;
};

} // namespace neuroglow
