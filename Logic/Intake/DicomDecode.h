#pragma once
// The decode of a DICOM file's bytes through GDCM into a DicomImage: the header fields, the
// pixels (every transfer syntax GDCM reads, rescaled to float), the Siemens CSA header, and
// the layout (mosaic, enhanced multi-frame, classic slice; DicomLayouts.h).
// Trusts that CheckDicomStructure (DicomStructure.h) passed on these bytes: every element
// ends inside them. Trusts nothing else: before GDCM's image reader sees the file, its data
// set is checked for what that reader asserts on or over-allocates for (found by fuzzing),
// and every size is checked before anything is allocated for it. Runs in the decoder worker
// process (DicomFile.cxx), or in this process for the fuzz target.

#include "DicomFile.h"

#include <cstddef>
#include <string>

namespace neuroglow
{

/// Decodes `size` bytes of a structurally checked DICOM file; `path` names it in messages.
/// Throws InputError with a one-line reason.
DicomImage DecodeDicom(const char* bytes, std::size_t size, const std::string& path);

} // namespace neuroglow
