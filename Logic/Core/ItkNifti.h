#pragma once
// The boundary to ITK's NIfTI I/O, in plain types only. ITK bundles its own copy of Eigen,
// which must not meet the system Eigen that the rest of NeuroGlow uses in one translation
// unit; so ItkNifti.cxx includes ITK and nothing of ours that includes Eigen.
// Geometry here is ITK's: LPS world, millimetres.

#include <array>
#include <string>
#include <vector>

namespace neuroglow::itkbridge
{

struct RawImage
{
  std::array<int, 4> size{ 0, 0, 0, 1 };               // i, j, k, volumes
  std::array<double, 4> spacing{ 1.0, 1.0, 1.0, 0.0 }; // mm, mm, mm, s (0: no timing)
  std::array<double, 3> originLps{ 0.0, 0.0, 0.0 };
  std::array<double, 9> directionLps{ 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // row-major, columns = axes
  int components = 1;
  std::vector<float> voxels;          // component, i, j, k, volume; scaled
  std::string storedType = "float32"; // on write, scalar 3D: also uint8, int16, uint16
};

/// Throws InputError with a one-line reason.
RawImage ReadNifti(const std::string& path);
/// Writes storedType (the caller has checked that the values fit it); size[3] > 1 writes a 4D file with pixdim[4] =
/// spacing[3] seconds.
void WriteNifti(const std::string& path, const RawImage& image);

} // namespace neuroglow::itkbridge
