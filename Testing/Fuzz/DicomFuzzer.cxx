// DICOM files from a scanner's real-time export: the structure walk that refuses truncated
// and malformed files before GDCM sees them, then the decode into volumes (mosaic and CSA
// header, enhanced multi-frame functional groups, classic slices). Each input is read as the
// product reads it (the decode in its worker process) and then again in this process, so
// that coverage and the sanitizers see the decode (the worker's do not reach the fuzzer) and
// what the worker sent back is checked against it.
#include "DicomFile.h"
#include "InputError.h"
#include "ScratchFile.h"

#include <cstring>

namespace
{
bool SameImage(const neuroglow::DicomImage& a, const neuroglow::DicomImage& b)
{
  if (a.volumes.size() != b.volumes.size() || a.storedType != b.storedType || a.seriesUid != b.seriesUid ||
    a.Index() != b.Index() || a.temporalIndices != b.temporalIndices)
  {
    return false;
  }
  for (std::size_t n = 0; n < a.volumes.size(); ++n)
  {
    const auto& x = a.volumes[n].Data();
    const auto& y = b.volumes[n].Data();
    if (x.size() != y.size() || std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) != 0 ||
      !a.volumes[n].GetGeometry().SameGrid(b.volumes[n].GetGeometry(), 0.0))
    {
      return false;
    }
  }
  return true;
}

// The outcome of one read: the image, or the one-line refusal.
struct Outcome
{
  neuroglow::DicomImage image;
  std::string refusal;
};

template <typename Read>
Outcome Try(Read read, const std::string& path)
{
  Outcome o;
  try
  {
    o.image = read(path);
  }
  catch (const neuroglow::InputError& e)
  {
    o.refusal = e.what();
  }
  return o;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string path = neuroglow::WriteScratchFile("input.dcm", data, size);
  if (!neuroglow::LooksLikeDicom(path))
  {
    return 0;
  }
  const Outcome isolated = Try([](const std::string& p) { return neuroglow::ReadDicom(p); }, path);
  if (isolated.refusal.find("crashes on this file") != std::string::npos)
  {
    return 0; // refused as the product refuses it; here it would end the fuzzer
  }
  const Outcome here = Try([](const std::string& p) { return neuroglow::ReadDicomInThisProcess(p); }, path);
  if (isolated.refusal != here.refusal || (here.refusal.empty() && !SameImage(isolated.image, here.image)))
  {
    __builtin_trap(); // the worker's answer is not the decode's
  }
  return 0;
}
