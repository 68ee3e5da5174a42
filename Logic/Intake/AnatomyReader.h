#pragma once
// The subject's T1 as scanners and PACS deliver it, or as NIfTI: one reader for every host
// (the CLI's --t1, the session). DICOM goes through the intake's own reader (DicomFile.h), so
// the T1 lands in the same RAS millimetre world as the EPI volumes the intake reads. Which
// files make the series is decided from their headers first (AnatomySeries.h).

#include "Volume.h"

#include <string>

namespace neuroglow
{

/// The 3D T1 at `path`, voxel values after DICOM rescaling (or NIfTI scl_slope/scl_inter):
///  - a folder holding one DICOM series: classic one-slice-per-file in any file order (oblique
///    too), or one enhanced multi-frame file; files that are not DICOM, and DICOMDIR, are
///    ignored; the slices are stacked along their normal (DicomSliceStack.h); a folder without
///    DICOM files but with a DICOMDIR: as that DICOMDIR;
///  - a DICOMDIR (a file of that name): the one image series it lists, its files wherever
///    below the DICOMDIR's folder they are (DicomDirectory.h);
///  - a DICOM file: an enhanced multi-frame T1, or one slice of a classic series, which reads
///    that series from the file's folder;
///  - anything else: a NIfTI file (ReadNiftiVolume, unchanged).
/// Throws InputError with one line naming the reason: an empty folder, several series in one
/// folder or DICOMDIR (each named with its number, UID, description and file count), files a
/// DICOMDIR lists that are missing, a missing slice (where), slices of different
/// grids (which file), a series of one slice, a 4D series.
Volume ReadAnatomy(const std::string& path);

} // namespace neuroglow
