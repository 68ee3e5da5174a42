#include "NiftiHeader.h"

#include "InputError.h"

#include <zlib.h>

#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

namespace neuroglow
{
namespace
{
constexpr int HeaderBytes = 348;
constexpr std::int64_t MaxDim = 1 << 16;           // per axis
constexpr std::uint64_t MaxDataBytes = 1ull << 36; // 64 GiB: anything larger is hostile
constexpr double MaxMm = 1e5;                      // voxel sizes and positions: 100 m
constexpr double MinMm = 1e-4;                     // a voxel axis shorter is degenerate

struct GzCloser
{
  void operator()(gzFile_s* f) const { gzclose(f); }
};
using GzFile = std::unique_ptr<gzFile_s, GzCloser>;

template <typename T>
T Field(const unsigned char* h, int offset, bool swap)
{
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, h + offset, sizeof(T));
  if (swap)
  {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
    {
      std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    }
  }
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

int BitsPerVoxel(int datatype)
{
  switch (datatype)
  {
    case 2:
    case 256: return 8; // uint8, int8
    case 4:
    case 512: return 16; // int16, uint16
    case 8:
    case 768:
    case 16: return 32; // int32, uint32, float32
    case 64:
    case 1024:
    case 1280: return 64; // float64, int64, uint64
    case 32: return 64;   // complex64
    case 128: return 24;  // rgb24
    case 2304: return 32; // rgba32
    default: return 0;
  }
}
} // namespace

std::string NiftiHeader::TypeName() const
{
  switch (this->datatype)
  {
    case 2: return "uint8";
    case 256: return "int8";
    case 4: return "int16";
    case 512: return "uint16";
    case 8: return "int32";
    case 768: return "uint32";
    case 1024: return "int64";
    case 1280: return "uint64";
    case 16: return "float32";
    case 64: return "float64";
    case 32: return "complex64";
    case 128: return "rgb24";
    case 2304: return "rgba32";
    default: return "unknown(" + std::to_string(this->datatype) + ")";
  }
}

std::uint64_t NiftiHeader::DataBytes() const
{
  std::uint64_t voxels = 1;
  for (int d = 1; d <= this->dim[0]; ++d)
  {
    voxels *= static_cast<std::uint64_t>(this->dim[d]);
  }
  return voxels * static_cast<std::uint64_t>(BitsPerVoxel(this->datatype)) / 8;
}

namespace
{
// The 348 header bytes as read, and whether they are in the other byte order.
struct RawHeader
{
  unsigned char bytes[HeaderBytes];
  bool swap = false;

