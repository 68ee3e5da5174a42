#include "IgtlImageCodec.h"

#include "InputError.h"
#include "StoredType.h"

#include <igtlImageMessage.h>
#include <igtlMessageHeader.h>
#include <igtl_image.h>
#include <igtl_util.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace neuroglow
{
namespace
{
std::uint64_t BigEndian(const unsigned char* p, int bytes)
{
  std::uint64_t v = 0;
  for (int n = 0; n < bytes; ++n)
  {
    v = (v << 8) | p[n];
  }
  return v;
}

std::string Field(const unsigned char* p, std::size_t size, const char* what)
{
  std::string text(reinterpret_cast<const char*>(p), size);
  text.resize(std::min(text.find('\0'), size));
  for (const char c : text)
  {
    if (c < 32 || c > 126)
    {
      throw InputError(std::string("IGTL message ") + what + " is not printable text");
    }
  }
  return text;
}

int ScalarTypeOf(const std::string& storedType)
{
  if (storedType == "uint8")
  {
    return igtl::ImageMessage::TYPE_UINT8;
  }
  if (storedType == "int16")
  {
    return igtl::ImageMessage::TYPE_INT16;
  }
  if (storedType == "uint16")
  {
    return igtl::ImageMessage::TYPE_UINT16;
  }
  if (storedType == "float32")
  {
    return igtl::ImageMessage::TYPE_FLOAT32;
  }
  throw InputError("IGTL IMAGE cannot carry voxels of type '" + storedType + "'");
}

template <typename T>
void ReadScalars(const unsigned char* p, std::size_t count, bool swap, std::vector<float>& out)
{
  for (std::size_t n = 0; n < count; ++n)
  {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, p + n * sizeof(T), sizeof(T));
    if (swap)
    {
      std::reverse(bytes, bytes + sizeof(T));
    }
    T v;
    std::memcpy(&v, bytes, sizeof(T));
    out[n] = static_cast<float>(v);
  }
}

// The voxels start inside the message (after its 58- and 72-byte headers), so `out` need not
// be aligned for T: each value is copied in bytewise (UBSan found the aligned stores).
template <typename T>
void WriteScalars(const std::vector<float>& in, void* out)
{
  auto* p = static_cast<unsigned char*>(out);
  for (std::size_t n = 0; n < in.size(); ++n)
  {
    const T v = static_cast<T>(in[n]);
    std::memcpy(p + n * sizeof(T), &v, sizeof(T));
  }
}
} // namespace

IgtlHeader ParseIgtlHeader(const unsigned char* header)
{
  IgtlHeader h;
  h.version = static_cast<std::uint16_t>(BigEndian(header, 2));
  h.type = Field(header + 2, 12, "type");
  h.device = Field(header + 14, 20, "device name");
  h.bodyBytes = BigEndian(header + 42, 8);
  return h;
}

