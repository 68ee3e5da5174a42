#pragma once
// Our own check of a NIfTI-1 file before ITK reads it: the 348-byte header (either byte
// order, .nii or .nii.gz through zlib) and that the file really holds all the voxels the
// header promises. ITK accepts a truncated file silently and fills the rest with zeros; a
// clinical tool must refuse it. Also gives what ITK hides: the stored datatype and the raw
// pixdim[4] with its time unit.

#include <array>
#include <cstdint>
#include <string>

namespace neuroglow
{

struct NiftiHeader
{
  std::array<std::int64_t, 8> dim{}; // dim[0] = rank, dim[1..7] sizes
  std::array<float, 8> pixdim{};
  int datatype = 0; // NIfTI code (2 uint8, 4 int16, 16 float32, ...)
  int bitpix = 0;
  double voxOffset = 0.0; // bytes before the voxels (single-file .nii)
  int timeUnits = 0;      // xyzt_units & 0x38: 8 s, 16 ms, 24 us
  int qformCode = 0, sformCode = 0;
  float sclSlope = 0.0f, sclInter = 0.0f;
  bool swapped = false; // header in the other byte order

  /// "uint8", "int16", "float32", ... for the datatype code.
  std::string TypeName() const;
  /// Bytes of voxel data the header promises.
  std::uint64_t DataBytes() const;
};

/// Reads and checks the header, then checks that the voxel data is complete (for .nii.gz the
/// stream is decompressed to its end, which also catches a corrupt gzip). Throws InputError
/// with a one-line reason: missing, not NIfTI-1, truncated header, implausible dims, missing
/// voxels.
NiftiHeader ReadNiftiHeader(const std::string& path);

} // namespace neuroglow
