#include "DicomFile.h"

#include "ChildProcessWorker.h"
#include "InputError.h"
#include "SiemensCsaHeader.h"

#include <gdcmDataSet.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace neuroglow
{
namespace
{
// Refuse before allocating: larger than any fMRI or T1 volume (voxels per file).
constexpr std::uint64_t MaxVoxels = std::uint64_t(1) << 28;

// DICOM LPS <-> NIfTI RAS: negate x and y.
Eigen::Vector3d LpsToRas(const Eigen::Vector3d& v)
{
  return Eigen::Vector3d(-v[0], -v[1], v[2]);
}

std::string Trimmed(std::string s)
{
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
  {
    s.pop_back();
  }
  const auto start = s.find_first_not_of(' ');
  return start == std::string::npos ? std::string() : s.substr(start);
}

std::string Text(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
  if (!ds.FindDataElement(tag))
  {
    return {};
  }
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  return bv ? Trimmed(std::string(bv->GetPointer(), bv->GetLength())) : std::string();
}

// Backslash-separated decimal strings (DS, IS); empty when absent or not numbers.
std::vector<double> Numbers(const std::string& text)
{
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, '\\'))
  {
    item = Trimmed(item);
    if (item.empty())
    {
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || !std::isfinite(v))
    {
      return {};
    }
    values.push_back(v);
  }
  return values;
}

std::vector<double> Numbers(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
  return Numbers(Text(ds, tag));
}

long Integer(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
  const auto v = Numbers(ds, tag);
  return v.size() == 1 ? static_cast<long>(std::lround(v[0])) : -1;
}

// The first item's data set of a sequence, or nullptr.
const gdcm::DataSet* FirstItem(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
  if (!ds.FindDataElement(tag))
  {
    return nullptr;
  }
  const auto sq = ds.GetDataElement(tag).GetValueAsSQ();
  if (!sq || sq->GetNumberOfItems() < 1)
  {
    return nullptr;
  }
  return &sq->GetItem(1).GetNestedDataSet();
}

// A binary US element (little endian, as the encapsulated syntaxes are), or -1.
long Unsigned16(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
  const gdcm::ByteValue* bv = ds.FindDataElement(tag) ? ds.GetDataElement(tag).GetByteValue() : nullptr;
  if (!bv || bv->GetLength() != 2)
  {
    return -1;
  }
  const auto* b = reinterpret_cast<const unsigned char*>(bv->GetPointer());
  return long(b[0]) | long(b[1]) << 8;
}

