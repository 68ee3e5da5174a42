#include "Recorder.h"

#include "DurableFiles.h"
#include "InputError.h"
#include "JsonText.h"
#include "NiftiIO.h"
#include "StoredType.h"
#include "VoxelDigest.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
double Seconds(std::chrono::steady_clock::duration d)
{
  return std::chrono::duration<double>(d).count();
}
} // namespace

namespace
{
double WallClockUnixSeconds()
{
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::FILE* OpenForAppending(const std::string& log)
{
  std::FILE* file = std::fopen(log.c_str(), "a");
  if (!file)
  {
    throw InputError(log + ": cannot write (" + std::strerror(errno) + ")");
  }
  return file;
}

// A crash can leave the last line half written: cut it off (appending after it would make it
// a broken line in the middle of the log). Returns its text, for the resume line.
std::string CutOffTornLastLine(const std::string& log)
{
  std::string text;
  {
    std::ifstream in(log, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (text.empty() || text.back() == '\n')
  {
    return {};
  }
  const std::size_t end = text.rfind('\n');
  const std::size_t keep = end == std::string::npos ? 0 : end + 1;
  std::error_code error;
  fs::resize_file(log, keep, error);
  if (error)
  {
    throw InputError(log + ": cannot cut off its torn last line (" + error.message() + ")");
  }
  return text.substr(keep);
}

// What a crash may have left in a session folder besides its log.
struct Leftovers
{
  long removed = 0;               // hidden temporary files of unfinished writes
  std::vector<fs::path> unlogged; // complete volume files the log does not name, by name
};

// Unfinished writes (hidden temporary names) are incomplete by construction: removed. A file
// with its final name is complete (renamed after fsync) even if its line is missing.
Leftovers ClearLeftovers(const fs::path& folder, const std::vector<RecordedVolume>& logged)
{
  Leftovers leftovers;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error))
  {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".tmp-vol_", 0) == 0)
    {
      fs::remove(entry.path(), error);
      ++leftovers.removed;
    }
    else if (name.rfind("vol_", 0) == 0 && entry.path().extension() == ".nii" &&
      std::none_of(logged.begin(), logged.end(), [&](const RecordedVolume& v) { return v.file == name; }))
    {
      leftovers.unlogged.push_back(entry.path());
    }
  }
  std::sort(leftovers.unlogged.begin(), leftovers.unlogged.end());
  return leftovers;
}
} // namespace

Recorder::Recorder(
  const std::string& folder, const std::string& sourceDescription, VolumeSink& next, RecordingStart start)
  : Folder(folder)
  , SourceDescription(sourceDescription)
  , Next(next)
  , Started(std::chrono::steady_clock::now())
{
  if (start == RecordingStart::Resume)
  {
    this->OpenForResume();
    return;
  }
  std::error_code error;
  fs::create_directories(folder, error);
  if (!fs::is_directory(folder, error))
  {
    throw InputError(folder + ": cannot create the session folder");
  }
  const std::string log = (fs::path(folder) / SessionLogName).string();
  if (fs::exists(log, error))
  {
    throw InputError(folder + ": already holds a recorded session; choose a new folder");
  }
  this->Log = OpenForAppending(log);
  nlohmann::json started = { { "event", "start" }, { "source", sourceDescription },
    { "wall_clock_unix_s", WallClockUnixSeconds() } };
  this->AppendLine(ToJsonText(started));
}

void Recorder::OpenForResume()
{
  const std::string log = (fs::path(this->Folder) / SessionLogName).string();
  std::error_code error;
  if (!fs::exists(log, error))
  {
    throw InputError(this->Folder + ": no " + SessionLogName + " to resume (not a recorded session)");
  }
  const std::string tornTail = CutOffTornLastLine(log);
  std::vector<std::string> notes;
  this->Before = ReadSessionLog(this->Folder, notes);
  if (!notes.empty())
  {
    throw InputError(notes.front() + "; a session damaged before its end is not resumed (replay it instead)");
  }
  const Leftovers leftovers = ClearLeftovers(this->Folder, this->Before);

  this->Log = OpenForAppending(log);
  nlohmann::json resume = { { "event", "resume" }, { "source", this->SourceDescription },
    { "wall_clock_unix_s", WallClockUnixSeconds() }, { "volumes_before", this->Before.size() },
    { "incomplete_files_removed", leftovers.removed }, { "unlogged_files_recovered", leftovers.unlogged.size() } };
  if (!tornTail.empty())
  {
    resume["torn_line_cut_off"] = tornTail;
  }
  this->AppendLine(ToJsonText(resume));
  for (const fs::path& path : leftovers.unlogged)
  {
    this->RecoverUnlogged(path.string());
  }
  for (const RecordedVolume& v : this->Before)
  {
    this->ShaBefore[v.index] = v.sha256;
    this->LastIndexBefore = std::max(this->LastIndexBefore, v.index);
  }
  this->Count = this->Before.size();
}

