#pragma once
// SHA-256 of a volume's voxels (OpenSSL), as the session log records them: the float32
// values in storage order (i fastest), little-endian, as lowercase hex. Two volumes with the
// same digest hold the same values bit for bit, whatever type the file stored them in.

#include "Volume.h"

#include <string>

namespace neuroglow
{

std::string VoxelSha256(const Volume& volume);

} // namespace neuroglow