// OpenJPEG (inside GDCM) allocates for the image size a JPEG 2000 codestream claims before
// anything checks it against Rows and Columns: a 6 kB file claiming 64 x 4128832 pixels cost
// 1.7 GB and 14 s (found by fuzzing). Each fragment that starts a codestream (SOC, SIZ) must
// claim the image's own size and one component.
void CheckJpeg2000Sizes(const gdcm::DataSet& ds, const std::string& path)
{
  const gdcm::Tag pixelData(0x7FE0, 0x0010);
  if (!ds.FindDataElement(pixelData))
  {
    return;
  }
  const gdcm::SequenceOfFragments* fragments = ds.GetDataElement(pixelData).GetSequenceOfFragments();
  if (!fragments)
  {
    return;
  }
  const long rows = Unsigned16(ds, gdcm::Tag(0x0028, 0x0010)), columns = Unsigned16(ds, gdcm::Tag(0x0028, 0x0011));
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

bool IsSequence(const gdcm::DataElement& element)
{
  return !element.IsEmpty() && dynamic_cast<const gdcm::SequenceOfItems*>(&element.GetValue()) != nullptr;
}

// What GDCM 3.0's image reader asserts on in a structurally sound file (found by fuzzing):
// an enhanced image whose functional groups are no sequence, or that has no Image
// Orientation (Patient) of 6 numbers in them nor at the top (ComputeZSpacingFromIPP).
void CheckWhatGdcmAssertsOn(const gdcm::DataSet& ds, const std::string& path)
{
  const gdcm::Tag shared(0x5200, 0x9229), perFrame(0x5200, 0x9230), planeOrientation(0x0020, 0x9116),
    orientation(0x0020, 0x0037);
  bool enhanced = false, oriented = Numbers(ds, orientation).size() == 6;
  for (const gdcm::Tag& groups : { shared, perFrame })
  {
    if (!ds.FindDataElement(groups))
    {
      continue;
    }
    enhanced = true;
    const gdcm::DataElement& element = ds.GetDataElement(groups);
    if (!IsSequence(element)) // not read as a sequence: GDCM would reinterpret its bytes
    {
      throw InputError(path + ": malformed (functional groups that are not a sequence)");
    }
    const gdcm::SmartPointer<gdcm::SequenceOfItems> items = element.GetValueAsSQ();
    if (items && items->GetNumberOfItems() > 0)
    {
      const gdcm::DataSet& group = items->GetItem(1).GetNestedDataSet();
      if (group.FindDataElement(planeOrientation) && IsSequence(group.GetDataElement(planeOrientation)))
      {
        const gdcm::SmartPointer<gdcm::SequenceOfItems> planes = group.GetDataElement(planeOrientation).GetValueAsSQ();
        oriented = oriented ||
          (planes->GetNumberOfItems() > 0 && Numbers(planes->GetItem(1).GetNestedDataSet(), orientation).size() == 6);
      }
    }
  }
  if (enhanced && !oriented)
  {
    throw InputError(path + ": an enhanced image without a usable Image Orientation (Patient)");
  }
  CheckJpeg2000Sizes(ds, path);
}

// A value looked up in a functional group: the frame's own item first, then the shared one.
std::vector<double> GroupNumbers(
  const gdcm::DataSet* frame, const gdcm::DataSet* shared, const gdcm::Tag& sequence, const gdcm::Tag& tag)
{
  for (const gdcm::DataSet* group : { frame, shared })
  {
    if (group)
    {
      if (const gdcm::DataSet* item = FirstItem(*group, sequence))
      {
        auto v = Numbers(*item, tag);
        if (!v.empty())
        {
          return v;
        }
      }
    }
  }
  return {};
}

struct Orientation
{
  Eigen::Vector3d rowLps;    // direction of increasing column index (i)
  Eigen::Vector3d columnLps; // direction of increasing row index (j)
};

Orientation ParseOrientation(const std::vector<double>& iop, const std::string& path)
{
  if (iop.size() != 6)
  {
    throw InputError(path + ": no usable Image Orientation (Patient)");
  }
  Orientation o{ Eigen::Vector3d(iop[0], iop[1], iop[2]), Eigen::Vector3d(iop[3], iop[4], iop[5]) };
  if (std::abs(o.rowLps.norm() - 1.0) > 1e-3 || std::abs(o.columnLps.norm() - 1.0) > 1e-3 ||
    std::abs(o.rowLps.dot(o.columnLps)) > 1e-3)
  {
    throw InputError(path + ": Image Orientation (Patient) is not two orthonormal directions");
  }
  o.rowLps.normalize();
  o.columnLps.normalize();
  return o;
}

struct Pixels
{
  std::vector<float> values; // rescaled
  std::string storedType;
  unsigned columns = 0, rows = 0, frames = 0;
};

template <typename T>
void Convert(const char* bytes, std::size_t count, double slope, double intercept, std::vector<float>& out)
{
  out.resize(count);
  for (std::size_t n = 0; n < count; ++n)
  {
    T v;
    std::memcpy(&v, bytes + n * sizeof(T), sizeof(T));
    out[n] = static_cast<float>(slope * static_cast<double>(v) + intercept);
  }
}

Pixels Decode(const gdcm::Image& image, const std::string& path)
{
  const unsigned* dims = image.GetDimensions();
  Pixels p;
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
  const bool scaled = slope != 1.0 || intercept != 0.0;
  auto need = [&](std::size_t bytesPerVoxel) {
    if (length < count * bytesPerVoxel)
    {
      throw InputError(path + ": pixel data is shorter than its " + std::to_string(count) + " voxels");
    }
  };
  const char* bytes = buffer.data();
  switch (format.GetScalarType())
  {
    case gdcm::PixelFormat::UINT8:
      need(1), Convert<std::uint8_t>(bytes, count, slope, intercept, p.values), p.storedType = "uint8";
      break;
    case gdcm::PixelFormat::INT8:
      need(1), Convert<std::int8_t>(bytes, count, slope, intercept, p.values), p.storedType = "int16";
      break;
    case gdcm::PixelFormat::UINT12:
    case gdcm::PixelFormat::UINT16:
      need(2), Convert<std::uint16_t>(bytes, count, slope, intercept, p.values), p.storedType = "uint16";
      break;
    case gdcm::PixelFormat::INT12:
    case gdcm::PixelFormat::INT16:
      need(2), Convert<std::int16_t>(bytes, count, slope, intercept, p.values), p.storedType = "int16";
      break;
    case gdcm::PixelFormat::UINT32:
      need(4), Convert<std::uint32_t>(bytes, count, slope, intercept, p.values), p.storedType = "float32";
      break;
    case gdcm::PixelFormat::INT32:
      need(4), Convert<std::int32_t>(bytes, count, slope, intercept, p.values), p.storedType = "float32";
      break;
    case gdcm::PixelFormat::FLOAT32:
      need(4), Convert<float>(bytes, count, slope, intercept, p.values), p.storedType = "float32";
      break;
    default: throw InputError(path + ": unsupported pixel type " + std::string(format.GetScalarTypeAsString()));
  }
  if (scaled)
  {
    p.storedType = "float32";
  }
  return p;
}

// CSA image header of a Siemens file: the named element's values, empty when absent.
std::vector<double> CsaNumbers(const CsaElements& csa, const char* name)
{
  const auto element = csa.find(name);
  if (element == csa.end())
  {
    return {};
  }
  std::vector<double> values;
  for (const std::string& item : element->second)
  {
    const std::vector<double> v = Numbers(item);
    if (v.size() != 1)
    {
      return {};
    }
    values.push_back(v[0]);
  }
  return values;
}

Geometry SliceGeometry(const Orientation& o, const Eigen::Vector3d& firstLps, const Eigen::Vector3d& normalLps,
  const std::vector<double>& pixelSpacing, double sliceSpacing, int columns, int rows, int slices)
{
  Geometry g;
  g.dims = { columns, rows, slices };
  // Pixel Spacing is (row spacing, column spacing): [1] between columns, along i.
  g.spacing = { pixelSpacing[1], pixelSpacing[0], sliceSpacing };
  g.direction.col(0) = LpsToRas(o.rowLps);
  g.direction.col(1) = LpsToRas(o.columnLps);
  g.direction.col(2) = LpsToRas(normalLps.normalized());
  const Eigen::Vector3d origin = LpsToRas(firstLps);
  g.origin = { origin[0], origin[1], origin[2] };
  return g;
}

std::vector<double> RequiredSpacing(std::vector<double> spacing, const std::string& path)
{
  if (spacing.size() != 2 || !(spacing[0] > 0.0) || !(spacing[1] > 0.0))
  {
    throw InputError(path + ": no usable Pixel Spacing");
  }
  return spacing;
}

void ReadMosaic(const gdcm::DataSet& ds, const Pixels& px, long tiles, const CsaElements& csa, const std::string& path,
  DicomImage& out)
{
  const Orientation o = ParseOrientation(Numbers(ds, gdcm::Tag(0x0020, 0x0037)), path);
  const auto ipp = Numbers(ds, gdcm::Tag(0x0020, 0x0032));
  if (ipp.size() != 3)
  {
    throw InputError(path + ": mosaic without Image Position (Patient)");
  }
  const auto spacing = RequiredSpacing(Numbers(ds, gdcm::Tag(0x0028, 0x0030)), path);
  const int perRow = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(tiles))));
  if (tiles < 1 || px.frames != 1 || px.columns % perRow != 0 || px.rows % perRow != 0)
  {
    throw InputError(path + ": mosaic of " + std::to_string(px.columns) + "x" + std::to_string(px.rows) +
      " cannot hold " + std::to_string(tiles) + " equal tiles");
  }
  const int tileColumns = static_cast<int>(px.columns) / perRow;
  const int tileRows = static_cast<int>(px.rows) / perRow;

  auto normal = CsaNumbers(csa, "SliceNormalVector");
  Eigen::Vector3d n = o.rowLps.cross(o.columnLps);
  if (normal.size() == 3)
  {
    n = Eigen::Vector3d(normal[0], normal[1], normal[2]);
    if (std::abs(n.norm() - 1.0) > 1e-2 || std::abs(n.dot(o.rowLps.cross(o.columnLps))) < 0.99)
    {
      throw InputError(path + ": CSA SliceNormalVector is not normal to the image orientation");
    }
  }
  double sliceSpacing = 0.0;
  const auto between = Numbers(ds, gdcm::Tag(0x0018, 0x0088));
  const auto thickness = Numbers(ds, gdcm::Tag(0x0018, 0x0050));
  if (between.size() == 1 && between[0] > 0.0)
  {
    sliceSpacing = between[0];
  }
  else if (thickness.size() == 1 && thickness[0] > 0.0)
  {
    sliceSpacing = thickness[0];
  }
  else
  {
    throw InputError(path + ": mosaic without Spacing Between Slices or Slice Thickness");
  }
  // Image Position is the corner of the whole mosaic as if it were one big image; the first
  // tile's first voxel sits half the difference between mosaic and tile size further in.
  const Eigen::Vector3d ippLps(ipp[0], ipp[1], ipp[2]);
  const Eigen::Vector3d firstLps = ippLps + o.rowLps * spacing[1] * 0.5 * (px.columns - tileColumns) +
    o.columnLps * spacing[0] * 0.5 * (px.rows - tileRows);

  Volume v(SliceGeometry(o, firstLps, n, spacing, sliceSpacing, tileColumns, tileRows, static_cast<int>(tiles)));
  for (int k = 0; k < tiles; ++k)
  {
    const int tileRow = k / perRow, tileColumn = k % perRow;
    for (int j = 0; j < tileRows; ++j)
    {
      const float* row = px.values.data() + (static_cast<std::size_t>(tileRow) * tileRows + j) * px.columns +
        static_cast<std::size_t>(tileColumn) * tileColumns;
      std::copy(row, row + tileColumns, &v.At(0, j, k));
    }
  }
  out.layout = DicomImage::Layout::Mosaic;
  out.volumes.push_back(std::move(v));
}

