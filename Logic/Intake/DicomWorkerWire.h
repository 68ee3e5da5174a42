#pragma once
// What passes between ReadDicom and its decoder worker process (ChildProcessWorker) as
// bytes: the request (the path, for messages, and the file's bytes) and the decoded image.
// Native byte order: both ends are this program on this machine. The other end is trusted
// (it is us): a short or inconsistent reply is a fault of ours (std::logic_error), not the
// file's; the file's bytes inside a request are passed on untouched, never interpreted here.

#include "DicomFile.h"

#include <cstddef>
#include <string>
#include <vector>

namespace neuroglow
{

/// A decode request as the worker receives it; `bytes` points into the request.
struct DicomDecodeRequest
{
  std::string path;
  const char* bytes = nullptr;
  std::size_t size = 0;
};

/// The request for the file `path` whose bytes are `bytes`.
std::vector<char> DecodeRequestToWire(const std::vector<char>& bytes, const std::string& path);

/// The request read back; its bytes stay in `request`.
DicomDecodeRequest DecodeRequestFromWire(const std::vector<char>& request);

/// A decoded image as the worker sends it back.
std::vector<char> DicomImageToWire(const DicomImage& image);

/// The image read back from what DicomImageToWire wrote.
DicomImage DicomImageFromWire(const std::vector<char>& bytes);

} // namespace neuroglow
