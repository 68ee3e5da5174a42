#pragma once
// One fMRI volume as it came from the scanner, with what intake knows about it. Times are on
// std::chrono::steady_clock (monotonic: the wall clock may jump during a scan); TR in seconds.

#include "Volume.h"

#include <chrono>
#include <string>

namespace neuroglow
{

using SteadyTime = std::chrono::steady_clock::time_point;

struct AcquiredVolume
{
  Volume volume;
  /// The scanner's acquisition number (DICOM), the number in the file name (NIfTI), the
  /// recorded index (a session), or the arrival count (IGTL, a 4D replay).
  long index = 0;
  /// The index this numbering gives the run's first acquisition, whether or not it came:
  /// DICOM numbers acquisitions from 1, file names, replays and IGTL from 0. With it a
  /// session started late keeps the paradigm's phase (time = (index - this) x TR).
  long runFirstIndex = 0;
  /// Acquisitions missing just before this one (a dropped volume): the run goes on.
  long missingBefore = 0;
  /// Arrived after later acquisitions had been delivered (it waited longer than the gap
  /// wait); delivered anyway so that it is recorded, flagged so processing can skip it.
  bool late = false;
  double trSeconds = 0.0;             // 0 when the source does not know it
  SteadyTime arrival{};               // when the complete volume was in hand
  std::string series;                 // SeriesInstanceUID, IGTL device name, or the file's name
  std::string origin;                 // where it came from: a file path, a peer address
  std::string storedType = "float32"; // the voxels' type at the source: float32, int16, ...
  /// Set by the Recorder once the volume is safely on disk: its file and the SHA-256 of its
  /// voxels (VoxelSha256); empty when it could not be recorded. A queue can then keep the
  /// file's name instead of the voxels, and check them when it reads them back.
  std::string recordedFile;
  std::string recordedSha256;
};

enum class LogLevel
{
  Info,
  Warning,
  Error
};

const char* LogLevelName(LogLevel level);

/// Where a Source delivers. Both calls come from the source's own thread, one at a time.
class VolumeSink
{
public:
  virtual ~VolumeSink() = default;
  /// A complete volume, in acquisition order (except volumes flagged `late`).
  virtual void Deliver(AcquiredVolume volume) = 0;
  /// One line a user can act on (a refused file, a dropped connection, a gap).
  virtual void Report(LogLevel level, const std::string& message) = 0;
};

} // namespace neuroglow
