#pragma once
// What an export holds, in EXPORT/manifest.json: the study and frame of reference it files
// under, each series (folder, UID, number, description) and every file with its SOP UIDs and
// SHA-256, so that a sender can tell a file that changed on disk from the one written, and a
// resend knows what there is to send. Paths are relative to the export folder.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace neuroglow
{

struct ManifestFile
{
  std::string file; // relative to the export folder
  std::string seriesInstanceUid, sopClassUid, sopInstanceUid, sha256;
};

struct DicomManifest
{
  nlohmann::json about = nlohmann::json::object(); // session, T1, study, frame of reference, series, notes
  std::vector<ManifestFile> files;
};

constexpr const char* ManifestName = "manifest.json";

/// SHA-256 of a file's bytes, lowercase hex. Throws std::runtime_error when it cannot be read.
std::string FileSha256(const std::string& path);

/// Writes EXPORT/manifest.json (through a temporary file and a rename: never half written).
void WriteManifest(const std::string& exportFolder, const DicomManifest& manifest);
/// Reads it back; InputError naming the folder when it is missing or not a manifest.
DicomManifest ReadManifest(const std::string& exportFolder);

/// Writes `value` as JSON text to `path` through `path`.tmp and a rename.
void WriteJsonFileAtomically(const std::string& path, const nlohmann::json& value);

} // namespace neuroglow
