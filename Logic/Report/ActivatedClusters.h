#pragma once
// The activated clusters of the session's final map, as the glow shows them: the voxels that
// pass the session's threshold (SessionPipeline's rule: positive, task-locked activity whose
// p passes FDR q over the brain, or an uncorrected p, or the raw statistic), grouped into
// face-connected clusters, each with its size and its peak (the largest statistic) in RAS mm
// of the fMRI world and, through fmri_to_t1, of the T1 world.

#include "GlowGrading.h"
#include "SessionPipeline.h"
#include "Volume.h"

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

/// Face-connected groups of the voxels where `in` is non-zero on `grid`, as voxel offsets.
std::vector<std::vector<std::size_t>> ConnectedComponents(const Geometry& grid, const std::vector<char>& in);

struct ActivatedCluster
{
  long voxels = 0;
  double volumeMm3 = 0.0;
  double peakStatistic = 0.0, peakP = 1.0;
  std::array<int, 3> peakIndex{ 0, 0, 0 };                                                  // fMRI voxel (i, j, k)
  Eigen::Vector3d peakFmriMm = Eigen::Vector3d::Zero(), peakT1Mm = Eigen::Vector3d::Zero(); // RAS mm
  std::optional<std::string> atlasLabel; // at the peak, when the T1 is registered to the atlas's template
};

/// The clusters of the passing voxels, largest first (ties: the higher peak first).
std::vector<ActivatedCluster> FindActivatedClusters(
  const Volume& value, const Volume& pvalue, const PassingVoxels& passing, const Eigen::Matrix4d& fmriToT1);

} // namespace neuroglow