void ReadMultiFrame(const gdcm::DataSet& ds, const Pixels& px, const std::string& path, DicomImage& out)
{
  const auto perFrame = ds.GetDataElement(gdcm::Tag(0x5200, 0x9230)).GetValueAsSQ();
  const gdcm::DataSet* shared = FirstItem(ds, gdcm::Tag(0x5200, 0x9229));
  if (!perFrame || perFrame->GetNumberOfItems() != px.frames)
  {
    throw InputError(path + ": multi-frame image with " + std::to_string(px.frames) + " frames but " +
      std::to_string(perFrame ? perFrame->GetNumberOfItems() : 0) + " per-frame functional groups");
  }
  const gdcm::Tag planePosition(0x0020, 0x9113), planeOrientation(0x0020, 0x9116), pixelMeasures(0x0028, 0x9110),
    frameContent(0x0020, 0x9111);
  struct Frame
  {
    Eigen::Vector3d positionLps;
    long temporal = 0;
    unsigned index = 0;
  };
  std::vector<Frame> frames(px.frames);
  std::vector<double> iop, spacing;
  for (unsigned f = 0; f < px.frames; ++f)
  {
    const gdcm::DataSet& item = perFrame->GetItem(f + 1).GetNestedDataSet();
    const auto ipp = GroupNumbers(&item, shared, planePosition, gdcm::Tag(0x0020, 0x0032));
    const auto frameIop = GroupNumbers(&item, shared, planeOrientation, gdcm::Tag(0x0020, 0x0037));
    const auto frameSpacing = GroupNumbers(&item, shared, pixelMeasures, gdcm::Tag(0x0028, 0x0030));
    if (ipp.size() != 3)
    {
      throw InputError(path + ": frame " + std::to_string(f + 1) + " has no plane position");
    }
    if (f == 0)
    {
      iop = frameIop;
      spacing = frameSpacing;
    }
    else if (frameIop.size() != iop.size() || frameSpacing != spacing ||
      !std::equal(iop.begin(), iop.end(), frameIop.begin(), [](double a, double b) { return std::abs(a - b) < 1e-4; }))
    {
      throw InputError(path + ": frames differ in orientation or pixel spacing (not one grid)");
    }
    frames[f].positionLps = Eigen::Vector3d(ipp[0], ipp[1], ipp[2]);
    frames[f].index = f;
    const auto temporal = GroupNumbers(&item, nullptr, frameContent, gdcm::Tag(0x0020, 0x9128));
    frames[f].temporal = temporal.size() == 1 ? static_cast<long>(temporal[0]) : 0;
  }
  const Orientation o = ParseOrientation(iop, path);
  spacing = RequiredSpacing(spacing, path);
  const auto thickness = GroupNumbers(nullptr, shared, pixelMeasures, gdcm::Tag(0x0018, 0x0050));
  const double sliceThickness = thickness.size() == 1 && thickness[0] > 0.0 ? thickness[0] : 1.0;
  const Eigen::Vector3d n = o.rowLps.cross(o.columnLps);

  std::vector<long> temporalPositions;
  for (const Frame& f : frames)
  {
    temporalPositions.push_back(f.temporal);
  }
  std::sort(temporalPositions.begin(), temporalPositions.end());
  temporalPositions.erase(std::unique(temporalPositions.begin(), temporalPositions.end()), temporalPositions.end());

  const std::size_t frameVoxels = std::size_t(px.columns) * px.rows;
  for (const long t : temporalPositions)
  {
    std::vector<Volume> slices;
    for (const Frame& f : frames)
    {
      if (f.temporal == t)
      {
        Volume slice(SliceGeometry(
          o, f.positionLps, n, spacing, sliceThickness, static_cast<int>(px.columns), static_cast<int>(px.rows), 1));
        const float* frame = px.values.data() + frameVoxels * f.index;
        std::copy(frame, frame + frameVoxels, slice.Data().begin());
        slices.push_back(std::move(slice));
      }
    }
    Volume v = StackSlices(std::move(slices), path);
    if (!out.volumes.empty() && v.GetGeometry().dims != out.volumes.front().GetGeometry().dims)
    {
      throw InputError(path + ": temporal positions hold different numbers of frames");
    }
    out.volumes.push_back(std::move(v));
    out.temporalIndices.push_back(t);
  }
  out.layout = DicomImage::Layout::MultiFrame;
}