void Recorder::RecoverUnlogged(const std::string& path)
{
  RecordedVolume v;
  v.file = fs::path(path).filename().string();
  v.index = std::strtol(v.file.c_str() + 4, nullptr, 10);
  const NiftiFile file = ReadNifti(path); // complete, or InputError: nothing to guess
  if (file.series.volumes.size() != 1)
  {
    throw InputError(path + ": not one volume; the recording holds something else");
  }
  v.sha256 = VoxelSha256(file.series.volumes.front());
  v.storedType = file.storedType;
  v.series = this->Before.empty() ? "" : this->Before.back().series;
  v.trSeconds = this->Before.empty() ? file.series.trSeconds : this->Before.back().trSeconds;
  v.runFirstIndex = this->Before.empty() ? 0 : this->Before.back().runFirstIndex;
  v.recovered = true;
  const nlohmann::json line = { { "event", "volume" }, { "index", v.index }, { "run_first_index", v.runFirstIndex },
    { "file", v.file }, { "sha256", v.sha256 }, { "series", v.series }, { "tr_s", v.trSeconds },
    { "stored_type", v.storedType }, { "missing_before", 0 }, { "late", false }, { "recovered", true },
    { "dims", file.series.volumes.front().GetGeometry().dims } };
  this->AppendLine(ToJsonText(line));
  this->Before.push_back(std::move(v));
}

bool Recorder::TakeAfterResume(AcquiredVolume& volume, const std::string& sha256)
{
  volume.index += this->IndexShift;
  const auto recorded = this->ShaBefore.find(volume.index);
  if (recorded == this->ShaBefore.end())
  {
    return true;
  }
  if (recorded->second == sha256)
  {
    if (!this->SaidTakenBefore)
    {
      this->SaidTakenBefore = true;
      this->Next.Report(LogLevel::Info,
        "acquisition " + std::to_string(volume.index) +
          " is in the recording from before the resume: not taken again (nor any other such)");
    }
    return false;
  }
  const long shift = this->LastIndexBefore + 1 - volume.index;
  this->IndexShift += shift;
  volume.index += shift;
  if (!this->SaidRenumbered)
  {
    this->SaidRenumbered = true;
    this->Next.Report(LogLevel::Warning,
      "the source numbers its volumes from the start again (it counts arrivals): "
      "recorded on from acquisition " +
        std::to_string(volume.index) +
        "; the paradigm's clock takes no account of volumes missed while the session was stopped");
  }
  return true;
}

Recorder::~Recorder()
{
  if (this->Log)
  {
    std::fclose(this->Log);
  }
}

void Recorder::AppendLine(const std::string& json)
{
  if (std::fputs((json + "\n").c_str(), this->Log) < 0 || std::fflush(this->Log) != 0 || fsync(fileno(this->Log)) != 0)
  {
    ++this->Failures;
    this->Next.Report(
      LogLevel::Error, this->Folder + "/" + SessionLogName + ": write failed (" + std::strerror(errno) + ")");
  }
}

