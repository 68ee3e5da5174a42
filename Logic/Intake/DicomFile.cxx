#include "DicomFile.h"

#include "ChildProcessWorker.h"
#include "DicomDecode.h"
#include "DicomStructure.h"
#include "DicomWorkerWire.h"
#include "InputError.h"

#include <fstream>
#include <iomanip>
#include <iterator>
#include <sstream>

namespace neuroglow
{
namespace
{
// The decoder process's work: one request in, one image (or an InputError) out.
std::vector<char> DecodeInWorker(const std::vector<char>& request)
{
  const DicomDecodeRequest decode = DecodeRequestFromWire(request);
  return DicomImageToWire(DecodeDicom(decode.bytes, decode.size, decode.path));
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
  const ChildProcessWorker::Reply reply = decoder.Run(DecodeRequestToWire(bytes, path), limitS);
  switch (reply.outcome)
  {
    case ChildProcessWorker::Reply::Outcome::Completed: return DicomImageFromWire(reply.bytes);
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

} // namespace neuroglow
