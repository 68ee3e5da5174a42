#include "RunQuality.h"

#include "BrainMask.h"
#include "InputError.h"

#include <algorithm>
#include <cmath>

namespace neuroglow
{
namespace
{
double Median(std::vector<double> v)
{
  if (v.empty())
  {
    return 0.0;
  }
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
} // namespace

RunQuality::RunQuality(double fdThresholdMm)
  : FdThreshold(fdThresholdMm)
{
}

const VolumeQuality& RunQuality::Add(long index, double timeS, const Volume& realigned, double fdMm)
{
  const auto& v = realigned.Data();
  if (this->Done.empty())
  {
    const BrainMask mask = AutomaticBrainMask(realigned);
    this->Grid = realigned.GetGeometry();
    this->Brain = mask.inside;
    this->BrainVoxels = mask.count;
    this->Mean.assign(v.size(), 0.0);
    this->M2.assign(v.size(), 0.0);
  }
  else if (!realigned.GetGeometry().SameGrid(this->Grid, 1e-3) || realigned.GetComponents() != 1)
  {
    throw InputError("quality: acquisition " + std::to_string(index) + " is not on the run's grid");
  }
  // Only the volume right after a fresh spike is judged against the one before it (the
  // return from a one-volume spike). When that one is still far off, the signal has moved to
  // a new level (a head that stayed where it jumped): the next is judged against it again,
  // else every later volume would be measured from the old level and flagged for ever.
  const bool afterSpike = !this->Done.empty() && this->Done.back().spike && !this->JudgedAfterSpike;
  double sum = 0.0, change = 0.0, changeFromBefore = 0.0;
  ++this->Count;
  for (std::size_t n = 0; n < v.size(); ++n)
  {
    if (!this->Brain[n])
    {
      continue;
    }
    const double x = v[n];
    sum += x;
    if (!this->Previous.empty())
    {
      const double d = x - this->Previous[n];
      change += d * d;
    }
    if (afterSpike)
    {
      const double d = x - this->BeforeSpike[n];
      changeFromBefore += d * d;
    }
    const double delta = x - this->Mean[n];
    this->Mean[n] += delta / static_cast<double>(this->Count);
    this->M2[n] += delta * (x - this->Mean[n]);
  }
  const double mean = sum / static_cast<double>(this->BrainVoxels);
  if (this->Done.empty())
  {
    this->FirstMean = mean;
  }
  VolumeQuality q;
  q.index = index;
  q.timeS = timeS;
  q.fdMm = fdMm;
  q.globalPercent = this->FirstMean != 0.0 ? 100.0 * mean / this->FirstMean : 0.0;
  if (!this->Previous.empty() && this->FirstMean > 0.0)
  {
    const double scale = 100.0 / this->FirstMean / std::sqrt(static_cast<double>(this->BrainVoxels));
    q.dvarsPercent = scale * std::sqrt(change);
    std::vector<double> before;
    for (const VolumeQuality& d : this->Done)
    {
      if (d.dvarsPercent > 0.0 && !d.spike)
      {
        before.push_back(d.dvarsPercent);
      }
    }
    const double judged = afterSpike ? scale * std::sqrt(changeFromBefore) : q.dvarsPercent;
    q.spike = static_cast<int>(before.size()) >= SpikeHistoryMin && judged > SpikeFactor * Median(before);
  }
  q.highMotion = fdMm > this->FdThreshold;
  if (q.spike && !afterSpike)
  {
    this->BeforeSpike = std::move(this->Previous);
  }
  this->JudgedAfterSpike = afterSpike;
  this->Previous = v;
  this->Done.push_back(q);
  return this->Done.back();
}

Volume RunQuality::TsnrMap() const
{
  Volume tsnr(this->Grid);
  if (this->Count < 2)
  {
    return tsnr;
  }
  for (std::size_t n = 0; n < this->Mean.size(); ++n)
  {
    const double sd = std::sqrt(this->M2[n] / static_cast<double>(this->Count - 1));
    if (this->Brain[n] && sd > 0.0)
    {
      tsnr.Data()[n] = static_cast<float>(this->Mean[n] / sd);
    }
  }
  return tsnr;
}

nlohmann::json RunQuality::Summary(const Volume* shown) const
{
  std::vector<double> fd, dvars, brainTsnr, shownTsnr;
  long censored = 0, spikes = 0;
  for (const VolumeQuality& q : this->Done)
  {
    fd.push_back(q.fdMm);
    if (q.dvarsPercent > 0.0)
    {
      dvars.push_back(q.dvarsPercent);
    }
    censored += q.highMotion ? 1 : 0;
    spikes += q.spike ? 1 : 0;
  }
  const Volume tsnr = this->TsnrMap();
  const bool compare = shown && shown->GetGeometry().SameGrid(this->Grid, 1e-3);
  for (std::size_t n = 0; n < tsnr.Data().size(); ++n)
  {
    if (this->Brain.empty() || !this->Brain[n])
    {
      continue;
    }
    brainTsnr.push_back(tsnr.Data()[n]);
    if (compare && shown->Data()[n] != 0.0f)
    {
      shownTsnr.push_back(tsnr.Data()[n]);
    }
  }
  double fdSum = 0.0;
  for (double f : fd)
  {
    fdSum += f;
  }
  nlohmann::json s = { { "volumes", this->Done.size() }, { "fd_threshold_mm", this->FdThreshold },
    { "censored_fd", censored }, { "spikes", spikes },
    { "fd_mean_mm", fd.empty() ? 0.0 : fdSum / static_cast<double>(fd.size()) },
    { "fd_max_mm", fd.empty() ? 0.0 : *std::max_element(fd.begin(), fd.end()) },
    { "dvars_median_percent", Median(dvars) }, { "tsnr_median_brain", Median(brainTsnr) },
    { "brain_voxels", this->BrainVoxels } };
  if (compare)
  {
    s["tsnr_median_shown"] = Median(shownTsnr);
    s["shown_voxels"] = shownTsnr.size();
  }
  return s;
}

} // namespace neuroglow
