// A session's log (session.jsonl) as a replay or a resume reads it: after a crash its tail
// may be torn, and a recording may have been edited by hand.
#include "InputError.h"
#include "Recorder.h"
#include "ScratchFile.h"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string log = neuroglow::WriteScratchFile(neuroglow::SessionLogName, data, size);
  try
  {
    std::vector<std::string> notes;
    const auto volumes = neuroglow::ReadSessionLog(std::filesystem::path(log).parent_path().string(), notes);
    (void)volumes;
  }
  catch (const neuroglow::InputError&)
  {
  }
  return 0;
}
