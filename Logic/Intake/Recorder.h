#pragma once
// Writes every accepted volume to the session folder *before* anything processes it, then
// passes it on. One NIfTI per volume, vol_NNNNNN.nii (uncompressed: fast, and readable up to
// the last complete file after a crash) in the type it arrived in, written to a hidden temp
// name, fsync'ed and renamed, so a file with the final name is always complete. Each volume
// adds a line to session.jsonl (arrival times, source, acquisition index, SHA-256 of the
// voxels), as do the sources' log lines; the log is fsync'ed line by line.

#include "AcquiredVolume.h"

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace neuroglow
{

class Recorder final : public VolumeSink
{
public:
  /// Creates `folder` if needed. Throws InputError when it cannot, or when it already holds a
  /// recording (a session is never overwritten). `next` receives each volume once recorded.
  Recorder(const std::string& folder, const std::string& sourceDescription, VolumeSink& next);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void Deliver(AcquiredVolume volume) override;
  void Report(LogLevel level, const std::string& message) override;

  std::size_t Recorded() const { return this->Count; }
  std::size_t Failed() const { return this->Failures; }

private:
  void AppendLine(const std::string& json);

  std::string Folder;
  std::string SourceDescription;
  VolumeSink& Next;
  std::FILE* Log = nullptr;
  std::mutex Mutex;
  SteadyTime Started;
  std::size_t Count = 0, Failures = 0;
};

/// One volume line of a session log.
struct RecordedVolume
{
  long index = 0;
  std::string file; // name inside the session folder
  std::string sha256;
  std::string series;
  std::string storedType;
  double trSeconds = 0.0;
  double arrivalSeconds = 0.0; // since the recording started
  long missingBefore = 0;
  bool late = false;
};

/// The name of the log inside a session folder.
constexpr const char* SessionLogName = "session.jsonl";

/// Reads the volume lines of a session log in order. Stops at the first line that is not
/// complete JSON (the tail a crash may leave) with a note in `notes`. Throws InputError when
/// the log is missing.
std::vector<RecordedVolume> ReadSessionLog(const std::string& folder, std::vector<std::string>& notes);

} // namespace neuroglow
