#include "DicomDecode.h"

#include "DicomLayouts.h"
#include "DicomTags.h"
#include "DicomValues.h"
#include "InputError.h"
#include "SiemensCsaHeader.h"

#include <gdcmDataSet.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <sstream>

namespace neuroglow
{
namespace
{
// Refuse before allocating: larger than any fMRI or T1 volume (voxels per file).
constexpr std::uint64_t MaxVoxels = std::uint64_t(1) << 28;

// ----------------------------------------------------------------------------- before GDCM's image reader

// OpenJPEG (inside GDCM) allocates for the image size a JPEG 2000 codestream claims before
// anything checks it against Rows and Columns: a 6 kB file claiming 64 x 4128832 pixels cost
// 1.7 GB and 14 s (found by fuzzing). Each fragment that starts a codestream (SOC, SIZ) must
// claim the image's own size and one component.
void CheckJpeg2000Sizes(const gdcm::DataSet& ds, const std::string& path)
{
  const gdcm::DataElement* pixelData = FindElement(ds, Tags::PixelData);
  if (!pixelData)
  {
    return;
  }
  const gdcm::SequenceOfFragments* fragments = pixelData->GetSequenceOfFragments();
  if (!fragments)
  {
    return;
  }
  const long rows = Unsigned16Value(ds, Tags::Rows), columns = Unsigned16Value(ds, Tags::Columns);
  for (unsigned f = 0; f < fragments->GetNumberOfFragments(); ++f)
  {
    const gdcm::ByteValue* bv = fragments->GetFragment(f).GetByteValue();
    if (!bv || bv->GetLength() < 42)
    {
      continue;
    }
    const auto* b = reinterpret_cast<const unsigned char*>(bv->GetPointer());
    if (!(b[0] == 0xFF && b[1] == 0x4F && b[2] == 0xFF && b[3] == 0x51)) // not a codestream's start
    {
      continue;
    }
    auto u32 = [&](int at) {
      return std::uint32_t(b[at]) << 24 | std::uint32_t(b[at + 1]) << 16 | std::uint32_t(b[at + 2]) << 8 | b[at + 3];
    };
    const std::uint32_t width = u32(8) - std::min(u32(8), u32(16)), height = u32(12) - std::min(u32(12), u32(20));
    const unsigned components = unsigned(b[40]) << 8 | b[41];
    if (long(width) != columns || long(height) != rows || components != 1)
    {
      throw InputError(path + ": its JPEG 2000 stream claims " + std::to_string(width) + " x " +
        std::to_string(height) + " pixels of " + std::to_string(components) + " component(s), the image " +
        std::to_string(columns) + " x " + std::to_string(rows) + " of 1");
    }
  }
}

// What GDCM 3.0's image reader asserts on in a structurally sound file (found by fuzzing):
// an enhanced image whose functional groups are no sequence, or that has no Image
// Orientation (Patient) of 6 numbers in them nor at the top (ComputeZSpacingFromIPP).
void CheckWhatGdcmAssertsOn(const gdcm::DataSet& ds, const std::string& path)
{
  bool enhanced = false, oriented = NumberValues(ds, Tags::ImageOrientationPatient).size() == 6;
  for (const DicomTag groups : { Tags::SharedFunctionalGroupsSequence, Tags::PerFrameFunctionalGroupsSequence })
  {
    const gdcm::DataElement* element = FindElement(ds, groups);
    if (!element)
    {
      continue;
    }
    enhanced = true;
    if (!IsSequence(*element)) // not read as a sequence: GDCM would reinterpret its bytes
    {
      throw InputError(path + ": malformed (functional groups that are not a sequence)");
    }
    const gdcm::SmartPointer<gdcm::SequenceOfItems> items = element->GetValueAsSQ();
    if (items && items->GetNumberOfItems() > 0)
    {
      const gdcm::DataSet& group = items->GetItem(1).GetNestedDataSet();
      const gdcm::DataElement* planeOrientation = FindElement(group, Tags::PlaneOrientationSequence);
      if (planeOrientation && IsSequence(*planeOrientation))
      {
        const gdcm::SmartPointer<gdcm::SequenceOfItems> planes = planeOrientation->GetValueAsSQ();
        oriented = oriented ||
          (planes->GetNumberOfItems() > 0 &&
            NumberValues(planes->GetItem(1).GetNestedDataSet(), Tags::ImageOrientationPatient).size() == 6);
      }
    }
  }
  if (enhanced && !oriented)
  {
    throw InputError(path + ": an enhanced image without a usable Image Orientation (Patient)");
  }
  CheckJpeg2000Sizes(ds, path);
}

// GDCM's multi-line warnings and errors would drown the log; a file it cannot read is
// refused with our one line (InputError) instead.
void SilenceGdcmOnce()
{
  static const bool quiet = [] {
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
    gdcm::Trace::SetDebug(false);
    return true;
  }();
  (void)quiet;
}

// The data set alone first: GDCM's image reader asserts (aborting the process) on some
// structurally sound files; those are refused here.
void CheckDataSetForImageReader(const char* bytes, std::size_t size, const std::string& path)
{
  std::istringstream plainStream(std::string(bytes, size));
  gdcm::Reader plain;
  plain.SetStream(plainStream);
  if (!plain.Read())
  {
    throw InputError(path + ": DICOM cannot be read (truncated, or not an image)");
  }
  CheckWhatGdcmAssertsOn(plain.GetFile().GetDataSet(), path);
}

// ----------------------------------------------------------------------------- pixels

// The decoded buffer rescaled to float voxels, as the scalar type T it holds.
struct PixelConversion
{
  const std::vector<char>& buffer;
  std::uint64_t count; // voxels
  double slope, intercept;
  const std::string& path;

