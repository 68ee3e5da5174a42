#pragma once
// Regions of interest for neurofeedback, as sets of voxels of the fMRI grid: the voxels whose
// motion-corrected signal the feedback averages. Every region is built once, before (or, for a
// dynamic region, between) volumes, so that the per-volume work is a sum over a short list.
//  - from a mask in any world (a T1-space mask, an atlas label carried through the
//    co-registration chain): an fMRI voxel belongs when at least half of it lies in the mask,
//    measured on 3x3x3 points across the voxel (a 3 mm EPI voxel over a 1 mm mask is mostly
//    partial volume; its centre alone would decide by one sample);
//  - from a thresholded map: the 6-connected cluster of |map| >= threshold under a voxel;
//  - dynamically: the top fraction of a region's voxels by the current map.

#include "Volume.h"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace neuroglow
{

struct RegionOfInterest
{
  std::string name;
  std::vector<std::size_t> voxels; // fMRI grid offsets (i fastest), ascending
};

/// The fMRI voxels at least half inside `mask > 0.5` (nearest mask voxel per sample point).
/// `fmriWorldToMaskWorld` maps fMRI world (RAS mm) to the mask's world: identity for a mask in
/// fMRI world, the session's fMRI->T1 matrix for a T1-space mask. Throws InputError when no
/// voxel qualifies (a mask off the fMRI field of view, or smaller than half a voxel).
RegionOfInterest RegionFromMask(
  const std::string& name, const Volume& mask, const Geometry& fmri, const Eigen::Matrix4d& fmriWorldToMaskWorld);

/// The voxels of `atlas` (a label volume) equal to `label`, as a 0/1 mask on the atlas grid.
/// Throws InputError when the label does not occur.
Volume LabelMask(const Volume& atlas, int label);

/// The label number of `name` in an atlas label list (lines "NUMBER NAME ..."; MRIcron's
/// aal.nii.txt), matched whole and case-insensitively. Throws InputError naming close names
/// when it is not there.
int AtlasLabelNumber(const std::string& labelListPath, const std::string& name);

/// The 6-connected cluster of voxels with |map| >= threshold that holds `seed` (fMRI index).
/// Throws InputError when the seed itself is below the threshold.
RegionOfInterest ClusterAt(const std::string& name, const Volume& map, float threshold, const std::array<int, 3>& seed);

/// The `fraction` (0, 1] of `region`'s voxels with the highest map values (at least one voxel;
/// ties broken by voxel order, so the result is deterministic).
RegionOfInterest TopFraction(const RegionOfInterest& region, const Volume& map, double fraction);

} // namespace neuroglow