  template <typename T>
  T At(int offset) const
  {
    return Field<T>(this->bytes, offset, this->swap);
  }
};

GzFile OpenForReading(const std::string& path)
{
  if (!std::ifstream(path, std::ios::binary))
  {
    throw InputError(path + ": no such file or not readable");
  }
  GzFile file(gzopen(path.c_str(), "rb")); // reads plain files too
  if (!file)
  {
    throw InputError(path + ": cannot open");
  }
  gzbuffer(file.get(), 1 << 17);
  return file;
}

// Reads the header and tells its byte order from sizeof_hdr; refuses what is not a
// single-file NIfTI-1.
RawHeader ReadRawHeader(gzFile_s* file, const std::string& path)
{
  RawHeader raw;
  const int got = gzread(file, raw.bytes, HeaderBytes);
  if (got < 0)
  {
    throw InputError(path + ": corrupt compressed data in the header");
  }
  if (got < 4)
  {
    throw InputError(path + ": not a NIfTI-1 file (only " + std::to_string(got) + " bytes)");
  }
  if (Field<std::int32_t>(raw.bytes, 0, false) != HeaderBytes)
  {
    if (Field<std::int32_t>(raw.bytes, 0, true) == HeaderBytes)
    {
      raw.swap = true;
    }
    else
    {
      throw InputError(path + ": not a NIfTI-1 file (sizeof_hdr is not 348)");
    }
  }
  if (got < HeaderBytes)
  {
    throw InputError(path + ": truncated NIfTI header (" + std::to_string(got) + " of 348 bytes)");
  }
  const bool single = std::memcmp(raw.bytes + 344, "n+1\0", 4) == 0;
  const bool pair = std::memcmp(raw.bytes + 344, "ni1\0", 4) == 0;
  if (!single && !pair)
  {
    throw InputError(path + ": not a NIfTI-1 file (no n+1/ni1 magic; Analyze 7.5 is not accepted)");
  }
  if (pair)
  {
    throw InputError(path + ": a .hdr/.img NIfTI pair; give a single-file .nii or .nii.gz");
  }
  return raw;
}

NiftiHeader DecodeHeader(const RawHeader& raw)
{
  NiftiHeader hdr;
  hdr.swapped = raw.swap;
  for (int d = 0; d < 8; ++d)
  {
    hdr.dim[d] = raw.At<std::int16_t>(40 + 2 * d);
    hdr.pixdim[d] = raw.At<float>(76 + 4 * d);
  }
  hdr.datatype = raw.At<std::int16_t>(70);
  hdr.bitpix = raw.At<std::int16_t>(72);
  hdr.voxOffset = raw.At<float>(108);
  hdr.sclSlope = raw.At<float>(112);
  hdr.sclInter = raw.At<float>(116);
  hdr.timeUnits = raw.bytes[123] & 0x38;
  hdr.qformCode = raw.At<std::int16_t>(252);
  hdr.sformCode = raw.At<std::int16_t>(254);
  return hdr;
}

void CheckGrid(const NiftiHeader& hdr, const std::string& path)
{
  if (hdr.dim[0] < 1 || hdr.dim[0] > 7)
  {
    throw InputError(path + ": NIfTI dim[0] = " + std::to_string(hdr.dim[0]) + " is not 1..7");
  }
  for (int d = 1; d <= hdr.dim[0]; ++d)
  {
    if (hdr.dim[d] < 1 || hdr.dim[d] > MaxDim)
    {
      throw InputError(
        path + ": NIfTI dim[" + std::to_string(d) + "] = " + std::to_string(hdr.dim[d]) + " is not a plausible size");
    }
  }
  if (BitsPerVoxel(hdr.datatype) == 0)
  {
    throw InputError(path + ": unsupported NIfTI datatype code " + std::to_string(hdr.datatype));
  }
  for (int d = 1; d <= std::min<std::int64_t>(hdr.dim[0], 3); ++d)
  {
    if (!std::isfinite(hdr.pixdim[d]))
    {
      throw InputError(path + ": NIfTI pixdim[" + std::to_string(d) + "] is not a number");
    }
    if (std::abs(hdr.pixdim[d]) > MaxMm) // see the sform's limits in CheckSform
    {
      throw InputError(path + ": NIfTI pixdim[" + std::to_string(d) + "] is not a plausible voxel size (mm)");
    }
  }
}

// ITK (vnl) aborts the process on a non-finite orientation; a scanner never writes one.
void CheckOrientationIsFinite(const RawHeader& raw, const NiftiHeader& hdr, const std::string& path)
{
  if (!std::isfinite(hdr.pixdim[0]))
  {
    throw InputError(path + ": NIfTI pixdim[0] (qfac) is not a number");
  }
  for (int offset = 256; offset < 328; offset += 4) // quatern_b..qoffset_z, srow_x..srow_z
  {
    if (!std::isfinite(raw.At<float>(offset)))
    {
      throw InputError(
        path + ": NIfTI " + (offset < 280 ? "qform" : "sform") + " orientation holds a value that is not a number");
    }
  }
}

// ITK's SVD of the orientation also ran for longer than a fuzz input is given (> 10 s) on
// an sform of values from 1e-40 to 4e34: refuse what no scanner writes, voxel sizes (see
// CheckGrid) and positions beyond metres.
void CheckSform(const RawHeader& raw, const std::string& path)
{
  Eigen::Matrix3d axes;
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      const double v = raw.At<float>(280 + 16 * r + 4 * c);
      if (std::abs(v) > MaxMm)
      {
        throw InputError(path + ": NIfTI sform holds a value beyond " + std::to_string(int(MaxMm)) + " mm");
      }
      if (c < 3)
      {
        axes(r, c) = v;
      }
    }
  }
  const double a = axes.col(0).norm(), b = axes.col(1).norm(), c = axes.col(2).norm();
  if (std::min({ a, b, c }) < MinMm || std::abs(axes.determinant()) < 1e-6 * a * b * c)
  {
    throw InputError(path + ": NIfTI sform is degenerate (a voxel axis of no length, or axes in one plane)");
  }
}

