#include "DicomSeriesWriter.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>

namespace neuroglow
{
namespace
{
constexpr double StoredMaximum = 32000.0; // of int16's 32767: rounding never overflows

// A DICOM decimal string (DS): at most 16 characters.
std::string DecimalString(double value)
{
  value += 0.0; // no "-0"
  char text[32];
  for (int digits = 10; digits > 4; --digits)
  {
    std::snprintf(text, sizeof(text), "%.*g", digits, value);
    if (std::string(text).size() <= 16)
    {
      break;
    }
  }
  return text;
}

std::string Backslashed(const std::vector<double>& values)
{
  std::string text;
  for (double v : values)
  {
    text += (text.empty() ? "" : "\\") + DecimalString(v);
  }
  return text;
}

// Puts one attribute; a value DCMTK refuses is a bug here, not bad input.
void Put(DcmDataset& data, const DcmTagKey& tag, const std::string& value)
{
  const OFCondition status = data.putAndInsertString(tag, value.c_str());
  if (status.bad())
  {
    throw std::runtime_error("DICOM attribute " + std::string(DcmTag(tag).getTagName()) + ": " + status.text());
  }
}

void PutNumber(DcmDataset& data, const DcmTagKey& tag, Uint16 value)
{
  const OFCondition status = data.putAndInsertUint16(tag, value);
  if (status.bad())
  {
    throw std::runtime_error("DICOM attribute " + std::string(DcmTag(tag).getTagName()) + ": " + status.text());
  }
}

// Patient, study, series, frame of reference, equipment and the instance's own UIDs.
void PutIdentity(DcmDataset& data, const DerivedSeries& series, const char* sopClass, const std::string& sopInstance,
  long instanceNumber, const char* modality)
{
  const DicomIdentity& s = series.study;
  Put(data, DCM_SpecificCharacterSet, "ISO_IR 192"); // UTF-8: the T1's names pass through as read
  Put(data, DCM_SOPClassUID, sopClass);
  Put(data, DCM_SOPInstanceUID, sopInstance);
  Put(data, DCM_PatientName, s.patientName);
  Put(data, DCM_PatientID, s.patientId);
  Put(data, DCM_PatientBirthDate, s.patientBirthDate);
  Put(data, DCM_PatientSex, s.patientSex);
  Put(data, DCM_StudyInstanceUID, s.studyInstanceUid);
  Put(data, DCM_StudyID, s.studyId);
  Put(data, DCM_StudyDate, s.studyDate);
  Put(data, DCM_StudyTime, s.studyTime);
  Put(data, DCM_StudyDescription, s.studyDescription);
  Put(data, DCM_AccessionNumber, s.accessionNumber);
  Put(data, DCM_ReferringPhysicianName, s.referringPhysicianName);
  Put(data, DCM_Modality, modality);
  Put(data, DCM_SeriesInstanceUID, series.seriesInstanceUid);
  Put(data, DCM_SeriesNumber, std::to_string(series.seriesNumber));
  Put(data, DCM_SeriesDescription, series.seriesDescription);
  Put(data, DCM_SeriesDate, LocalNow("%Y%m%d"));
  Put(data, DCM_SeriesTime, LocalNow("%H%M%S"));
  Put(data, DCM_FrameOfReferenceUID, s.frameOfReferenceUid);
  Put(data, DCM_PositionReferenceIndicator, "");
  Put(data, DCM_Manufacturer, "NeuroGlow");
  Put(data, DCM_ManufacturerModelName, "NeuroGlow real-time fMRI");
  Put(data, DCM_SoftwareVersions, "0.1.0");
  Put(data, DCM_InstitutionName, s.institutionName);
  Put(data, DCM_InstanceNumber, std::to_string(instanceNumber));
  Put(data, DCM_ImageType, "DERIVED\\SECONDARY");
  Put(data, DCM_DerivationDescription, series.derivationDescription);
  Put(data, DCM_ContentDate, LocalNow("%Y%m%d"));
  Put(data, DCM_ContentTime, LocalNow("%H%M%S"));
  Put(data, DCM_InstanceCreationDate, LocalNow("%Y%m%d"));
  Put(data, DCM_InstanceCreationTime, LocalNow("%H%M%S"));
  Put(data, DCM_PatientOrientation, "");
  Put(data, DCM_BurnedInAnnotation, "NO");
  Put(data, DCM_LossyImageCompression, "00");
}

// Slice k of the grid as DICOM's image plane (LPS mm: RAS with x and y negated).
void PutPlane(DcmDataset& data, const Geometry& g, int k)
{
  const Eigen::Vector3d ras = g.IndexToWorld(Eigen::Vector3d(0.0, 0.0, k));
  const Eigen::Vector3d row = g.direction.col(0), column = g.direction.col(1);
  Put(data, DCM_ImagePositionPatient, Backslashed({ -ras.x(), -ras.y(), ras.z() }));
  Put(data, DCM_ImageOrientationPatient,
    Backslashed({ -row.x(), -row.y(), row.z(), -column.x(), -column.y(), column.z() }));
  Put(data, DCM_PixelSpacing, Backslashed({ g.spacing[1], g.spacing[0] })); // between rows, between columns
  Put(data, DCM_SliceThickness, DecimalString(g.spacing[2]));
  Put(data, DCM_SpacingBetweenSlices, DecimalString(g.spacing[2]));
  const Eigen::Vector3d normal = row.cross(column);
  Put(data, DCM_SliceLocation, DecimalString(normal.dot(Eigen::Vector3d(-ras.x(), -ras.y(), ras.z()))));
}

void PutPixelFormat(DcmDataset& data, const Geometry& g, int samples)
{
  PutNumber(data, DCM_SamplesPerPixel, static_cast<Uint16>(samples));
  Put(data, DCM_PhotometricInterpretation, samples == 3 ? "RGB" : "MONOCHROME2");
  PutNumber(data, DCM_Rows, static_cast<Uint16>(g.dims[1]));
  PutNumber(data, DCM_Columns, static_cast<Uint16>(g.dims[0]));
  const Uint16 bits = samples == 3 ? 8 : 16;
  PutNumber(data, DCM_BitsAllocated, bits);
  PutNumber(data, DCM_BitsStored, bits);
  PutNumber(data, DCM_HighBit, static_cast<Uint16>(bits - 1));
  PutNumber(data, DCM_PixelRepresentation, samples == 3 ? 0 : 1);
  if (samples == 3)
  {
    PutNumber(data, DCM_PlanarConfiguration, 0); // R, G, B of a pixel together
  }
}

// The MR Image module's type 1 and 2 attributes for a computed image: no acquisition.
void PutComputedMr(DcmDataset& data)
{
  Put(data, DCM_ScanningSequence, "RM"); // research mode: not an acquisition
  Put(data, DCM_SequenceVariant, "NONE");
  Put(data, DCM_ScanOptions, "");
  Put(data, DCM_MRAcquisitionType, "3D");
  Put(data, DCM_RepetitionTime, "");
  Put(data, DCM_EchoTime, "");
  Put(data, DCM_EchoTrainLength, "");
}

void Save(DcmFileFormat& file, const std::string& path)
{
  const OFCondition status = file.saveFile(path.c_str(), EXS_LittleEndianExplicit);
  if (status.bad())
  {
    throw std::runtime_error(path + ": cannot write the DICOM file (" + status.text() + ")");
  }
}

std::string InstanceName(long number)
{
  char name[32];
  std::snprintf(name, sizeof(name), "IM%04ld.dcm", number);
  return name;
}

// The slice's voxels in DICOM's pixel order (rows along j from the top, i along each row).
template <typename T, typename Convert>
std::vector<T> SlicePixels(const Volume& v, int k, int components, Convert convert)
{
  const auto& d = v.GetGeometry().dims;
  std::vector<T> pixels(static_cast<std::size_t>(d[0]) * d[1] * components);
  std::size_t p = 0;
  for (int j = 0; j < d[1]; ++j)
  {
    for (int i = 0; i < d[0]; ++i)
    {
      for (int c = 0; c < components; ++c)
      {
        pixels[p++] = convert(v.At(i, j, k, c));
      }
    }
  }
  return pixels;
}
} // namespace

std::string LocalNow(const char* format)
{
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char text[32];
  std::strftime(text, sizeof(text), format, &local);
  return text;
}

Volume DisplayOriented(const Volume& volume)
{
  const Geometry& g = volume.GetGeometry();
  bool flip[2] = { false, false };
  for (int a = 0; a < 2; ++a)
  {
    const Eigen::Vector3d lps(-g.direction(0, a), -g.direction(1, a), g.direction(2, a));
    Eigen::Index dominant = 0;
    lps.cwiseAbs().maxCoeff(&dominant);
    const double preferred = dominant == 2 ? -1.0 : 1.0; // toward the left, posterior, the feet
    flip[a] = lps[dominant] * preferred < 0.0;
  }
  if (!flip[0] && !flip[1])
  {
    return volume;
  }
  Geometry oriented = g;
  Eigen::Vector3d origin(g.origin[0], g.origin[1], g.origin[2]);
  for (int a = 0; a < 2; ++a)
  {
    if (flip[a])
    {
      origin += g.direction.col(a) * g.spacing[a] * (g.dims[a] - 1);
      oriented.direction.col(a) = -g.direction.col(a);
    }
  }
  oriented.origin = { origin.x(), origin.y(), origin.z() };
  Volume out(oriented, volume.GetComponents());
  const auto& d = g.dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        for (int c = 0; c < volume.GetComponents(); ++c)
        {
          out.At(i, j, k, c) = volume.At(flip[0] ? d[0] - 1 - i : i, flip[1] ? d[1] - 1 - j : j, k, c);
        }
  return out;
}

short Int16Rescale::Store(float value) const
{
  if (!std::isfinite(value))
  {
    return 0;
  }
  const double stored = std::round((value - this->intercept) / this->slope);
  return static_cast<short>(std::clamp(stored, -32767.0, 32767.0));
}

Int16Rescale ChooseInt16Rescale(const std::vector<float>& values)
{
  double largest = 0.0;
  for (float v : values)
  {
    if (std::isfinite(v))
    {
      largest = std::max(largest, std::abs(static_cast<double>(v)));
    }
  }
  Int16Rescale rescale;
  // The slope a reader sees is the decimal string written: store with exactly that one.
  rescale.slope = largest > 0.0 ? std::stod(DecimalString(largest / StoredMaximum)) : 1.0;
  return rescale;
}

std::string NewDicomUid()
{
  char uid[100];
  dcmGenerateUniqueIdentifier(uid, SITE_INSTANCE_UID_ROOT);
  return uid;
}

DicomSeriesWriter::DicomSeriesWriter(DerivedSeries series, std::string folder)
  : Identity(std::move(series))
  , Folder(std::move(folder))
{
  std::filesystem::create_directories(this->Folder);
}

std::vector<WrittenInstance> DicomSeriesWriter::WriteMap(const Volume& input) const
{
  const Volume volume = DisplayOriented(input);
  const Geometry& g = volume.GetGeometry();
  const Int16Rescale rescale = ChooseInt16Rescale(volume.Data());
  std::vector<WrittenInstance> written;
  for (int k = 0; k < g.dims[2]; ++k)
  {
    WrittenInstance instance{ (std::filesystem::path(this->Folder) / InstanceName(k + 1)).string(), UID_MRImageStorage,
      NewDicomUid() };
    DcmFileFormat file;
    DcmDataset& data = *file.getDataset();
    PutIdentity(data, this->Identity, UID_MRImageStorage, instance.sopInstanceUid, k + 1, "MR");
    PutComputedMr(data);
    PutPlane(data, g, k);
    PutPixelFormat(data, g, 1);
    Put(data, DCM_RescaleIntercept, DecimalString(rescale.intercept));
    Put(data, DCM_RescaleSlope, DecimalString(rescale.slope));
    Put(data, DCM_RescaleType, "US"); // unspecified: a statistic, not a physical unit
    Put(data, DCM_WindowCenter, "0");
    Put(data, DCM_WindowWidth, DecimalString(std::max(2.0 * StoredMaximum * rescale.slope, 1e-6)));
    const std::vector<short> pixels = SlicePixels<short>(volume, k, 1, [&](float v) { return rescale.Store(v); });
    data.putAndInsertUint16Array(
      DCM_PixelData, reinterpret_cast<const Uint16*>(pixels.data()), static_cast<unsigned long>(pixels.size()));
    Save(file, instance.file);
    written.push_back(std::move(instance));
  }
  return written;
}

std::vector<WrittenInstance> DicomSeriesWriter::WriteColour(const Volume& input) const
{
  const Volume rgb = DisplayOriented(input);
  const Geometry& g = rgb.GetGeometry();
  std::vector<WrittenInstance> written;
  for (int k = 0; k < g.dims[2]; ++k)
  {
    WrittenInstance instance{ (std::filesystem::path(this->Folder) / InstanceName(k + 1)).string(),
      UID_SecondaryCaptureImageStorage, NewDicomUid() };
    DcmFileFormat file;
    DcmDataset& data = *file.getDataset();
    PutIdentity(data, this->Identity, UID_SecondaryCaptureImageStorage, instance.sopInstanceUid, k + 1, "OT");
    Put(data, DCM_ConversionType, "WSD"); // made on a workstation
    PutPlane(data, g, k);
    PutPixelFormat(data, g, 3);
    const std::vector<Uint8> pixels =
      SlicePixels<Uint8>(rgb, k, 3, [](float v) { return static_cast<Uint8>(std::clamp(std::lround(v), 0L, 255L)); });
    data.putAndInsertUint8Array(DCM_PixelData, pixels.data(), static_cast<unsigned long>(pixels.size()));
    Save(file, instance.file);
    written.push_back(std::move(instance));
  }
  return written;
}

WrittenInstance DicomSeriesWriter::WriteCapture(const MosaicImage& image, const std::string& name) const
{
  WrittenInstance instance{ (std::filesystem::path(this->Folder) / name).string(), UID_SecondaryCaptureImageStorage,
    NewDicomUid() };
  const long number = static_cast<long>(std::distance(
                        std::filesystem::directory_iterator(this->Folder), std::filesystem::directory_iterator())) +
    1;
  DcmFileFormat file;
  DcmDataset& data = *file.getDataset();
  PutIdentity(data, this->Identity, UID_SecondaryCaptureImageStorage, instance.sopInstanceUid, number, "OT");
  Put(data, DCM_ConversionType, "WSD");
  Geometry flat;
  flat.dims = { image.width, image.height, 1 };
  PutPixelFormat(data, flat, 3);
  data.putAndInsertUint8Array(DCM_PixelData, image.rgb.data(), static_cast<unsigned long>(image.rgb.size()));
  Save(file, instance.file);
  return instance;
}

} // namespace neuroglow
