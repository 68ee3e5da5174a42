#pragma once
// The run's quality as the operator watches it beside the glow, volume by volume, and its
// summary at the end (what a QA report of an fMRI run holds):
//  - FD (mm, Power's, from the motion estimates) and whether it passes the censoring threshold;
//  - DVARS: the RMS over the brain of the change from the previous realigned volume, in % of
//    the brain's mean signal (a spike, a slice artefact or a jump shows as a peak);
//  - the global signal: the brain's mean, in % of the first volume's (drift, a coil problem);
//  - a spike flag: DVARS above SpikeFactor x the median DVARS so far (a robust, scale-free
//    rule: the run's own noise sets the level). A one-volume spike makes two jumps, into it
//    and back out; the volume after a spike is judged against the one before the spike, so
//    the return is not taken for a second spike (a jump to a new level is flagged twice,
//    into it and the volume after, then the new level is the run's);
//  - the tSNR map: each voxel's mean over its standard deviation across the run (Welford's
//    running sums, so nothing but two sums per voxel is kept).
// The brain is the automatic mask of the run's first volume (Registration/BrainMask).

#include "Volume.h"

#include <nlohmann/json.hpp>

#include <vector>

namespace neuroglow
{

struct VolumeQuality
{
  long index = 0;
  double timeS = 0.0; // on the run's clock
  double fdMm = 0.0;
  double dvarsPercent = 0.0; // 0 for the first volume
  double globalPercent = 100.0;
  bool spike = false;      // DVARS far above the run's median
  bool highMotion = false; // FD above the threshold: a volume to censor
};

class RunQuality
{
public:
  static constexpr double SpikeFactor = 3.0;
  static constexpr int SpikeHistoryMin = 5; // volumes before spikes are judged

  /// `fdThresholdMm`: FD above it marks a volume for censoring.
  explicit RunQuality(double fdThresholdMm = 0.9);

  /// The next realigned volume of the run (on the first volume's grid). Throws InputError
  /// when it is not on that grid, or the first volume has too little signal for a mask.
  const VolumeQuality& Add(long index, double timeS, const Volume& realigned, double fdMm);

  const std::vector<VolumeQuality>& Volumes() const { return this->Done; }
  /// tSNR per voxel (0 outside the brain and before two volumes).
  Volume TsnrMap() const;
  /// The run's summary: volumes, censored (FD), spikes, mean and max FD, median DVARS, tSNR
  /// median in the brain and, when `shown` is given (the map as shown: non-zero where it
  /// glows), in the voxels it shows.
  nlohmann::json Summary(const Volume* shown = nullptr) const;
  double FdThresholdMm() const { return this->FdThreshold; }

private:
  double FdThreshold;
  Geometry Grid;
  std::vector<unsigned char> Brain;
  std::size_t BrainVoxels = 0;
  double FirstMean = 0.0;
  std::vector<float> Previous, BeforeSpike; // the last volume, and the last before a spike
  bool JudgedAfterSpike = false;            // the last volume was judged against BeforeSpike
  std::vector<double> Mean, M2;             // Welford per voxel
  long Count = 0;
  std::vector<VolumeQuality> Done;
};

} // namespace neuroglow
