#pragma once
// A finished session's results as DICOM for PACS and neuronavigation, written into an export
// folder (`neuroglow session --dicom-export`: OUT/dicom/; `neuroglow dicom-export`):
//   01_activity/           the whole-run map (rho or t) resampled to the T1 grid (trilinear),
//                          MR Image Storage, one int16 file per T1 slice, RescaleSlope giving
//                          the statistic (DicomSeriesWriter.h)
//   02_thresholded/        the same map where it passes the session's threshold (FDR q by
//                          default; nearest fMRI voxel, so exactly what passed), 0 elsewhere
//   03_fusion/             RGB Secondary Capture per T1 slice: the T1 in grey, the thresholded
//                          map coloured (FusionImage.h), for viewers that cannot overlay
//   04_captures/           Secondary Captures: the slice mosaic (SliceMosaic) and the 3D glow
//                          from superior and from the side (the report's GlowPicture.h; needs a display),
//                          the brain alone when the session showed it so (brain_mask.nii.gz)
//   manifest.json          every file with its SOP UIDs and SHA-256 (DicomManifest.h)
//   sent.json              written by PacsSender: what each PACS acknowledged
// Every series shares the T1's patient, Study Instance UID and Frame of Reference UID when the
// T1 was DICOM (AnatomyIdentity), with a new Series Instance UID, ImageType DERIVED\SECONDARY
// and a description ending "- not for diagnosis alone". A NIfTI T1 has no study: a new Study
// and Frame of Reference UID are made, the patient fields come from the options, and the
// manifest, the series' derivation description and the notes say that the export does not
// share the T1's frame of reference in PACS.
// Series numbers: the T1's number x 100 + 1..4 (9001..9004 without a DICOM T1).

#include "DicomManifest.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct DicomExportOptions
{
  std::string t1;                        // instead of the T1 the session recorded ("": its own)
  std::string patientName = "Anonymous"; // for a NIfTI T1 only
  std::string patientId = "NEUROGLOW";   // for a NIfTI T1 only
  bool captures3d = true;                // the 3D views (they need an X display)
};

struct DicomExportReport
{
  std::string folder;
  DicomManifest manifest;
  std::vector<std::string> notes;    // what a reader should know (a NIfTI T1: a new frame of reference)
  std::vector<std::string> problems; // a series or capture not written, and why
  double seconds = 0.0;
};

/// Writes the export of `sessionFolder` into `exportFolder` (created). Each series is its own
/// item: one that fails is reported in `problems` and the others are still written. Throws
/// InputError when the session cannot be read, or `exportFolder` already holds an export (it
/// is never overwritten: resend it with PacsSender, or choose another folder).
DicomExportReport ExportSessionDicom(
  const std::string& sessionFolder, const std::string& exportFolder, const DicomExportOptions& options = {});

} // namespace neuroglow