void ReadSlice(const gdcm::DataSet& ds, const Pixels& px, const std::string& path, DicomImage& out)
{
  const Orientation o = ParseOrientation(Numbers(ds, gdcm::Tag(0x0020, 0x0037)), path);
  const auto ipp = Numbers(ds, gdcm::Tag(0x0020, 0x0032));
  if (ipp.size() != 3)
  {
    throw InputError(path + ": slice without Image Position (Patient)");
  }
  const auto spacing = RequiredSpacing(Numbers(ds, gdcm::Tag(0x0028, 0x0030)), path);
  const auto thickness = Numbers(ds, gdcm::Tag(0x0018, 0x0050));
  Volume v(SliceGeometry(o, Eigen::Vector3d(ipp[0], ipp[1], ipp[2]), o.rowLps.cross(o.columnLps), spacing,
    thickness.size() == 1 && thickness[0] > 0.0 ? thickness[0] : 1.0, static_cast<int>(px.columns),
    static_cast<int>(px.rows), 1));
  std::copy(px.values.begin(), px.values.begin() + v.Data().size(), v.Data().begin());
  out.layout = DicomImage::Layout::Slice;
  out.volumes.push_back(std::move(v));
}

// Walks the element structure of a DICOM Part 10 byte string and checks that every element,
// item and sequence ends inside it. GDCM (as Debian builds it) aborts on some truncated
// files instead of failing, and a file still being written is truncated: nothing reaches
// GDCM before this has passed.
class StructureWalk
{
public:
  StructureWalk(const std::vector<char>& bytes, const std::string& what)
    : Bytes(reinterpret_cast<const unsigned char*>(bytes.data()))
    , Size(bytes.size())
    , End(bytes.size())
    , What(what)
  {
  }

