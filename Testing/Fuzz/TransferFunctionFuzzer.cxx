// Transfer-function presets (ParaView colour-map JSON) as a user or a colleague hands them in.
#include "InputError.h"
#include "TransferFunction.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  try
  {
    const neuroglow::TransferFunction tf =
      neuroglow::TransferFunction::ParsePreset(std::string(reinterpret_cast<const char*>(data), size), "fuzz input");
    (void)tf;
  }
  catch (const neuroglow::InputError&)
  {
  }
  return 0;
}
