#pragma once
// Keeps a run to one series and one grid: the first volume accepted defines both; a volume of
// another series, or with other dimensions or voxel size (a sequence changed mid-run), is
// refused with the reason, so that motion correction never meets two geometries.

#include "AcquiredVolume.h"

#include <string>

namespace neuroglow
{

class SeriesGuard
{
public:
  /// Empty when `volume` belongs to the run, else a one-line reason it does not.
  std::string Refusal(const AcquiredVolume& volume);
  bool Started() const { return this->HaveFirst; }
  const std::string& Series() const { return this->SeriesName; }

private:
  bool HaveFirst = false;
  std::string SeriesName;
  Geometry First;
};

} // namespace neuroglow