void Recorder::Deliver(AcquiredVolume volume)
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    const std::string sha256 = VoxelSha256(volume.volume);
    if (!this->ShaBefore.empty() && !this->TakeAfterResume(volume, sha256))
    {
      return;
    }
    char name[64];
    std::snprintf(name, sizeof(name), "vol_%06ld.nii", volume.index);
    const fs::path final = fs::path(this->Folder) / name;
    const fs::path temp = fs::path(this->Folder) / (std::string(".tmp-") + name);
    const auto begin = std::chrono::steady_clock::now();
    nlohmann::json line = { { "event", "volume" }, { "index", volume.index },
      { "run_first_index", volume.runFirstIndex }, { "file", name },
      { "arrival_s", Seconds(volume.arrival - this->Started) }, { "source", this->SourceDescription },
      { "origin", volume.origin }, { "series", volume.series }, { "tr_s", volume.trSeconds },
      { "stored_type", volume.storedType }, { "missing_before", volume.missingBefore }, { "late", volume.late },
      { "dims", volume.volume.GetGeometry().dims } };
    try
    {
      std::error_code error;
      if (fs::exists(final, error))
      {
        throw InputError(final.string() + " exists already (acquisition recorded twice)");
      }
      line["sha256"] = sha256;
      // Kept in the type it arrived in when every value fits (bit for bit either way).
      const std::string type = FitsStoredType(volume.volume, volume.storedType) ? volume.storedType : "float32";
      WriteNifti(temp.string(), volume.volume, type);
      if (!SyncPath(temp.string(), false))
      {
        throw InputError(temp.string() + ": fsync failed (" + std::strerror(errno) + ")");
      }
      fs::rename(temp, final, error);
      if (error)
      {
        throw InputError(final.string() + ": rename failed (" + error.message() + ")");
      }
      SyncPath(this->Folder, true);
      line["recorded_ms"] = 1e3 * Seconds(std::chrono::steady_clock::now() - begin);
      this->AppendLine(ToJsonText(line));
      ++this->Count;
      volume.recordedFile = final.string();
      volume.recordedSha256 = sha256;
    }
    catch (const std::exception& e)
    {
      ++this->Failures;
      std::error_code ignored;
      fs::remove(temp, ignored);
      this->Next.Report(LogLevel::Error,
        "acquisition " + std::to_string(volume.index) + " NOT RECORDED: " + e.what() + "; processing goes on");
    }
  }
  this->Next.Deliver(std::move(volume));
}

void Recorder::Report(LogLevel level, const std::string& message)
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    const nlohmann::json line = { { "event", "log" }, { "level", LogLevelName(level) },
      { "time_s", Seconds(std::chrono::steady_clock::now() - this->Started) }, { "message", message } };
    this->AppendLine(ToJsonText(line));
  }
  this->Next.Report(level, message);
}

namespace
{
// Integers only: nlohmann converts a number like 3e61 to long with undefined behaviour (found
// by fuzzing the log). A missing key is `otherwise`, or an error when that is negative.
long IntegerField(const nlohmann::json& line, const char* key, long otherwise)
{
  if (!line.contains(key))
  {
    if (otherwise < 0)
    {
      throw InputError(std::string("no ") + key);
    }
    return otherwise;
  }
  const nlohmann::json& value = line[key];
  if (!value.is_number_integer() || (value.is_number_unsigned() && value.get<std::uint64_t>() > LONG_MAX))
  {
    throw InputError(std::string(key) + " is not an integer");
  }
  return value.get<long>();
}

// One volume line of the log; throws when it is not a complete, safe entry.
RecordedVolume RecordedVolumeOf(const nlohmann::json& line)
{
  RecordedVolume v;
  v.index = IntegerField(line, "index", -1);
  v.runFirstIndex = IntegerField(line, "run_first_index", 0);
  v.file = line.at("file").get<std::string>();
  v.sha256 = line.value("sha256", "");
  v.series = line.value("series", "");
  v.storedType = line.value("stored_type", "float32");
  v.trSeconds = line.value("tr_s", 0.0);
  v.arrivalSeconds = line.value("arrival_s", 0.0);
  v.missingBefore = IntegerField(line, "missing_before", 0);
  v.late = line.value("late", false);
  v.recovered = line.value("recovered", false);
  if (v.file.empty() || v.file.find('/') != std::string::npos || v.file.find("..") != std::string::npos)
  {
    throw InputError("file name '" + v.file + "' is not a plain name in the folder");
  }
  return v;
}
} // namespace

std::vector<RecordedVolume> ReadSessionLog(const std::string& folder, std::vector<std::string>& notes)
{
  const std::string path = (fs::path(folder) / SessionLogName).string();
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(folder + ": no " + SessionLogName + " (not a recorded session)");
  }
  std::vector<RecordedVolume> volumes;
  std::string text;
  long lineNumber = 0;
  while (std::getline(in, text))
  {
    ++lineNumber;
    if (text.empty())
    {
      continue;
    }
    try
    {
      const nlohmann::json line = nlohmann::json::parse(text);
      if (line.value("event", "") == "volume")
      {
        volumes.push_back(RecordedVolumeOf(line));
      }
    }
    catch (const std::exception& e)
    {
      std::string reason = e.what(); // nlohmann's "[json.exception.parse_error.101] ..." is for programmers
      if (reason.rfind("[json.exception.", 0) == 0 && reason.find("] ") != std::string::npos)
      {
        reason.erase(0, reason.find("] ") + 2);
      }
      notes.push_back(path + ": line " + std::to_string(lineNumber) + " is not a complete volume entry (" + reason +
        "); the log is read up to there");
      break;
    }
  }
  return volumes;
}

} // namespace neuroglow
