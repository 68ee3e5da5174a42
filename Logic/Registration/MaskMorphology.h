#pragma once
// Binary masks on a voxel grid (1 inside, 0 outside; i fastest, then j, k, as Volume's
// voxels): the largest connected piece, holes filled, and the overlap of two masks. Voxels
// are neighbours when they share a face (6-connectivity). The fast versions are breadth-first
// walks; the references relax labels sweep after sweep until nothing changes (slow, obvious),
// for the tests to compare with.

#include <array>
#include <cstddef>
#include <vector>

namespace neuroglow
{

using VoxelMask = std::vector<unsigned char>;

/// The mask's largest face-connected piece (the first found, in voxel order, on a tie); empty
/// stays empty. Throws std::invalid_argument when the mask's size is not the grid's.
VoxelMask LargestComponent(const VoxelMask& mask, const std::array<int, 3>& dims);
VoxelMask LargestComponentReference(const VoxelMask& mask, const std::array<int, 3>& dims);

/// The mask with its holes filled: every outside voxel not face-connected to the grid's
/// border through outside voxels becomes inside.
VoxelMask FilledHoles(const VoxelMask& mask, const std::array<int, 3>& dims);
VoxelMask FilledHolesReference(const VoxelMask& mask, const std::array<int, 3>& dims);

/// Dice's overlap 2|A and B| / (|A| + |B|) of two masks of one grid (1 when both are empty).
double Dice(const VoxelMask& a, const VoxelMask& b);

/// Voxels inside.
std::size_t CountInside(const VoxelMask& mask);

} // namespace neuroglow
