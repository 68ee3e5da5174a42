#include "AcquisitionOrder.h"

#include <algorithm>

namespace neuroglow
{

AcquisitionOrder::AcquisitionOrder(double gapWaitSeconds)
  : GapWait(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::max(0.0, gapWaitSeconds))))
{
}

bool AcquisitionOrder::Add(AcquiredVolume volume)
{
  const long index = volume.index;
  if (this->Delivered.count(index) || this->Pending.count(index))
  {
    return false;
  }
  if (this->Started && index < this->Next)
  {
    volume.late = true;
    this->Delivered.insert(index);
    this->LateOnes.push_back(std::move(volume));
    return true;
  }
  this->Pending.emplace(index, std::move(volume));
  return true;
}

std::vector<AcquiredVolume> AcquisitionOrder::Ready(SteadyTime now)
{
  return this->Release(now, false);
}

std::vector<AcquiredVolume> AcquisitionOrder::Flush()
{
  return this->Release(SteadyTime::max(), true);
}

std::vector<AcquiredVolume> AcquisitionOrder::Release(SteadyTime now, bool all)
{
  std::vector<AcquiredVolume> out = std::move(this->LateOnes);
  this->LateOnes.clear();
  auto waitedEnough = [&](const AcquiredVolume& v) { return all || now - v.arrival >= this->GapWait; };
  if (!this->Started && !this->Pending.empty())
  {
    const auto earliest = std::min_element(this->Pending.begin(), this->Pending.end(),
      [](const auto& a, const auto& b) { return a.second.arrival < b.second.arrival; });
    if (!waitedEnough(earliest->second))
    {
      return out;
    }
    this->Started = true;
    this->Next = this->Pending.begin()->first;
  }
  while (!this->Pending.empty())
  {
    auto lowest = this->Pending.begin();
    if (lowest->first != this->Next)
    {
      if (!waitedEnough(lowest->second))
      {
        break;
      }
      lowest->second.missingBefore = lowest->first - this->Next;
    }
    this->Next = lowest->first + 1;
    this->Delivered.insert(lowest->first);
    out.push_back(std::move(lowest->second));
    this->Pending.erase(lowest);
  }
  return out;
}

SteadyTime AcquisitionOrder::NextDeadline() const
{
  if (!this->LateOnes.empty())
  {
    return SteadyTime::min();
  }
  if (this->Pending.empty())
  {
    return SteadyTime::max();
  }
  if (!this->Started)
  {
    SteadyTime earliest = SteadyTime::max();
    for (const auto& [index, v] : this->Pending)
    {
      earliest = std::min(earliest, v.arrival);
    }
    return earliest + this->GapWait;
  }
  const auto& lowest = this->Pending.begin()->second;
  return this->Pending.begin()->first == this->Next ? SteadyTime::min() : lowest.arrival + this->GapWait;
}

} // namespace neuroglow
