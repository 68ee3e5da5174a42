#pragma once
// OpenIGTLink IMAGE messages <-> volumes, through libopenigtlink. The message's matrix is in
// RAS with the translation at the centre of the volume (the protocol's convention, as 3D
// Slicer reads it); voxels uint8, int16, uint16 or float32, scalar, either byte order.
// Every size is checked before anything is allocated or read: a message is hostile input.

#include "Volume.h"

#include <cstdint>
#include <string>
#include <vector>

namespace neuroglow
{

constexpr std::size_t IgtlHeaderBytes = 58;

/// The parts of the 58-byte message header that decide whether to read the body.
struct IgtlHeader
{
  std::uint16_t version = 0;
  std::string type;   // "IMAGE", "STATUS", ...
  std::string device; // the sender's device name (the series, for images)
  std::uint64_t bodyBytes = 0;
};

/// Reads the header fields (big-endian, as the protocol sends them). Throws InputError when
/// the type or device name is not printable text.
IgtlHeader ParseIgtlHeader(const unsigned char* header);

struct IgtlImage
{
  Volume volume;
  std::string storedType; // "uint8", "int16", "uint16", "float32"
  std::string device;
};

/// Decodes a complete IMAGE message (header + body). Throws InputError with a one-line reason:
/// bad CRC, a sub-volume, an unsupported type, sizes that disagree with the body length.
IgtlImage DecodeIgtlImage(const std::vector<unsigned char>& message);

/// Encodes one scalar volume as an IMAGE message of `storedType` (the values must fit it).
std::vector<unsigned char> EncodeIgtlImage(
  const Volume& volume, const std::string& storedType, const std::string& device);

} // namespace neuroglow