namespace
{
// The voxel type an IMAGE message says it carries.
struct ScalarType
{
  int code = 0;
  std::string name;      // "uint8", "int16", "uint16", "float32"
  std::size_t bytes = 0; // per voxel
};

// The 58-byte header of a message that must be a version-1 IMAGE with all of its body.
IgtlHeader CheckedImageHeader(const std::vector<unsigned char>& message)
{
  if (message.size() < IgtlHeaderBytes)
  {
    throw InputError("IGTL message shorter than its 58-byte header");
  }
  const IgtlHeader h = ParseIgtlHeader(message.data());
  if (h.type != "IMAGE")
  {
    throw InputError("IGTL message of type '" + h.type + "' where IMAGE was expected");
  }
  if (h.version != 1)
  {
    throw InputError("IGTL header version " + std::to_string(h.version) + " not supported (version 1)");
  }
  if (message.size() - IgtlHeaderBytes != h.bodyBytes || h.bodyBytes < IGTL_IMAGE_HEADER_SIZE)
  {
    throw InputError("IGTL IMAGE body of " + std::to_string(message.size() - IgtlHeaderBytes) +
      " bytes where the header says " + std::to_string(h.bodyBytes));
  }
  return h;
}

// Lets libopenigtlink check the CRC and read the image header.
igtl::ImageMessage::Pointer UnpackImage(const std::vector<unsigned char>& message, const IgtlHeader& h)
{
  auto header = igtl::MessageHeader::New();
  header->InitPack();
  std::memcpy(header->GetPackPointer(), message.data(), IgtlHeaderBytes);
  header->Unpack();
  auto image = igtl::ImageMessage::New();
  image->SetMessageHeader(header);
  image->AllocatePack();
  std::memcpy(image->GetPackBodyPointer(), message.data() + IgtlHeaderBytes, h.bodyBytes);
  if (!(image->Unpack(1) & igtl::MessageHeader::UNPACK_BODY))
  {
    throw InputError("IGTL IMAGE from '" + h.device + "': CRC mismatch or malformed body");
  }
  return image;
}

std::string DimsText(const int dims[3])
{
  return std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
}

// Refuses a sub-volume, an empty dimension or more than one component per voxel.
void CheckWholeScalarVolume(igtl::ImageMessage& image, const int dims[3], const std::string& device)
{
  int subDims[3], offsets[3];
  image.GetSubVolume(subDims, offsets);
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] < 1 || subDims[a] != dims[a] || offsets[a] != 0)
    {
      throw InputError("IGTL IMAGE from '" + device + "': a sub-volume or an empty dimension (" + DimsText(dims) + ")");
    }
  }
  if (image.GetNumComponents() != 1)
  {
    throw InputError("IGTL IMAGE from '" + device + "': " + std::to_string(image.GetNumComponents()) +
      " components per voxel (scalar images only)");
  }
}

ScalarType ScalarTypeOfImage(igtl::ImageMessage& image, const std::string& device)
{
  const int type = image.GetScalarType();
  switch (type)
  {
    case igtl::ImageMessage::TYPE_UINT8: return { type, "uint8", 1 };
    case igtl::ImageMessage::TYPE_INT16: return { type, "int16", 2 };
    case igtl::ImageMessage::TYPE_UINT16: return { type, "uint16", 2 };
    case igtl::ImageMessage::TYPE_FLOAT32: return { type, "float32", 4 };
    default:
      throw InputError("IGTL IMAGE from '" + device + "': scalar type " + std::to_string(type) +
        " not supported (uint8, int16, uint16, float32)");
  }
}

// The grid in RAS mm. The message gives the centre of the volume, and LPS or RAS axes.
Geometry GeometryOfImage(igtl::ImageMessage& image, const int dims[3], const std::string& device)
{
  float spacing[3], t[3], s[3], n[3], centre[3];
  image.GetSpacing(spacing);
  image.GetNormals(t, s, n);
  image.GetOrigin(centre);
  Geometry g;
  Eigen::Matrix3d direction;
  for (int a = 0; a < 3; ++a)
  {
    g.dims[a] = dims[a];
    g.spacing[a] = spacing[a];
    direction(a, 0) = t[a];
    direction(a, 1) = s[a];
    direction(a, 2) = n[a];
  }
  Eigen::Vector3d c(centre[0], centre[1], centre[2]);
  if (image.GetCoordinateSystem() == igtl::ImageMessage::COORDINATE_LPS)
  {
    direction.row(0) *= -1.0;
    direction.row(1) *= -1.0;
    c[0] = -c[0];
    c[1] = -c[1];
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!(g.spacing[a] > 0.0) || std::abs(direction.col(a).norm() - 1.0) > 1e-3)
    {
      throw InputError("IGTL IMAGE from '" + device + "': spacing not positive or axes not unit vectors");
    }
  }
  g.direction = direction;
  const Eigen::Vector3d half(
    0.5 * (dims[0] - 1) * g.spacing[0], 0.5 * (dims[1] - 1) * g.spacing[1], 0.5 * (dims[2] - 1) * g.spacing[2]);
  const Eigen::Vector3d origin = c - direction * half;
  g.origin = { origin[0], origin[1], origin[2] };
  return g;
}

