#pragma once
// One DICOM file from a scanner's real-time export, decoded through GDCM (every transfer
// syntax GDCM reads) into volumes in RAS millimetres:
//  - a Siemens mosaic (one file per volume): tiles un-mosaicked from the CSA header's
//    NumberOfImagesInMosaic, slices stacked along its SliceNormalVector, the origin moved from
//    the mosaic's corner to the first tile's first voxel;
//  - an enhanced multi-frame MR image (Philips, Siemens XA): frames placed from the per-frame
//    functional groups, one volume per temporal position;
//  - a classic single-slice image: returned as a one-slice volume for SliceAssembler.
// Voxel i runs along a row (DICOM column index), j down the columns, k along the slice normal.
// ReadDicom reads the file once, checks its structure (DicomStructure.h) before GDCM sees a
// byte, and has the decode (DicomDecode.h) run in a decoder worker process (DicomWorkerWire.h
// carries it there), so that a file GDCM crashes or hangs on costs that file only.
// CheckDicomStructure, LooksLikeDicom and StackSlices are included for this header's users.

#include "DicomSliceStack.h"
#include "DicomStructure.h"
#include "Volume.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct DicomImage
{
  enum class Layout
  {
    Mosaic,
    MultiFrame,
    Slice
  };
  Layout layout = Layout::Slice;
  std::string seriesUid;
  std::string seriesDescription; // SeriesDescription; empty when absent
  long acquisitionNumber = -1;   // -1: absent
  long instanceNumber = -1;
  long temporalPosition = -1;   // TemporalPositionIdentifier (classic slices)
  long imagesInAcquisition = 0; // slices per volume if the file says (classic slices); 0 unknown
  double trSeconds = 0.0;
  std::string storedType;            // "int16", "uint16", "uint8" or "float32" (after rescaling)
  std::vector<Volume> volumes;       // a mosaic: 1; multi-frame: one per temporal position; a slice: 1 (dims[2] = 1)
  std::vector<long> temporalIndices; // multi-frame: each volume's temporal position index

  /// The acquisition this file (or its first volume) belongs to: AcquisitionNumber, else
  /// InstanceNumber.
  long Index() const { return acquisitionNumber >= 0 ? acquisitionNumber : instanceNumber; }
};

/// Decodes a DICOM MR image file. Throws InputError with a one-line reason: unreadable or
/// truncated, not an image, colour, inconsistent mosaic, frames that do not make a grid, a
/// file the decoder crashes on or takes more than `decodeLimitS` seconds with. The decode
/// runs in a worker process (ChildProcessWorker), so that such a file costs that file only.
/// decodeLimitS 0: 10 s plus 1 s per MB of file (an fMRI volume decodes in milliseconds;
/// the 23 MB enhanced T1 among the test files in about 2 s here, several times that under
/// AddressSanitizer).
DicomImage ReadDicom(const std::string& path, double decodeLimitS = 0.0);

/// ReadDicom without the worker process: a file GDCM asserts on ends the calling process.
/// For the fuzz target, whose coverage and sanitizers must see the decode itself.
DicomImage ReadDicomInThisProcess(const std::string& path);

} // namespace neuroglow
