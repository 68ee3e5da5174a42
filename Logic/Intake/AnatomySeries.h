#pragma once
// Which DICOM files a T1 given as a path stands for, found from the files' headers alone (no
// pixels decoded), so that a folder or DICOMDIR with several series is refused before any
// decode, and so that the T1's identity (DicomIdentity.h) is that of the series read.

#include "DicomIdentity.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct AnatomySeries
{
  std::string where;              // the folder, DICOMDIR or file the series was found in, for messages
  std::vector<std::string> files; // the series' files, sorted by path; empty: not DICOM (NIfTI)
  DicomIdentity identity;         // its first file's
};

/// The series a T1 path stands for:
///  - a folder: the one series of the DICOM files directly in it (DICOMDIR and non-DICOM files
///    ignored); a folder without DICOM files but with a DICOMDIR: that DICOMDIR's series;
///  - a file named DICOMDIR (any case): the one image series it lists (DicomDirectory.h);
///  - another DICOM file: that file alone (ReadAnatomy looks for the rest of a classic series);
///  - anything else: no files (a NIfTI file).
/// Throws InputError with one line: no DICOM files, several series (each named by its number,
/// description, UID and file count), files a DICOMDIR lists that are missing.
AnatomySeries FindAnatomySeries(const std::string& path);

/// The files of series `seriesUid` among the DICOM files directly in `folder` (the one series
/// there when `seriesUid` is empty). Throws InputError as FindAnatomySeries.
AnatomySeries FindSeriesInFolder(const std::string& folder, const std::string& seriesUid);

} // namespace neuroglow
