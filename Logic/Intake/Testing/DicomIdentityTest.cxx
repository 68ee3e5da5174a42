// The patient, study and series of a DICOM file from its header (a real MR slice rewritten
// with GDCM with known, padded values), and of a T1 as ReadAnatomy takes it.
#include "DicomIdentity.h"
#include "InputError.h"
#include "IntakeFixtures.h"
#include "TestData.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace neuroglow;
using namespace neuroglow::testing;

namespace
{
std::string RefusalOf(const std::string& file)
{
  try
  {
    ReadDicomIdentity(file);
  }
  catch (const InputError& e)
  {
    return e.what();
  }
  return "(not refused)";
}
} // namespace

TEST(ReadDicomIdentity, ReadsThePatientStudyAndSeriesAsTheFileSaysWithoutPadding)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  ScratchDir scratch;
  const std::string file = scratch.File("identified.dcm");
  // Odd lengths get DICOM's padding when written; leading spaces are padding too.
  RewriteDicom(reference, file,
    { { Tags::PatientName, "PN", "Doe^Jane" }, { Tags::PatientID, "LO", " NG0001" },
      { Tags::PatientBirthDate, "DA", "19800707" }, { Tags::PatientSex, "CS", "F" },
      { Tags::StudyInstanceUID, "UI", "1.2.3.45" }, { Tags::StudyID, "SH", "S7" },
      { Tags::StudyDate, "DA", "20260102" }, { Tags::StudyTime, "TM", "093015.5" },
      { Tags::StudyDescription, "LO", "Neuro^fMRI" }, { Tags::AccessionNumber, "SH", "A123" },
      { Tags::ReferringPhysicianName, "PN", "Who^Dr" }, { Tags::SeriesInstanceUID, "UI", "1.2.3.45.6" },
      { Tags::SeriesDescription, "LO", "T1 MPRAGE" }, { Tags::Modality, "CS", "MR" },
      { Tags::FrameOfReferenceUID, "UI", "1.2.3.45.7" }, { Tags::Manufacturer, "LO", "SIEMENS" },
      { Tags::InstitutionName, "LO", "Somewhere" }, { Tags::SeriesNumber, "IS", "12" },
      { Tags::ImageType, "CS", "ORIGINAL\\PRIMARY\\M\\ND" } });
  const DicomIdentity id = ReadDicomIdentity(file);
  EXPECT_EQ(id.patientName, "Doe^Jane");
  EXPECT_EQ(id.patientId, "NG0001");
  EXPECT_EQ(id.patientBirthDate, "19800707");
  EXPECT_EQ(id.patientSex, "F");
  EXPECT_EQ(id.studyInstanceUid, "1.2.3.45");
  EXPECT_EQ(id.studyId, "S7");
  EXPECT_EQ(id.studyDate, "20260102");
  EXPECT_EQ(id.studyTime, "093015.5");
  EXPECT_EQ(id.studyDescription, "Neuro^fMRI");
  EXPECT_EQ(id.accessionNumber, "A123");
  EXPECT_EQ(id.referringPhysicianName, "Who^Dr");
  EXPECT_EQ(id.seriesInstanceUid, "1.2.3.45.6");
  EXPECT_EQ(id.seriesDescription, "T1 MPRAGE");
  EXPECT_EQ(id.modality, "MR");
  EXPECT_EQ(id.frameOfReferenceUid, "1.2.3.45.7");
  EXPECT_EQ(id.manufacturer, "SIEMENS");
  EXPECT_EQ(id.institutionName, "Somewhere");
  EXPECT_EQ(id.seriesNumber, 12);
  EXPECT_EQ(id.imageType, (std::vector<std::string>{ "ORIGINAL", "PRIMARY", "M", "ND" }));
  EXPECT_EQ(SeriesName(id), "12 \"T1 MPRAGE\"");
}

TEST(ReadDicomIdentity, LeavesWhatTheFileLacksEmptyAndRefusesWhatIsNotDicom)
{
  const std::string reference = DataFile("MR_small.dcm");
  NEUROGLOW_REQUIRE_DATA(reference);
  // MR_small.dcm as it is: a birth date of zero length, no series description.
  const DicomIdentity id = ReadDicomIdentity(reference);
  EXPECT_EQ(id.patientName, "CompressedSamples^MR1");
  EXPECT_EQ(id.patientId, "4MR1");
  EXPECT_EQ(id.patientBirthDate, "");
  EXPECT_EQ(id.seriesDescription, "");
  EXPECT_EQ(id.seriesNumber, 1);
  EXPECT_EQ(id.imageType, (std::vector<std::string>{ "DERIVED", "SECONDARY", "OTHER" }));
  EXPECT_EQ(SeriesName(id), "1");

  ScratchDir scratch;
  std::ofstream(scratch.File("notes.txt")) << "not DICOM\n";
  const std::vector<char> bytes = FileBytes(reference);
  WriteBytes(scratch.File("truncated.dcm"), bytes.data(), bytes.size() / 3);
  EXPECT_NE(RefusalOf(scratch.File("absent.dcm")).find("no such file"), std::string::npos);
  const std::string notDicom = RefusalOf(scratch.File("notes.txt"));
  EXPECT_NE(notDicom.find("notes.txt: "), std::string::npos) << notDicom;
  const std::string truncated = RefusalOf(scratch.File("truncated.dcm"));
  EXPECT_NE(truncated.find("truncated"), std::string::npos) << truncated;
  EXPECT_EQ(truncated.find('\n'), std::string::npos);
}

TEST(AnatomyIdentity, IsTheFilesIdentityForADicomFileAndNoneForNifti)
{
  const std::string reference = DataFile("MR_small.dcm");
  const std::string nifti = DataFile("ch2.nii.gz");
  NEUROGLOW_REQUIRE_DATA(reference);
  NEUROGLOW_REQUIRE_DATA(nifti);
  EXPECT_FALSE(AnatomyIdentity(nifti).has_value());
  const std::optional<DicomIdentity> id = AnatomyIdentity(reference);
  ASSERT_TRUE(id.has_value());
  EXPECT_EQ(id->patientId, "4MR1");
  EXPECT_EQ(id->seriesInstanceUid, ReadDicomIdentity(reference).seriesInstanceUid);
}

TEST(PatientMismatch, SaysLoudlyWhenTheFmrisPatientIdIsNotTheT1sAndNothingOtherwise)
{
  const std::string reference = DataFile("MR_small.dcm");
  const std::string mosaic = MosaicTemplate();
  NEUROGLOW_REQUIRE_DATA(reference);
  NEUROGLOW_REQUIRE_DATA(mosaic);
  ScratchDir scratch;
  // Two real DICOM files: the fMRI mosaic (Patient ID "crlab") and a T1 slice given the same
  // ID, then another one.
  const DicomIdentity fmri = ReadDicomIdentity(mosaic);
  RewriteDicom(reference, scratch.File("same.dcm"), { { Tags::PatientID, "LO", "crlab" } });
  RewriteDicom(reference, scratch.File("other.dcm"), { { Tags::PatientID, "LO", "NG0002" } });
  EXPECT_EQ(PatientMismatch(fmri, ReadDicomIdentity(scratch.File("same.dcm"))), "");
  EXPECT_EQ(PatientMismatch(fmri, ReadDicomIdentity(scratch.File("other.dcm"))),
    "patient ID of the fMRI (crlab) differs from the T1's (NG0002): check you have the right patient");
  DicomIdentity anonymous = fmri;
  anonymous.patientId.clear();
  EXPECT_EQ(PatientMismatch(anonymous, ReadDicomIdentity(scratch.File("other.dcm"))), ""); // nothing to compare
}
