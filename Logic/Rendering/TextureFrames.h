#pragma once
// The coordinate frames the glow shader moves between, as 4x4 matrices. A volume's texture
// has one texel per voxel, so voxel index i sits at texture coordinate (i + 0.5) / N on
// each axis (OpenGL's texel centres); the ray caster's g_dataPos is in the T1's texture
// coordinates.

#include "Volume.h"

#include <Eigen/Core>

namespace neuroglow
{

/// Texture coordinates [0,1]^3 of `grid` to its voxel index.
Eigen::Matrix4d TextureToIndex(const Geometry& grid);
/// Texture coordinates of `grid` to RAS world (mm).
Eigen::Matrix4d TextureToWorld(const Geometry& grid);
/// T1 texture coordinates to the activity's texture coordinates; `fmriToT1` maps fMRI world
/// to T1 world (RAS mm).
Eigen::Matrix4d T1TextureToActivityTexture(const Geometry& t1, const Geometry& fmri, const Eigen::Matrix4d& fmriToT1);
/// Column-major floats, as glUniformMatrix4fv reads them.
void ToColumnMajor(const Eigen::Matrix4d& m, float out[16]);

} // namespace neuroglow