  void Run()
  {
    if (this->Size < 132 || std::memcmp(this->Bytes + 128, "DICM", 4) != 0)
    {
      throw InputError(this->What + ": not a DICOM file (no DICM marker)");
    }
    std::size_t at = 132;
    // File meta information: always explicit VR little endian.
    std::string syntax;
    while (at + 4 <= this->Size && this->U16(at, false) == 0x0002)
    {
      const std::size_t start = at;
      const std::size_t length = this->Element(at, true, false, 0);
      if (this->U16(start + 2, false) == 0x0010)
      {
        syntax = Trimmed(std::string(reinterpret_cast<const char*>(this->Bytes) + at - length, length));
      }
    }
    if (syntax.empty())
    {
      throw InputError(this->What + ": no transfer syntax in the file meta information");
    }
    if (syntax == "1.2.840.10008.1.2.1.99")
    {
      throw InputError(this->What + ": deflated transfer syntax is not accepted");
    }
    const bool explicitVr = syntax != "1.2.840.10008.1.2";
    const bool big = syntax == "1.2.840.10008.1.2.2";
    this->Walk(at, explicitVr, big, false, 0);
  }

private:
  [[noreturn]] void Truncated(std::size_t at) const
  {
    throw InputError(this->What + ": truncated (an element at byte " + std::to_string(at) + " runs past the end of " +
      (this->End < this->Size ? "its sequence" : "the " + std::to_string(this->Size) + "-byte file") + ")");
  }
  std::uint16_t U16(std::size_t at, bool big) const
  {
    if (at + 2 > this->End)
    {
      this->Truncated(at);
    }
    return big ? std::uint16_t(this->Bytes[at] << 8 | this->Bytes[at + 1])
               : std::uint16_t(this->Bytes[at] | this->Bytes[at + 1] << 8);
  }
  std::uint32_t U32(std::size_t at, bool big) const
  {
    const std::uint16_t a = this->U16(at, big), b = this->U16(at + 2, big);
    return big ? (std::uint32_t(a) << 16 | b) : (std::uint32_t(b) << 16 | a);
  }
  std::size_t Left(std::size_t at) const { return this->End - std::min(at, this->End); }

  // Walks elements to the end of what is walked (End), or to the item delimiter when `inItem`.
  void Walk(std::size_t& at, bool explicitVr, bool big, bool inItem, int depth)
  {
    while (at < this->End)
    {
      if (inItem && this->U16(at, big) == 0xFFFE && this->U16(at + 2, big) == 0xE00D)
      {
        at += 8;
        return;
      }
      this->Element(at, explicitVr, big, depth);
    }
    if (inItem)
    {
      this->Truncated(at); // the item never ended
    }
  }

  // Skips one element, descending into sequences (GDCM parses their items' data sets, so
  // their elements must be checked too: an element inside a defined-length sequence claiming
  // 2 GB was found by fuzzing); returns its value length.
  std::size_t Element(std::size_t& at, bool explicitVr, bool big, int depth)
  {
    const std::size_t start = at;
    const std::uint16_t group = this->U16(at, big);
    const bool pixelData = group == 0x7FE0 && this->U16(start + 2, big) == 0x0010;
    bool unknownVr = !explicitVr;
    std::uint32_t length = 0;
    bool sequence = false;
    if (group == 0xFFFE)
    {
      throw InputError(this->What + ": malformed (an item tag outside a sequence at byte " + std::to_string(at) + ")");
    }
    if (explicitVr)
    {
      if (at + 6 > this->End)
      {
        this->Truncated(at);
      }
      const std::string vr(reinterpret_cast<const char*>(this->Bytes) + at + 4, 2);
      // GDCM reads an element without a valid VR as implicit (a 32-bit length), so its
      // length would not be the one checked here: such a file is refused (found by fuzzing:
      // GDCM then allocated a 2 GB value).
      static const std::string vrs = "AE AS AT CS DA DS DT FL FD IS LO LT OB OD OF OL OV OW PN SH SL SQ SS ST SV TM "
                                     "UC UI UL UN UR US UT UV";
      if (vr[0] < 'A' || vr[0] > 'Z' || vr[1] < 'A' || vr[1] > 'Z' || vrs.find(vr) == std::string::npos)
      {
        throw InputError(this->What + ": malformed (the element at byte " + std::to_string(start) +
          " has no valid VR in an explicit-VR file)");
      }
      static const char* longForms[] = { "OB", "OD", "OF", "OL", "OV", "OW", "SQ", "UC", "UN", "UR", "UT", "SV", "UV" };
      const bool longForm =
        std::any_of(std::begin(longForms), std::end(longForms), [&](const char* v) { return vr == v; });
      if (longForm)
      {
        length = this->U32(at + 8, big);
        at += 12;
      }
      else
      {
        length = this->U16(at + 6, big);
        at += 8;
      }
      // What GDCM asserts on (aborting the process; found by fuzzing): Pixel Data as a
      // sequence, and an undefined length on OB/OW anywhere but Pixel Data (encapsulated).
      if ((pixelData && vr == "SQ") || (length == 0xFFFFFFFF && !pixelData && (vr == "OB" || vr == "OW")))
      {
        throw InputError(this->What + ": malformed (the element at byte " + std::to_string(start) + " is " +
          (pixelData ? "Pixel Data as a sequence" : "OB/OW of undefined length that is not Pixel Data") + ")");
      }
      sequence = vr == "SQ" || (length == 0xFFFFFFFF && (vr == "UN" || vr == "OB" || vr == "OW"));
      unknownVr = vr == "UN";
    }
    else
    {
      length = this->U32(at + 4, big);
      at += 8;
      sequence = length == 0xFFFFFFFF;
    }
    // The contents of an undefined-length UN are implicit VR little endian.
    const bool itemExplicit = explicitVr && !unknownVr;
    if (length != 0xFFFFFFFF)
    {
      if (length > this->Left(at))
      {
        this->Truncated(start);
      }
      if (sequence) // a defined-length SQ (explicit VR): its items are data sets
      {
        this->Items(at, at + length, itemExplicit, big, depth, true);
      }
      else
      {
        at += length;
      }
      return length;
    }
    if (!sequence)
    {
      throw InputError(
        this->What + ": malformed (undefined length on a non-sequence at byte " + std::to_string(start) + ")");
    }
    // Encapsulated Pixel Data has the shape of a sequence, but its items are fragments of
    // compressed bytes, not data sets.
    this->Items(at, NoEnd, itemExplicit, big, depth, !pixelData);
    return 0;
  }

