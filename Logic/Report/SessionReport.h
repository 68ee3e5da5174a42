#pragma once
// Everything the session report holds, read from a finished session folder (SessionExports.h,
// LiveSession): who and what (the T1's DICOM identity, the fMRI series), the design, every
// setting as session_command.json keeps it, the run's quality (motion, FD and censoring, DVARS
// spikes, tSNR), the final map's activated clusters with their peaks (RAS mm) and atlas
// labels, the latencies, and the pictures (the map as a slice mosaic, two 3D views).
// A part of the folder that is missing or unreadable is named in `missing` and its part of the
// report says so; only a folder without session_command.json is refused (not a session).

#include "ActivatedClusters.h"
#include "DicomIdentity.h"
#include "ReportTables.h"
#include "SessionOptions.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace neuroglow
{

struct ReportInputs
{
  std::string atlasFolder; // aal.nii.gz + aal.nii.txt (+ ch2.nii.gz); "": DefaultAtlasFolder
  bool views = true;       // the two 3D views (need an X display for OpenGL)
  int viewWidth = 480, viewHeight = 400;
};

struct ReportedEvent
{
  double onsetS = 0.0, durationS = 0.0;
  std::string trialType;
};

/// One processed volume's quality (qa.tsv) and motion (motion.par, in degrees and mm).
struct VolumeReport
{
  long acquisition = 0;
  double timeS = 0.0, fdMm = 0.0, dvarsPercent = 0.0;
  bool spike = false, overFdThreshold = false;
};

struct ReportPicture
{
  std::string id, title, caption;
  std::vector<std::uint8_t> png;
  int width = 0, height = 0;
};

class SessionReport
{
public:
  /// Throws InputError (one line) when `folder` is not a session folder.
  static SessionReport Read(const std::string& folder, const ReportInputs& inputs);

  std::string folder, version, createdUtc;
  nlohmann::json settings; // session_command.json as written: every option
  SessionOptions options;

  std::optional<DicomIdentity> identity; // the T1's; empty for NIfTI (identityNote says why)
  std::string identityNote;
  std::string fmriSeries; // grid, voxel size, TR, volumes of the fMRI run

  std::vector<ReportedEvent> events;       // events.tsv
  std::vector<std::vector<double>> motion; // per volume: rx ry rz (deg), tx ty tz (mm)
  std::vector<double> fdMm;                // fd.tsv, per volume
  std::vector<VolumeReport> volumes;       // qa.tsv
  nlohmann::json quality;                  // qa.json
  double fdThresholdMm = 0.0;              // censoring's (or the QA flag's) threshold
  bool censoring = false;                  // volumes over it were left out of the maps

  std::string mapFile, mapStatistic, maskSource, thresholdRule;
  long mapVolumes = 0, passingVoxels = 0;
  std::vector<ActivatedCluster> clusters;
  std::string atlasNote; // why a cluster has no atlas label, or which atlas gave them

  SessionLatencies latencies;
  bool hasLatencies = false;

  std::vector<ReportPicture> pictures; // the mosaic, the 3D views
  std::string brainShown;              // what the 3D views draw: the brain alone or the whole T1
  std::vector<std::string> missing;    // "timings.jsonl: not in the folder", one line each
};

} // namespace neuroglow
