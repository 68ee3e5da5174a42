#pragma once
// NIfTI-1 read and write through ITK (.nii and .nii.gz), in RAS+ world millimetres.
// ITK works in LPS; this is the only place that converts. The orientation ITK derives from
// the header (sform or qform) is kept, scl_slope/scl_inter are applied, and the TR is
// taken from pixdim[4] with its time units.

#include "Volume.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct NiftiFile
{
  VolumeSeries series;            // one volume for a 3D file
  std::string storedType;         // voxel type in the file: "uint8", "int16", "float32", ...
  std::vector<std::string> notes; // header quirks that were corrected, one line each
};

/// Reads a 3D or 4D NIfTI file. Throws InputError with a one-line reason when the file is
/// missing, not NIfTI, truncated or otherwise unreadable.
NiftiFile ReadNifti(const std::string& path);

/// Reads a file that must hold exactly one 3D volume; a 4D file is refused with InputError.
Volume ReadNiftiVolume(const std::string& path);

/// Writes one volume (scalar, or vector for components > 1) as float32.
void WriteNifti(const std::string& path, const Volume& volume);

/// Writes one scalar volume in `storedType` ("float32", "uint8", "int16" or "uint16"), so that
/// a volume that arrived as integers is kept in its own type, bit for bit. Throws InputError
/// when a voxel is not exactly representable in that type.
void WriteNifti(const std::string& path, const Volume& volume, const std::string& storedType);

/// Writes a 4D series as float32 with pixdim[4] = TR in seconds.
void WriteNifti(const std::string& path, const VolumeSeries& series);

} // namespace neuroglow
