// OpenIGTLink messages as the server reads them off a socket: the 58-byte header first (type,
// device name, body size), then, for an IMAGE, the whole message decoded (CRC, image header,
// sizes against the body, voxels). No file: the server works on the bytes.
#include "IgtlImageCodec.h"
#include "InputError.h"

#include <cstdint>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < neuroglow::IgtlHeaderBytes)
  {
    return 0; // the server waits for a whole header
  }
  try
  {
    const neuroglow::IgtlHeader header = neuroglow::ParseIgtlHeader(data);
    if (header.type == "IMAGE")
    {
      const neuroglow::IgtlImage image = neuroglow::DecodeIgtlImage(std::vector<unsigned char>(data, data + size));
      (void)image;
    }
  }
  catch (const neuroglow::InputError&)
  {
  }
  return 0;
}
