// DICOM files from a scanner's real-time export: the structure walk that refuses truncated
// and malformed files before GDCM sees them, then the decode into volumes (mosaic and CSA
// header, enhanced multi-frame functional groups, classic slices).
#include "DicomFile.h"
#include "InputError.h"
#include "ScratchFile.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string path = neuroglow::WriteScratchFile("input.dcm", data, size);
  try
  {
    if (neuroglow::LooksLikeDicom(path))
    {
      const neuroglow::DicomImage image = neuroglow::ReadDicom(path);
      (void)image;
    }
  }
  catch (const neuroglow::InputError&)
  {
  }
  return 0;
}
