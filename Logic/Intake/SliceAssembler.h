#pragma once
// Assembles a classic DICOM series (one slice per file, as GE exports) into volumes. Slices are
// grouped by acquisition; a group is a volume when it holds the expected number of slices:
// the files' Images in Acquisition, else the folder's `slices` option, else the count of the
// first group once it has been quiet for `quietSeconds` while a later group was arriving.

#include "AcquiredVolume.h"

#include <map>
#include <string>
#include <vector>

namespace neuroglow
{

class SliceAssembler
{
public:
  /// slicesPerVolume 0: from the files, or learned from the first volume.
  SliceAssembler(long slicesPerVolume, double quietSeconds);

  /// Adds one slice (`slice.volume` has one slice) of acquisition `slice.index`. Returns false
  /// for a second slice at the same position of the same acquisition.
  bool Add(AcquiredVolume slice, long imagesInAcquisition);
  /// Volumes that are complete by `now`. Groups that do not stack into a grid are dropped
  /// with a line in `problems`.
  std::vector<AcquiredVolume> Complete(SteadyTime now, std::vector<std::string>& problems);
  long SlicesPerVolume() const { return this->Expected; }

private:
  struct Group
  {
    std::vector<AcquiredVolume> slices;
    SteadyTime lastArrival{};
  };
  std::map<long, Group> Groups;
  long Expected = 0;
  std::chrono::steady_clock::duration Quiet;
};

} // namespace neuroglow
