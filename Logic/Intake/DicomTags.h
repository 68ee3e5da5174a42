#pragma once
// Every DICOM tag the intake reads, named once by its DICOM keyword (PS3.6), so that no
// (group, element) literal appears anywhere else. Plain numbers without GDCM: the structure
// walk, which runs before GDCM sees a byte, uses them too; DicomValues converts them for GDCM.

#include <cstdint>

namespace neuroglow
{

struct DicomTag
{
  std::uint16_t group;
  std::uint16_t element;
};

constexpr bool operator==(DicomTag a, DicomTag b)
{
  return a.group == b.group && a.element == b.element;
}

constexpr bool operator!=(DicomTag a, DicomTag b)
{
  return !(a == b);
}

namespace Tags
{
// File meta information (group 0002, always explicit VR little endian).
constexpr std::uint16_t FileMetaInformationGroup = 0x0002;
constexpr DicomTag TransferSyntaxUID{ 0x0002, 0x0010 };

// Acquisition.
constexpr DicomTag SliceThickness{ 0x0018, 0x0050 };
constexpr DicomTag RepetitionTime{ 0x0018, 0x0080 }; // ms
constexpr DicomTag SpacingBetweenSlices{ 0x0018, 0x0088 };
constexpr DicomTag MRTimingAndRelatedParametersSequence{ 0x0018, 0x9112 };

// Patient, study and series identification (DicomIdentity.h).
constexpr DicomTag ImageType{ 0x0008, 0x0008 };
constexpr DicomTag StudyDate{ 0x0008, 0x0020 };
constexpr DicomTag StudyTime{ 0x0008, 0x0030 };
constexpr DicomTag AccessionNumber{ 0x0008, 0x0050 };
constexpr DicomTag Modality{ 0x0008, 0x0060 };
constexpr DicomTag Manufacturer{ 0x0008, 0x0070 };
constexpr DicomTag InstitutionName{ 0x0008, 0x0080 };
constexpr DicomTag ReferringPhysicianName{ 0x0008, 0x0090 };
constexpr DicomTag StudyDescription{ 0x0008, 0x1030 };
constexpr DicomTag PatientName{ 0x0010, 0x0010 };
constexpr DicomTag PatientID{ 0x0010, 0x0020 };
constexpr DicomTag PatientBirthDate{ 0x0010, 0x0030 };
constexpr DicomTag PatientSex{ 0x0010, 0x0040 };
constexpr DicomTag StudyInstanceUID{ 0x0020, 0x000D };
constexpr DicomTag StudyID{ 0x0020, 0x0010 };
constexpr DicomTag SeriesNumber{ 0x0020, 0x0011 };
constexpr DicomTag FrameOfReferenceUID{ 0x0020, 0x0052 };

// Media storage directory (DICOMDIR, PS3.3 F.5).
constexpr DicomTag DirectoryRecordSequence{ 0x0004, 0x1220 };
constexpr DicomTag DirectoryRecordType{ 0x0004, 0x1430 };
constexpr DicomTag ReferencedFileID{ 0x0004, 0x1500 };

// Identification and image plane.
constexpr DicomTag SeriesDescription{ 0x0008, 0x103E };
constexpr DicomTag SeriesInstanceUID{ 0x0020, 0x000E };
constexpr DicomTag AcquisitionNumber{ 0x0020, 0x0012 };
constexpr DicomTag InstanceNumber{ 0x0020, 0x0013 };
constexpr DicomTag ImagePositionPatient{ 0x0020, 0x0032 };    // mm, LPS
constexpr DicomTag ImageOrientationPatient{ 0x0020, 0x0037 }; // LPS direction cosines
constexpr DicomTag TemporalPositionIdentifier{ 0x0020, 0x0100 };
constexpr DicomTag ImagesInAcquisition{ 0x0020, 0x1002 };

// Enhanced multi-frame functional groups.
constexpr DicomTag FrameContentSequence{ 0x0020, 0x9111 };
constexpr DicomTag PlanePositionSequence{ 0x0020, 0x9113 };
constexpr DicomTag PlaneOrientationSequence{ 0x0020, 0x9116 };
constexpr DicomTag TemporalPositionIndex{ 0x0020, 0x9128 };
constexpr DicomTag PixelMeasuresSequence{ 0x0028, 0x9110 };
constexpr DicomTag SharedFunctionalGroupsSequence{ 0x5200, 0x9229 };
constexpr DicomTag PerFrameFunctionalGroupsSequence{ 0x5200, 0x9230 };

// Image pixel.
constexpr DicomTag Rows{ 0x0028, 0x0010 };
constexpr DicomTag Columns{ 0x0028, 0x0011 };
constexpr DicomTag PixelSpacing{ 0x0028, 0x0030 }; // mm: (between rows, between columns)
constexpr DicomTag PixelData{ 0x7FE0, 0x0010 };

// Siemens' private CSA image header (0029,xx10), reserved by this private creator.
constexpr DicomTag CsaImageHeaderInfo{ 0x0029, 0x0010 };
constexpr const char* CsaImageHeaderCreator = "SIEMENS CSA HEADER";

// Sequence delimitation (PS3.5 7.5), in every transfer syntax.
constexpr DicomTag Item{ 0xFFFE, 0xE000 };
constexpr DicomTag ItemDelimitationItem{ 0xFFFE, 0xE00D };
constexpr DicomTag SequenceDelimitationItem{ 0xFFFE, 0xE0DD };
} // namespace Tags

} // namespace neuroglow