  // The items of a sequence: to `end` (a defined length) or to the sequence delimiter (NoEnd).
  void Items(std::size_t& at, std::size_t end, bool explicitVr, bool big, int depth, bool dataSets)
  {
    if (depth > 16)
    {
      throw InputError(this->What + ": sequences nested more than 16 deep");
    }
    const std::size_t outer = this->End;
    if (end != NoEnd)
    {
      this->End = end;
    }
    while (end == NoEnd || at < end)
    {
      const std::uint16_t g = this->U16(at, big), e = this->U16(at + 2, big);
      const std::uint32_t itemLength = this->U32(at + 4, big);
      if (g != 0xFFFE)
      {
        throw InputError(this->What + ": malformed sequence at byte " + std::to_string(at));
      }
      at += 8;
      if (e == 0xE0DD)
      {
        if (end == NoEnd)
        {
          break;
        }
        continue; // a delimiter in a defined-length sequence: tolerated, as GDCM does
      }
      if (e != 0xE000)
      {
        throw InputError(this->What + ": malformed sequence item at byte " + std::to_string(at - 8));
      }
      if (itemLength == 0xFFFFFFFF)
      {
        if (!dataSets)
        {
          throw InputError(this->What + ": malformed (a pixel data fragment of undefined length at byte " +
            std::to_string(at - 8) + ")");
        }
        this->Walk(at, explicitVr, big, true, depth + 1);
        continue;
      }
      if (itemLength > this->Left(at))
      {
        this->Truncated(at - 8);
      }
      if (dataSets)
      {
        const std::size_t sequenceEnd = this->End;
        this->End = at + itemLength;
        this->Walk(at, explicitVr, big, false, depth + 1);
        this->End = sequenceEnd;
      }
      else
      {
        at += itemLength;
      }
    }
    this->End = outer;
  }

  static constexpr std::size_t NoEnd = ~std::size_t(0);
  const unsigned char* Bytes;
  std::size_t Size;
  std::size_t End; // of what is walked: the file, or the defined-length sequence or item inside it
  std::string What;
};
} // namespace

Volume StackSlices(std::vector<Volume> slices, const std::string& what)
{
  if (slices.empty())
  {
    throw InputError(what + ": no slices to stack");
  }
  const Geometry& g0 = slices.front().GetGeometry();
  const Eigen::Vector3d n = g0.direction.col(2);
  auto position = [](const Volume& s) {
    const auto& o = s.GetGeometry().origin;
    return Eigen::Vector3d(o[0], o[1], o[2]);
  };
  for (const Volume& s : slices)
  {
    const Geometry& g = s.GetGeometry();
    if (g.dims[0] != g0.dims[0] || g.dims[1] != g0.dims[1] || g.dims[2] != 1 ||
      std::abs(g.spacing[0] - g0.spacing[0]) > 1e-4 || std::abs(g.spacing[1] - g0.spacing[1]) > 1e-4 ||
      !g.direction.isApprox(g0.direction, 1e-4))
    {
      throw InputError(what + ": slices differ in size, pixel spacing or orientation (not one grid)");
    }
  }
  std::sort(slices.begin(), slices.end(),
    [&](const Volume& a, const Volume& b) { return position(a).dot(n) < position(b).dot(n); });
  Geometry g = g0;
  g.dims[2] = static_cast<int>(slices.size());
  const Eigen::Vector3d first = position(slices.front());
  g.origin = { first[0], first[1], first[2] };
  if (slices.size() > 1)
  {
    const double step = (position(slices.back()) - first).dot(n) / double(slices.size() - 1);
    for (std::size_t s = 1; s < slices.size(); ++s)
    {
      const Eigen::Vector3d d = position(slices[s]) - position(slices[s - 1]);
      const double along = d.dot(n);
      if (!(step > 1e-3) || std::abs(along - step) > 0.01 * step || (d - along * n).norm() > 0.01)
      {
        throw InputError(what +
          ": slices are not evenly spaced along the slice normal "
          "(two at one position, a missing slice, or a tilted stack)");
      }
    }
    g.spacing[2] = step;
  }
  Volume v(g);
  const std::size_t perSlice = std::size_t(g.dims[0]) * g.dims[1];
  for (std::size_t s = 0; s < slices.size(); ++s)
  {
    std::copy(slices[s].Data().begin(), slices[s].Data().end(), v.Data().begin() + s * perSlice);
  }
  return v;
}

bool LooksLikeDicom(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  return in.seekg(128) && in.read(magic, 4) && std::memcmp(magic, "DICM", 4) == 0;
}

void CheckDicomStructure(const std::vector<char>& bytes, const std::string& what)
{
  StructureWalk(bytes, what).Run();
}

namespace
{
DicomImage DecodeDicom(const char* bytes, std::size_t size, const std::string& path);

// Requests to and images from the decoder process (ChildProcessWorker) as bytes. Native
// byte order: both ends are this program on this machine.
class WireWriter
{
public:
  template <typename T>
  void Put(const T& value)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&value);
    this->Bytes.insert(this->Bytes.end(), p, p + sizeof(T));
  }
  void PutText(const std::string& text)
  {
    this->Put<std::uint64_t>(text.size());
    this->Bytes.insert(this->Bytes.end(), text.begin(), text.end());
  }
  void PutRaw(const void* data, std::size_t size)
  {
    const char* p = static_cast<const char*>(data);
    this->Bytes.insert(this->Bytes.end(), p, p + size);
  }
  std::vector<char> Bytes;
};

