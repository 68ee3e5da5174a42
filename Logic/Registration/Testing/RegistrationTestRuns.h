#pragma once
// Simulated runs from the real Colin27 T1 (with ground truth) shared by the registration
// tests; the T1 is read once per test program.

#include "AtlasLabels.h"
#include "NiftiIO.h"
#include "RunSimulator.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

namespace neuroglow::testing
{

inline const Volume& Colin27()
{
  static const std::unique_ptr<Volume> t1 = [] {
    const std::string path = DataFile("ch2.nii.gz");
    return std::filesystem::exists(path) ? std::make_unique<Volume>(ReadNiftiVolume(path)) : nullptr;
  }();
  if (!t1)
  {
    throw std::runtime_error(DataFile("ch2.nii.gz") + " is missing: run Testing/Data/fetch-data.sh");
  }
  return *t1;
}

/// A 64x64x22 run at 3.75 mm (the paper's EPI) of `volumes` volumes, no activation.
inline SimulatedRun SimulatedEpiRun(
  int volumes, double motionMm, double motionDeg, std::uint64_t seed, const RigidParameters& fmriOffset = {})
{
  SimulationSettings s;
  s.volumes = std::max(volumes, 2); // the simulator makes at least two
  s.motionMm = motionMm;
  s.motionDeg = motionDeg;
  s.seed = seed;
  s.fmriOffset = fmriOffset;
  const Volume& t1 = Colin27();
  const Volume noLabels(t1.GetGeometry());
  return RunSimulator(t1, noLabels, s).Run();
}

} // namespace neuroglow::testing
