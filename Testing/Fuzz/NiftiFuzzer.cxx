// NIfTI-1 files, as a watched folder or a replay hands them to the product: our header and
// completeness check (NiftiHeader), then the read through ITK that it guards (NiftiIO). A
// gzip stream (magic 1f 8b) is named .nii.gz, anything else .nii, as ITK picks the reader
// by the name.
#include "InputError.h"
#include "NiftiIO.h"
#include "ScratchFile.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const bool gzip = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const std::string path = neuroglow::WriteScratchFile(gzip ? "input.nii.gz" : "input.nii", data, size);
  try
  {
    const neuroglow::NiftiFile file = neuroglow::ReadNifti(path);
    (void)file;
  }
  catch (const neuroglow::InputError&)
  {
    // refused with its one line: the contract
  }
  return 0;
}