void CheckQform(const RawHeader& raw, const std::string& path)
{
  const double b = raw.At<float>(256), c = raw.At<float>(260), d = raw.At<float>(264);
  if (b * b + c * c + d * d > 1.0 + 1e-4)
  {
    throw InputError(path + ": NIfTI qform quaternion is not a rotation (b^2 + c^2 + d^2 > 1)");
  }
  for (int offset = 268; offset < 280; offset += 4)
  {
    if (std::abs(raw.At<float>(offset)) > MaxMm)
    {
      throw InputError(path + ": NIfTI qform offset beyond " + std::to_string(int(MaxMm)) + " mm");
    }
  }
}

// Returns the bytes of voxels the header promises, once they are plausible.
std::uint64_t CheckedDataBytes(const NiftiHeader& hdr, const std::string& path)
{
  if (!(hdr.voxOffset >= HeaderBytes) || hdr.voxOffset > (1 << 30))
  {
    throw InputError(path + ": NIfTI vox_offset is not a plausible byte offset");
  }
  const std::uint64_t dataBytes = hdr.DataBytes();
  if (dataBytes > MaxDataBytes)
  {
    throw InputError(path + ": header claims " + std::to_string(dataBytes >> 20) + " MiB of voxels; refusing");
  }
  return dataBytes;
}

// The voxels must all be there: reads on from the end of the header to vox_offset plus the
// promised bytes, then once more, which reaches the end of a gzip stream and checks its CRC.
void CheckVoxelsArePresent(gzFile_s* file, std::uint64_t end, const std::string& path)
{
  std::uint64_t position = HeaderBytes;
  std::vector<unsigned char> chunk(1 << 17);
  while (position < end)
  {
    const unsigned want = static_cast<unsigned>(std::min<std::uint64_t>(chunk.size(), end - position));
    const int n = gzread(file, chunk.data(), want);
    if (n < 0)
    {
      int code = 0;
      const char* message = gzerror(file, &code);
      throw InputError(path + ": corrupt compressed data (" + std::string(message ? message : "zlib error") + ")");
    }
    if (n == 0)
    {
      throw InputError(path + ": truncated: " + std::to_string(position) + " of " + std::to_string(end) +
        " bytes (voxel data incomplete)");
    }
    position += static_cast<std::uint64_t>(n);
  }
  if (gzread(file, chunk.data(), 1) < 0)
  {
    throw InputError(path + ": corrupt compressed data (gzip check failed)");
  }
}
} // namespace

NiftiHeader ReadNiftiHeader(const std::string& path)
{
  GzFile file = OpenForReading(path);
  const RawHeader raw = ReadRawHeader(file.get(), path);
  NiftiHeader hdr = DecodeHeader(raw);
  CheckGrid(hdr, path);
  CheckOrientationIsFinite(raw, hdr, path);
  if (hdr.sformCode > 0)
  {
    CheckSform(raw, path);
  }
  if (hdr.qformCode > 0)
  {
    CheckQform(raw, path);
  }
  const std::uint64_t dataBytes = CheckedDataBytes(hdr, path);
  CheckVoxelsArePresent(file.get(), static_cast<std::uint64_t>(hdr.voxOffset) + dataBytes, path);
  return hdr;
}

} // namespace neuroglow
