#pragma once
// Decoded pixels placed in RAS millimetres, one function per layout of a DICOM MR file: a
// Siemens mosaic (tiles un-mosaicked from the CSA header), an enhanced multi-frame image
// (frames placed from the per-frame functional groups, one volume per temporal position), a
// classic slice. Every geometric value comes from the file and is checked before it is used
// (orthonormal orientation, positive spacing, tiles that fit, frames that make one grid);
// the pixels are trusted to be as many as columns x rows x frames (DicomDecode checked).

#include "DicomFile.h"
#include "SiemensCsaHeader.h"

#include <string>
#include <vector>

namespace gdcm
{
class DataSet;
} // namespace gdcm

namespace neuroglow
{

/// A file's decoded pixels, rescaled, frame after frame, each row after row.
struct DicomPixels
{
  std::vector<float> values;
  std::string storedType;
  unsigned columns = 0, rows = 0, frames = 0;
};

/// The named element's values in a CSA image header; empty when absent or not all numbers.
std::vector<double> CsaNumbers(const CsaElements& csa, const char* name);

/// A mosaic of `tiles` slices into one volume (out.volumes), laid out as Layout::Mosaic.
void ReadMosaic(const gdcm::DataSet& ds, const DicomPixels& px, long tiles, const CsaElements& csa,
  const std::string& path, DicomImage& out);

/// An enhanced multi-frame image into one volume per temporal position (out.volumes,
/// out.temporalIndices), laid out as Layout::MultiFrame.
void ReadMultiFrame(const gdcm::DataSet& ds, const DicomPixels& px, const std::string& path, DicomImage& out);

/// A classic single-slice image into a one-slice volume, laid out as Layout::Slice.
void ReadSlice(const gdcm::DataSet& ds, const DicomPixels& px, const std::string& path, DicomImage& out);

} // namespace neuroglow
