#include "SliceAssembler.h"

#include "DicomFile.h"
#include "InputError.h"

#include <algorithm>

namespace neuroglow
{

SliceAssembler::SliceAssembler(long slicesPerVolume, double quietSeconds)
  : Expected(std::max(0L, slicesPerVolume))
  , Quiet(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::max(0.0, quietSeconds))))
{
}

bool SliceAssembler::Add(AcquiredVolume slice, long imagesInAcquisition)
{
  if (this->Expected == 0 && imagesInAcquisition > 0)
  {
    this->Expected = imagesInAcquisition;
  }
  Group& group = this->Groups[slice.index];
  const auto& o = slice.volume.GetGeometry().origin;
  for (const AcquiredVolume& other : group.slices)
  {
    const auto& p = other.volume.GetGeometry().origin;
    if (std::abs(p[0] - o[0]) + std::abs(p[1] - o[1]) + std::abs(p[2] - o[2]) < 1e-3)
    {
      return false;
    }
  }
  group.lastArrival = std::max(group.lastArrival, slice.arrival);
  group.slices.push_back(std::move(slice));
  return true;
}

std::vector<AcquiredVolume> SliceAssembler::Complete(SteadyTime now, std::vector<std::string>& problems)
{
  if (this->Expected == 0 && this->Groups.size() > 1)
  {
    const Group& first = this->Groups.begin()->second;
    if (now - first.lastArrival >= this->Quiet)
    {
      this->Expected = static_cast<long>(first.slices.size());
    }
  }
  std::vector<AcquiredVolume> volumes;
  for (auto it = this->Groups.begin(); it != this->Groups.end();)
  {
    Group& group = it->second;
    if (this->Expected == 0 || static_cast<long>(group.slices.size()) < this->Expected)
    {
      ++it;
      continue;
    }
    const std::string what = "acquisition " + std::to_string(it->first);
    if (static_cast<long>(group.slices.size()) > this->Expected)
    {
      problems.push_back(what + ": " + std::to_string(group.slices.size()) + " slices where " +
        std::to_string(this->Expected) + " make a volume; refused");
      it = this->Groups.erase(it);
      continue;
    }
    AcquiredVolume volume = group.slices.front();
    volume.arrival = group.lastArrival;
    std::vector<Volume> slices;
    for (AcquiredVolume& s : group.slices)
    {
      slices.push_back(std::move(s.volume));
    }
    try
    {
      volume.volume = StackSlices(std::move(slices), what);
      volumes.push_back(std::move(volume));
    }
    catch (const InputError& e)
    {
      problems.push_back(std::string(e.what()) + "; refused");
    }
    it = this->Groups.erase(it);
  }
  return volumes;
}

} // namespace neuroglow
