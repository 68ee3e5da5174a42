#pragma once
// Test inputs for intake: real DICOM rewritten with GDCM (the heudiconv Siemens mosaic with
// another acquisition number, series or pixel offset), small NIfTI volumes, and a sink that
// collects what a source delivers.

#include "AcquiredVolume.h"
#include "DicomFile.h"
#include "DicomTags.h"

#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

namespace neuroglow::testing
{

/// Expects `got` to be `expected` field by field, every volume's grid and voxels exactly
/// (GoogleTest failures; call through ASSERT_NO_FATAL_FAILURE: a count that differs stops).
void ExpectSameDicomImage(const DicomImage& got, const DicomImage& expected);

/// The heudiconv mosaic (axasc35.dcm: 64x64x35) from the data cache.
std::string MosaicTemplate();

/// Writes a copy of the template mosaic as acquisition (and instance) `acquisition`, with
/// `offset` added to every pixel, in series `seriesUid` (empty: the template's).
void WriteMosaic(const std::string& path, long acquisition, int offset = 0, const std::string& seriesUid = "");

/// Volumes written as Siemens mosaics of the template's series and geometry (64x64x35): where
/// each voxel lies in the mosaic is learnt from the decoder itself, from two coded mosaics.
class MosaicWriter
{
public:
  /// Writes its two coded mosaics into `scratchFolder` (an existing folder).
  explicit MosaicWriter(const std::string& scratchFolder);
  /// The grid the decoder gives the template's volume.
  const Geometry& VolumeGrid() const { return this->Grid; }
  /// `volume` (on that grid; values rounded into 0..65535) as acquisition `acquisition`.
  void Write(const std::string& path, long acquisition, const Volume& volume) const;

private:
  Geometry Grid;
  std::vector<std::size_t> PixelOfVoxel;
};

/// A DICOM text element to write: its tag, VR ("LO", "CS", ...) and value (unpadded).
struct DicomText
{
  DicomTag tag;
  std::string vr;
  std::string value;
};

/// Writes a copy of the DICOM file `from` with `values` replacing (or adding) elements.
void RewriteDicom(const std::string& from, const std::string& to, const std::vector<DicomText>& values);

/// Writes a DICOMDIR at `path` listing `fileIds` (backslash-separated, below its folder) as
/// IMAGE records under one patient, study and series record, as a CD's index would.
void WriteDicomDirectory(const std::string& path, const std::vector<std::string>& fileIds);

/// The bytes of a file (to write it in parts, as a slow writer would).
std::vector<char> FileBytes(const std::string& path);
void WriteBytes(const std::string& path, const char* data, std::size_t size, bool append = false);

/// A small volume whose voxels are `base` + a pattern of their index (integers, fits int16).
Volume PatternVolume(int nx, int ny, int nz, float base);

/// gunzips a file (philips_mprage.dcm.gz) into `path`.
void Gunzip(const std::string& from, const std::string& to);

/// Collects deliveries and log lines; Wait() blocks until a count is reached or time runs out.
class CollectingSink final : public VolumeSink
{
public:
  void Deliver(AcquiredVolume volume) override;
  void Report(LogLevel level, const std::string& message) override;
  /// True when at least `count` volumes arrived within `seconds`.
  bool WaitFor(std::size_t count, double seconds);
  /// True when a log line containing `text` arrived within `seconds`.
  bool WaitForMessage(const std::string& text, double seconds);
  std::vector<AcquiredVolume> Volumes();
  std::vector<std::string> Messages();
  std::size_t CountMessages(const std::string& text);

private:
  std::mutex Mutex;
  std::condition_variable Changed;
  std::vector<AcquiredVolume> Delivered;
  std::vector<std::string> Lines;
};

} // namespace neuroglow::testing
