#pragma once
// The activity patterns of a user study's stimulus pairs (the seed paper's section 6): one
// cluster per pattern, centred in grey matter on an fMRI grid over the T1's brain. The two
// patterns of a pair share a base cluster; each gets its own noise of position (the centre
// moved by up to `jitterVoxels` along each axis) and of shape (each radius scaled by up to
// +-`shapeNoise`, and the surface rippled by a smooth random function of the direction of
// amplitude `shapeNoise`); the second pattern of a "different" pair is also moved by its
// set's displacement (A: 4, 4, 1 voxels; B: 10, 10, 1.5), each axis's sign drawn at random.
// Voxel units are the fMRI grid's (i, j, k); the maps are 1 inside the cluster, 0 outside.
// Deterministic: the same T1, options and seed give the same patterns on every machine.

#include "StudyManifest.h"
#include "Volume.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace neuroglow
{

struct StudySet
{
  std::string name;
  std::array<double, 3> shiftVoxels{ 0.0, 0.0, 0.0 }; // the magnitude per axis
};

/// The paper's sets: A (4, 4, 1) and B (10, 10, 1.5) voxels.
std::vector<StudySet> PaperStudySets();

struct PatternSettings
{
  int pairs = 50; // even: half in each set, same and different in equal numbers overall
  std::uint64_t seed = 1;
  double radiusVoxels = 2.0;  // mean radius of the base cluster (each axis drawn in 0.75..1.25 of it)
  double jitterVoxels = 0.25; // position noise: at most this along each axis, per pattern
  double shapeNoise = 0.15;   // shape noise: relative, radii and ripple
  std::vector<StudySet> sets = PaperStudySets();
};

/// An fMRI grid of `matrix` voxels of `voxelMm` (axial, RAS-aligned) centred on the centroid
/// of the voxels of `brain` above zero. fMRI world = T1 world (identity fMRI -> T1).
Geometry StudyFmriGrid(const Volume& brain, const std::array<int, 3>& matrix, const std::array<double, 3>& voxelMm);

/// 1 where the fMRI voxel's centre lies in the T1's grey matter (the brain-only T1's intensity,
/// trilinear, nearer ClassifyT1's grey centre than its CSF and white ones, above background).
std::vector<char> GreyMatterOnGrid(const Volume& brain, const Geometry& grid);

/// 1 where walking from the fMRI voxel's centre toward a viewer (`towardViewer`, a RAS unit
/// vector) leaves the brain (the brain-only T1 at or below zero, 1 mm steps) within `depthMm`:
/// the cortex a DVR view from that side can show.
std::vector<char> VisibleFromOutside(
  const Volume& brain, const Geometry& grid, const Eigen::Vector3d& towardViewer, double depthMm);

struct PatternPair
{
  StudyPair pair;             // id, set, truth, shiftVoxels (signed), centreVoxels (the maps' centroids)
  Volume first, second;       // on the fMRI grid
  Eigen::Vector3d planned[2]; // the centres drawn (base + jitter [+ shift]), voxels
  Eigen::Vector3d base;       // the pair's shared centre before the noise, voxels
  int view = 0;               // which of MakePatternPairs' `where` masks holds both centres
};

/// The pairs in a shuffled order, ids p001 ... Both centres of a pair (before the noise) lie
/// where one of the `where` masks (one per side view: grey matter the view can show), drawn
/// at random per pair, is 1. Throws InputError on an odd or non-positive count, or when there
/// is no room for a cluster and its shift.
std::vector<PatternPair> MakePatternPairs(
  const Geometry& grid, const std::vector<std::vector<char>>& where, const PatternSettings& s);

/// The centroid (voxel index) of the voxels above zero, weighted by their value.
Eigen::Vector3d MapCentroid(const Volume& map);

} // namespace neuroglow
