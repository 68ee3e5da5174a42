#pragma once
// Writes every accepted volume to the session folder *before* anything processes it, then
// passes it on. One NIfTI per volume, vol_NNNNNN.nii (uncompressed: fast, and readable up to
// the last complete file after a crash) in the type it arrived in, written to a hidden temp
// name, fsync'ed and renamed, so a file with the final name is always complete. Each volume
// adds a line to session.jsonl (arrival times, source, acquisition index, SHA-256 of the
// voxels), as do the sources' log lines; the log is fsync'ed line by line.

#include "AcquiredVolume.h"

#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace neuroglow
{

/// One volume line of a session log.
struct RecordedVolume
{
  long index = 0;
  long runFirstIndex = 0; // as AcquiredVolume::runFirstIndex
  std::string file;       // name inside the session folder
  std::string sha256;
  std::string series;
  std::string storedType;
  double trSeconds = 0.0;
  double arrivalSeconds = 0.0; // since the recording started
  long missingBefore = 0;
  bool late = false;
  bool recovered = false; // logged at a resume: the file was complete, its line had not been written
};

enum class RecordingStart
{
  New,   // a new recording: the folder must not hold one
  Resume // append to the recording in the folder (after a crash or a stop)
};

class Recorder final : public VolumeSink
{
public:
  /// Creates `folder` if needed. Throws InputError when it cannot, or when it already holds a
  /// recording (a session is never overwritten). `next` receives each volume once recorded.
  /// With RecordingStart::Resume the folder must hold a recording, which is continued: a log
  /// line torn by a crash is cut off (and kept in the resume line), hidden temporary files of
  /// unfinished writes are removed, a complete volume file the log does not name yet (killed
  /// between its rename and its line) gets its line, and a resume line is appended. Throws
  /// InputError when there is nothing to resume or the log is damaged before its last line.
  /// A resumed recorder does not take a volume twice: one with the index and the voxels of a
  /// recorded one is dropped (said once); one whose index is taken by other voxels (a source
  /// that counts arrivals from 1 again, as IGTL does) is numbered on after the last recorded.
  Recorder(const std::string& folder, const std::string& sourceDescription, VolumeSink& next,
    RecordingStart start = RecordingStart::New);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void Deliver(AcquiredVolume volume) override;
  void Report(LogLevel level, const std::string& message) override;

  /// Volumes in the recording, those from before a resume included.
  std::size_t Recorded() const { return this->Count; }
  std::size_t Failed() const { return this->Failures; }
  /// Resumed: the volumes the recording held when it was opened, in log order.
  const std::vector<RecordedVolume>& RecordedBefore() const { return this->Before; }

private:
  void AppendLine(const std::string& json);
  void OpenForResume(); // the resume steps of the constructor
  /// Resuming: logs a complete volume file whose line a crash kept from being written.
  void RecoverUnlogged(const std::string& path);
  /// Resumed: false when the volume is already in the recording (drops it); renumbers a
  /// volume whose index the recording holds with other voxels. `sha256` is its digest.
  bool TakeAfterResume(AcquiredVolume& volume, const std::string& sha256);

  std::string Folder;
  std::string SourceDescription;
  VolumeSink& Next;
  std::FILE* Log = nullptr;
  std::mutex Mutex;
  SteadyTime Started;
  std::size_t Count = 0, Failures = 0;
  std::vector<RecordedVolume> Before;
  std::map<long, std::string> ShaBefore; // index -> voxel digest, of Before
  long LastIndexBefore = 0;
  long IndexShift = 0; // added to the source's indices once they restart
  bool SaidTakenBefore = false, SaidRenumbered = false;
};

/// The name of the log inside a session folder.
constexpr const char* SessionLogName = "session.jsonl";

/// Reads the volume lines of a session log in order. Stops at the first line that is not
/// complete JSON (the tail a crash may leave) with a note in `notes`. Throws InputError when
/// the log is missing.
std::vector<RecordedVolume> ReadSessionLog(const std::string& folder, std::vector<std::string>& notes);

} // namespace neuroglow