  // Converts into p.values, or throws when the buffer is shorter than `count` voxels of T.
  template <typename T>
  void As(const char* storedType, DicomPixels& p) const
  {
    if (this->buffer.size() < this->count * sizeof(T))
    {
      throw InputError(this->path + ": pixel data is shorter than its " + std::to_string(this->count) + " voxels");
    }
    p.values.resize(this->count);
    for (std::size_t n = 0; n < this->count; ++n)
    {
      T v;
      std::memcpy(&v, this->buffer.data() + n * sizeof(T), sizeof(T));
      p.values[n] = static_cast<float>(this->slope * static_cast<double>(v) + this->intercept);
    }
    p.storedType = storedType;
  }
};

// The voxels as the pixel format's scalar type says, and the type they were stored in.
void ConvertPixels(const gdcm::PixelFormat& format, const PixelConversion& convert, DicomPixels& p)
{
  switch (format.GetScalarType())
  {
    case gdcm::PixelFormat::UINT8: return convert.As<std::uint8_t>("uint8", p);
    case gdcm::PixelFormat::INT8: return convert.As<std::int8_t>("int16", p);
    case gdcm::PixelFormat::UINT12:
    case gdcm::PixelFormat::UINT16: return convert.As<std::uint16_t>("uint16", p);
    case gdcm::PixelFormat::INT12:
    case gdcm::PixelFormat::INT16: return convert.As<std::int16_t>("int16", p);
    case gdcm::PixelFormat::UINT32: return convert.As<std::uint32_t>("float32", p);
    case gdcm::PixelFormat::INT32: return convert.As<std::int32_t>("float32", p);
    case gdcm::PixelFormat::FLOAT32: return convert.As<float>("float32", p);
    default: throw InputError(convert.path + ": unsupported pixel type " + std::string(format.GetScalarTypeAsString()));
  }
}

DicomPixels DecodePixels(const gdcm::Image& image, const std::string& path)
{
  const unsigned* dims = image.GetDimensions();
  DicomPixels p;
  p.columns = dims[0];
  p.rows = dims[1];
  p.frames = image.GetNumberOfDimensions() > 2 ? dims[2] : 1;
  const std::uint64_t count = std::uint64_t(p.columns) * p.rows * p.frames;
  if (count == 0 || count > MaxVoxels)
  {
    throw InputError(path + ": implausible image size " + std::to_string(p.columns) + "x" + std::to_string(p.rows) +
      "x" + std::to_string(p.frames));
  }
  const gdcm::PixelFormat& format = image.GetPixelFormat();
  if (format.GetSamplesPerPixel() != 1)
  {
    throw InputError(path + ": colour image (" + std::to_string(format.GetSamplesPerPixel()) +
      " samples per pixel), not an MR magnitude image");
  }
  const unsigned long length = image.GetBufferLength();
  std::vector<char> buffer(length);
  if (!image.GetBuffer(buffer.data()))
  {
    throw InputError(path + ": pixel data cannot be decoded (truncated or unsupported compression)");
  }
  const double slope = image.GetSlope();
  const double intercept = image.GetIntercept();
  ConvertPixels(format, PixelConversion{ buffer, count, slope, intercept, path }, p);
  if (slope != 1.0 || intercept != 0.0)
  {
    p.storedType = "float32";
  }
  return p;
}

// ----------------------------------------------------------------------------- header

// Series (UID and description), acquisition, instance and temporal numbers, and the TR (s).
void ReadHeaderFields(const gdcm::DataSet& ds, DicomImage& out)
{
  out.seriesUid = TextValue(ds, Tags::SeriesInstanceUID);
  out.seriesDescription = TextValue(ds, Tags::SeriesDescription);
  out.acquisitionNumber = IntegerValue(ds, Tags::AcquisitionNumber);
  out.instanceNumber = IntegerValue(ds, Tags::InstanceNumber);
  out.temporalPosition = IntegerValue(ds, Tags::TemporalPositionIdentifier);
  out.imagesInAcquisition = std::max(0L, IntegerValue(ds, Tags::ImagesInAcquisition));
  auto tr = NumberValues(ds, Tags::RepetitionTime);
  if (tr.empty())
  {
    // Enhanced MR keeps it in the shared MR Timing and Related Parameters group.
    tr = FunctionalGroupNumbers(nullptr, FirstItemOf(ds, Tags::SharedFunctionalGroupsSequence),
      Tags::MRTimingAndRelatedParametersSequence, Tags::RepetitionTime);
  }
  out.trSeconds = tr.size() == 1 && tr[0] > 0.0 ? tr[0] / 1000.0 : 0.0; // RepetitionTime is in ms
}

// The CSA image header (0029,xx10) of the private creator "SIEMENS CSA HEADER"; empty when
// the file has none.
CsaElements ReadCsaImageHeader(const gdcm::DataSet& ds, const std::string& path)
{
  static const gdcm::PrivateTag csaTag(
    Tags::CsaImageHeaderInfo.group, Tags::CsaImageHeaderInfo.element, Tags::CsaImageHeaderCreator);
  if (!ds.FindDataElement(csaTag))
  {
    return {};
  }
  const gdcm::ByteValue* bv = ds.GetDataElement(csaTag).GetByteValue();
  if (!bv || bv->GetLength() == 0)
  {
    return {};
  }
  return ReadSiemensCsaHeader(
    reinterpret_cast<const unsigned char*>(bv->GetPointer()), bv->GetLength(), path + ": (0029,xx10)");
}

// Places the pixels by the file's layout: a mosaic when the CSA header counts its images,
// enhanced MR when it has per-frame functional groups, else one classic slice.
void ReadLayout(const gdcm::DataSet& ds, const DicomPixels& px, const std::string& path, DicomImage& out)
{
  const CsaElements csa = ReadCsaImageHeader(ds, path);
  const std::vector<double> tiles = CsaNumbers(csa, "NumberOfImagesInMosaic");
  if (tiles.size() == 1 && tiles[0] >= 1.0)
  {
    ReadMosaic(ds, px, static_cast<long>(tiles[0]), csa, path, out);
  }
  else if (FindElement(ds, Tags::PerFrameFunctionalGroupsSequence))
  {
    ReadMultiFrame(ds, px, path, out);
  }
  else if (px.frames == 1)
  {
    ReadSlice(ds, px, path, out);
  }
  else
  {
    throw InputError(path + ": " + std::to_string(px.frames) +
      " frames without per-frame geometry (neither a mosaic nor enhanced MR)");
  }
}
} // namespace

DicomImage DecodeDicom(const char* bytes, std::size_t size, const std::string& path)
{
  SilenceGdcmOnce();
  CheckDataSetForImageReader(bytes, size, path);
  std::istringstream stream(std::string(bytes, size));
  gdcm::ImageReader reader;
  reader.SetStream(stream);
  if (!reader.Read())
  {
    throw InputError(path + ": DICOM cannot be read (truncated, or not an image)");
  }
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const DicomPixels px = DecodePixels(reader.GetImage(), path);
  DicomImage out;
  ReadHeaderFields(ds, out);
  out.storedType = px.storedType;
  ReadLayout(ds, px, path, out);
  return out;
}

} // namespace neuroglow
