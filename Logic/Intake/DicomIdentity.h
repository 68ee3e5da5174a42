#pragma once
// Who and what a DICOM file is, from its header alone (no pixels decoded): the patient, study
// and series a T1 or an fMRI volume belongs to, so that a host can show the operator whose
// data it has and notice when the fMRI and the T1 are not the same patient's, and so that a
// watched folder can tell the scanner's own derived series from the acquisition.

#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

// Who and what a DICOM series is: the patient, study and series modules' identifying
// attributes, as the file says (trimmed of DICOM padding). Empty strings when absent.
struct DicomIdentity
{
  std::string patientName, patientId, patientBirthDate, patientSex;
  std::string studyInstanceUid, studyId, studyDate, studyTime, studyDescription, accessionNumber,
    referringPhysicianName;
  std::string seriesInstanceUid, seriesDescription, modality, frameOfReferenceUid, manufacturer, institutionName;
  long seriesNumber = -1;
  std::vector<std::string> imageType; // ImageType values, e.g. {"ORIGINAL","PRIMARY","M","ND"}
};

/// The identity in one DICOM file's header (reads up to the pixel data, after
/// CheckDicomStructure). Throws InputError with a one-line reason.
DicomIdentity ReadDicomIdentity(const std::string& file);

/// The identity of a T1 given as ReadAnatomy takes it (a DICOM folder, a DICOM file, a DICOMDIR):
/// the identity of the series ReadAnatomy reads; std::nullopt for a NIfTI file.
std::optional<DicomIdentity> AnatomyIdentity(const std::string& path);

/// `12 "T1 MPRAGE"`: the series as an operator knows it from the scanner console (number and
/// description; the UID when it has neither), for messages.
std::string SeriesName(const DicomIdentity& identity);

/// The one loud line when the fMRI and the T1 are of different patients by their Patient IDs
/// ("patient ID of the fMRI (X) differs from the T1's (Y): check you have the right patient");
/// empty when the IDs are the same, or when either has none (nothing to compare).
std::string PatientMismatch(const DicomIdentity& fmri, const DicomIdentity& t1);

} // namespace neuroglow
