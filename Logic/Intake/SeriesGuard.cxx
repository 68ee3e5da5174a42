#include "SeriesGuard.h"

#include <cmath>

namespace neuroglow
{
namespace
{
std::string Size(const Geometry& g)
{
  char text[128];
  std::snprintf(text, sizeof(text), "%dx%dx%d of %.3gx%.3gx%.3g mm", g.dims[0], g.dims[1], g.dims[2], g.spacing[0],
    g.spacing[1], g.spacing[2]);
  return text;
}
} // namespace

std::string SeriesGuard::Refusal(const AcquiredVolume& volume)
{
  const Geometry& g = volume.volume.GetGeometry();
  if (!this->HaveFirst)
  {
    this->HaveFirst = true;
    this->SeriesName = volume.series;
    this->First = g;
    return {};
  }
  if (volume.series != this->SeriesName)
  {
    return "another series (" + volume.series + ", the run is " + this->SeriesName + "); ignored";
  }
  bool same = g.dims == this->First.dims;
  for (int a = 0; a < 3; ++a)
  {
    same = same && std::abs(g.spacing[a] - this->First.spacing[a]) < 1e-3;
  }
  if (!same)
  {
    return "grid " + Size(g) + " differs from the run's " + Size(this->First) + " (sequence changed mid-run); refused";
  }
  return {};
}

} // namespace neuroglow
