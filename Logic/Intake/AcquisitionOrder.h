#pragma once
// Puts volumes back into acquisition order when files arrive out of order. A volume is held
// until the one before it has arrived, or until `gapWait` seconds have passed since it
// arrived: then the missing ones are declared a gap (`missingBefore`) and the run goes on.
// The very first volume is held for `gapWait` too, since a lower acquisition number may
// still be on its way. A volume whose turn has passed is delivered at once, flagged `late`,
// so that it is still recorded; one whose index was already taken is a duplicate.

#include "AcquiredVolume.h"

#include <map>
#include <set>
#include <vector>

namespace neuroglow
{

class AcquisitionOrder
{
public:
  /// gapWait in seconds; 0 delivers every volume as soon as it arrives.
  explicit AcquisitionOrder(double gapWaitSeconds);

  /// Holds a volume. Returns false, keeping nothing, when its index was delivered or is
  /// held already (a duplicate).
  bool Add(AcquiredVolume volume);
  /// The volumes whose turn has come by `now`, in order.
  std::vector<AcquiredVolume> Ready(SteadyTime now);
  /// Everything still held, in order, gaps declared (at the end of a run).
  std::vector<AcquiredVolume> Flush();
  /// When Ready() may next have something to give (or max() when nothing is held).
  SteadyTime NextDeadline() const;
  std::size_t Held() const { return this->Pending.size(); }

private:
  std::vector<AcquiredVolume> Release(SteadyTime now, bool all);

  std::chrono::steady_clock::duration GapWait;
  std::map<long, AcquiredVolume> Pending;
  std::vector<AcquiredVolume> LateOnes;
  std::set<long> Delivered;
  bool Started = false;
  long Next = 0;
};

} // namespace neuroglow