// Reads what WireWriter wrote; a short or inconsistent reply is a fault of ours (logic_error).
class WireReader
{
public:
  explicit WireReader(const std::vector<char>& bytes)
    : Bytes(bytes)
  {
  }
  template <typename T>
  T Get()
  {
    T value;
    std::memcpy(&value, this->Take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string GetText()
  {
    const auto size = this->Get<std::uint64_t>();
    const char* p = this->Take(size);
    return std::string(p, p + size);
  }
  const char* Take(std::uint64_t size)
  {
    if (size > this->Bytes.size() - this->At)
    {
      throw std::logic_error("the DICOM decoder process sent back a short reply");
    }
    const char* p = this->Bytes.data() + this->At;
    this->At += size;
    return p;
  }
  bool AtEnd() const { return this->At == this->Bytes.size(); }

private:
  const std::vector<char>& Bytes;
  std::size_t At = 0;
};

std::vector<char> ImageToBytes(const DicomImage& image)
{
  WireWriter w;
  std::size_t voxels = 0;
  for (const Volume& v : image.volumes)
  {
    voxels += v.Data().size();
  }
  w.Bytes.reserve(voxels * sizeof(float) + image.volumes.size() * 128 + 256); // one allocation
  w.Put(static_cast<std::int32_t>(image.layout));
  w.PutText(image.seriesUid);
  for (const long n :
    { image.acquisitionNumber, image.instanceNumber, image.temporalPosition, image.imagesInAcquisition })
  {
    w.Put<std::int64_t>(n);
  }
  w.Put(image.trSeconds);
  w.PutText(image.storedType);
  w.Put<std::uint64_t>(image.volumes.size());
  for (const Volume& v : image.volumes)
  {
    const Geometry& g = v.GetGeometry();
    w.Put(g.dims);
    w.Put(g.spacing);
    w.Put(g.origin);
    w.PutRaw(g.direction.data(), 9 * sizeof(double));
    w.Put<std::int32_t>(v.GetComponents());
    w.Put<std::uint64_t>(v.Data().size());
    w.PutRaw(v.Data().data(), v.Data().size() * sizeof(float));
  }
  w.Put<std::uint64_t>(image.temporalIndices.size());
  for (const long t : image.temporalIndices)
  {
    w.Put<std::int64_t>(t);
  }
  return std::move(w.Bytes);
}

DicomImage ImageFromBytes(const std::vector<char>& bytes)
{
  WireReader r(bytes);
  DicomImage image;
  image.layout = static_cast<DicomImage::Layout>(r.Get<std::int32_t>());
  image.seriesUid = r.GetText();
  for (long* n :
    { &image.acquisitionNumber, &image.instanceNumber, &image.temporalPosition, &image.imagesInAcquisition })
  {
    *n = static_cast<long>(r.Get<std::int64_t>());
  }
  image.trSeconds = r.Get<double>();
  image.storedType = r.GetText();
  const auto volumes = r.Get<std::uint64_t>();
  for (std::uint64_t n = 0; n < volumes; ++n)
  {
    Geometry g;
    g.dims = r.Get<std::array<int, 3>>();
    g.spacing = r.Get<std::array<double, 3>>();
    g.origin = r.Get<std::array<double, 3>>();
    std::memcpy(g.direction.data(), r.Take(9 * sizeof(double)), 9 * sizeof(double));
    const auto components = r.Get<std::int32_t>();
    const auto count = r.Get<std::uint64_t>();
    Volume v(g, components);
    if (count != v.Data().size())
    {
      throw std::logic_error("the DICOM decoder process sent back a volume that does not fill its grid");
    }
    std::memcpy(v.Data().data(), r.Take(count * sizeof(float)), count * sizeof(float));
    image.volumes.push_back(std::move(v));
  }
  const auto indices = r.Get<std::uint64_t>();
  for (std::uint64_t n = 0; n < indices; ++n)
  {
    image.temporalIndices.push_back(static_cast<long>(r.Get<std::int64_t>()));
  }
  if (!r.AtEnd())
  {
    throw std::logic_error("the DICOM decoder process sent back more than an image");
  }
  return image;
}

// The decoder process's request: the path (for messages) and the file's bytes.
std::vector<char> DecodeRequest(const std::vector<char>& bytes, const std::string& path)
{
  WireWriter w;
  w.Bytes.reserve(sizeof(std::uint64_t) + path.size() + bytes.size());
  w.PutText(path);
  w.PutRaw(bytes.data(), bytes.size());
  return std::move(w.Bytes);
}

std::vector<char> DecodeInWorker(const std::vector<char>& request)
{
  WireReader r(request);
  const std::string path = r.GetText();
  const std::size_t pathBytes = sizeof(std::uint64_t) + path.size();
  return ImageToBytes(DecodeDicom(request.data() + pathBytes, request.size() - pathBytes, path));
}

std::vector<char> ReadBytes(const std::string& path)
{
  std::ifstream file(path, std::ios::binary);
  if (!file)
  {
    throw InputError(path + ": no such file or not readable");
  }
  return { std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>() };
}
} // namespace

DicomImage ReadDicom(const std::string& path, double decodeLimitS)
{
  // One read: the check and the decode see the same bytes even if a writer is still at work.
  const std::vector<char> bytes = ReadBytes(path);
  CheckDicomStructure(bytes, path);
  // GDCM asserts (aborting the process) on files the checks above do not foresee: the decode
  // runs in a worker process kept for the purpose (ChildProcessWorker.h), one for the whole
  // program, started on the first file and again after a file has killed it.
  static ChildProcessWorker decoder(DecodeInWorker);
  const double limitS = decodeLimitS > 0.0 ? decodeLimitS : 10.0 + 1e-6 * double(bytes.size());
  const ChildProcessWorker::Reply reply = decoder.Run(DecodeRequest(bytes, path), limitS);
  switch (reply.outcome)
  {
    case ChildProcessWorker::Reply::Outcome::Completed: return ImageFromBytes(reply.bytes);
    case ChildProcessWorker::Reply::Outcome::Threw: throw InputError(reply.message);
    case ChildProcessWorker::Reply::Outcome::Died:
      throw InputError(path + ": the DICOM decoder (GDCM) crashes on this file" +
        (reply.signal ? " (signal " + std::to_string(reply.signal) + ")" : std::string()));
    case ChildProcessWorker::Reply::Outcome::TimedOut:
    {
      // Not decoded here instead: a decode that never ends would stop the whole intake.
      std::ostringstream limit;
      limit << std::setprecision(3) << limitS;
      throw InputError(path + ": the DICOM decoder (GDCM) ran for more than " + limit.str() + " s on this file");
    }
    case ChildProcessWorker::Reply::Outcome::Unavailable: break;
  }
  // No worker could be had (fork refused): decode here, as a program without one would.
  return DecodeDicom(bytes.data(), bytes.size(), path);
}

DicomImage ReadDicomInThisProcess(const std::string& path)
{
  const std::vector<char> bytes = ReadBytes(path);
  CheckDicomStructure(bytes, path);
  return DecodeDicom(bytes.data(), bytes.size(), path);
}

namespace
{
DicomImage DecodeDicom(const char* bytes, std::size_t size, const std::string& path)
{
  static const bool quiet = [] {
    // GDCM's multi-line warnings and errors would drown the log; a file it cannot read is
    // refused with our one line (InputError) instead.
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
    gdcm::Trace::SetDebug(false);
    return true;
  }();
  (void)quiet;
  {
    // The data set alone first: GDCM's image reader asserts (aborting the process) on some
    // structurally sound files; those are refused here.
    std::istringstream plainStream(std::string(bytes, size));
    gdcm::Reader plain;
    plain.SetStream(plainStream);
    if (!plain.Read())
    {
      throw InputError(path + ": DICOM cannot be read (truncated, or not an image)");
    }
    CheckWhatGdcmAssertsOn(plain.GetFile().GetDataSet(), path);
  }
  std::istringstream stream(std::string(bytes, size));
  gdcm::ImageReader reader;
  reader.SetStream(stream);
  if (!reader.Read())
  {
    throw InputError(path + ": DICOM cannot be read (truncated, or not an image)");
  }
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::Image& image = reader.GetImage();
  const Pixels px = Decode(image, path);

  DicomImage out;
  out.seriesUid = Text(ds, gdcm::Tag(0x0020, 0x000e));
  out.acquisitionNumber = Integer(ds, gdcm::Tag(0x0020, 0x0012));
  out.instanceNumber = Integer(ds, gdcm::Tag(0x0020, 0x0013));
  out.temporalPosition = Integer(ds, gdcm::Tag(0x0020, 0x0100));
  out.imagesInAcquisition = std::max(0L, Integer(ds, gdcm::Tag(0x0020, 0x1002)));
  out.storedType = px.storedType;
  auto tr = Numbers(ds, gdcm::Tag(0x0018, 0x0080));
  if (tr.empty())
  {
    // Enhanced MR keeps it in the shared MR Timing and Related Parameters group.
    tr = GroupNumbers(
      nullptr, FirstItem(ds, gdcm::Tag(0x5200, 0x9229)), gdcm::Tag(0x0018, 0x9112), gdcm::Tag(0x0018, 0x0080));
  }
  out.trSeconds = tr.size() == 1 && tr[0] > 0.0 ? tr[0] / 1000.0 : 0.0;

  // The CSA image header (0029,xx10) of the private creator "SIEMENS CSA HEADER".
  CsaElements csa;
  static const gdcm::PrivateTag csaTag(0x0029, 0x0010, "SIEMENS CSA HEADER");
  if (ds.FindDataElement(csaTag))
  {
    const gdcm::ByteValue* bv = ds.GetDataElement(csaTag).GetByteValue();
    if (bv && bv->GetLength() > 0)
    {
      csa = ReadSiemensCsaHeader(
        reinterpret_cast<const unsigned char*>(bv->GetPointer()), bv->GetLength(), path + ": (0029,xx10)");
    }
  }
  const std::vector<double> tiles = CsaNumbers(csa, "NumberOfImagesInMosaic");
  if (tiles.size() == 1 && tiles[0] >= 1.0)
  {
    ReadMosaic(ds, px, static_cast<long>(tiles[0]), csa, path, out);
  }
  else if (ds.FindDataElement(gdcm::Tag(0x5200, 0x9230)))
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
  return out;
}
} // namespace

} // namespace neuroglow