void ReadVoxels(igtl::ImageMessage& image, const ScalarType& type, std::size_t count, std::vector<float>& voxels)
{
  const bool swap = (image.GetEndian() == igtl::ImageMessage::ENDIAN_BIG) != (igtl_is_little_endian() == 0);
  const auto* p = static_cast<const unsigned char*>(image.GetScalarPointer());
  switch (type.code)
  {
    case igtl::ImageMessage::TYPE_UINT8: ReadScalars<std::uint8_t>(p, count, swap, voxels); break;
    case igtl::ImageMessage::TYPE_INT16: ReadScalars<std::int16_t>(p, count, swap, voxels); break;
    case igtl::ImageMessage::TYPE_UINT16: ReadScalars<std::uint16_t>(p, count, swap, voxels); break;
    default: ReadScalars<float>(p, count, swap, voxels); break;
  }
}
} // namespace

IgtlImage DecodeIgtlImage(const std::vector<unsigned char>& message)
{
  const IgtlHeader h = CheckedImageHeader(message);
  const igtl::ImageMessage::Pointer image = UnpackImage(message, h);
  int dims[3];
  image->GetDimensions(dims);
  CheckWholeScalarVolume(*image, dims, h.device);
  const ScalarType type = ScalarTypeOfImage(*image, h.device);
  const std::uint64_t count = std::uint64_t(dims[0]) * dims[1] * dims[2];
  if (count * type.bytes != h.bodyBytes - IGTL_IMAGE_HEADER_SIZE)
  {
    throw InputError("IGTL IMAGE from '" + h.device + "': " + DimsText(dims) + " voxels do not match the body size");
  }
  IgtlImage out{ Volume(GeometryOfImage(*image, dims, h.device)), type.name, h.device };
  ReadVoxels(*image, type, count, out.volume.Data());
  return out;
}

std::vector<unsigned char> EncodeIgtlImage(
  const Volume& volume, const std::string& storedType, const std::string& device)
{
  const int type = ScalarTypeOf(storedType);
  if (volume.GetComponents() != 1)
  {
    throw InputError("IGTL IMAGE: only scalar volumes are sent");
  }
  if (!FitsStoredType(volume, storedType))
  {
    throw InputError("IGTL IMAGE: voxel values do not fit " + storedType);
  }
  const Geometry& g = volume.GetGeometry();
  auto image = igtl::ImageMessage::New();
  image->SetDimensions(g.dims[0], g.dims[1], g.dims[2]);
  image->SetSubVolume(g.dims[0], g.dims[1], g.dims[2], 0, 0, 0);
  image->SetSpacing(
    static_cast<float>(g.spacing[0]), static_cast<float>(g.spacing[1]), static_cast<float>(g.spacing[2]));
  float t[3], s[3], n[3];
  for (int a = 0; a < 3; ++a)
  {
    t[a] = static_cast<float>(g.direction(a, 0));
    s[a] = static_cast<float>(g.direction(a, 1));
    n[a] = static_cast<float>(g.direction(a, 2));
  }
  image->SetNormals(t, s, n);
  const Eigen::Vector3d centre =
    g.IndexToWorld(Eigen::Vector3d(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)));
  image->SetOrigin(static_cast<float>(centre[0]), static_cast<float>(centre[1]), static_cast<float>(centre[2]));
  image->SetCoordinateSystem(igtl::ImageMessage::COORDINATE_RAS);
  image->SetScalarType(type);
  image->SetEndian(igtl_is_little_endian() ? igtl::ImageMessage::ENDIAN_LITTLE : igtl::ImageMessage::ENDIAN_BIG);
  image->SetDeviceName(device.substr(0, 20).c_str());
  image->AllocateScalars();
  switch (type)
  {
    case igtl::ImageMessage::TYPE_UINT8: WriteScalars<std::uint8_t>(volume.Data(), image->GetScalarPointer()); break;
    case igtl::ImageMessage::TYPE_INT16: WriteScalars<std::int16_t>(volume.Data(), image->GetScalarPointer()); break;
    case igtl::ImageMessage::TYPE_UINT16: WriteScalars<std::uint16_t>(volume.Data(), image->GetScalarPointer()); break;
    default: WriteScalars<float>(volume.Data(), image->GetScalarPointer()); break;
  }
  image->Pack();
  const auto* p = static_cast<const unsigned char*>(image->GetPackPointer());
  return std::vector<unsigned char>(p, p + image->GetPackSize());
}

} // namespace neuroglow
