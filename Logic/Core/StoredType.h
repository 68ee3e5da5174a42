#pragma once
// The voxel types a volume can be stored or sent in besides float32, and whether every
// voxel of a volume is exactly representable in one ("float32", "uint8", "int16", "uint16").

#include "Volume.h"

#include <string>

namespace neuroglow
{

/// True for "float32", "uint8", "int16" and "uint16".
bool IsStorableType(const std::string& type);

/// True when every voxel is exactly a value of `type` (always for "float32"; false for a
/// type IsStorableType refuses).
bool FitsStoredType(const Volume& volume, const std::string& type);

} // namespace neuroglow
