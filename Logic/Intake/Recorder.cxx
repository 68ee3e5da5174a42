#include "Recorder.h"

#include "InputError.h"
#include "JsonText.h"
#include "NiftiIO.h"
#include "StoredType.h"
#include "VoxelDigest.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
// Flushes a file's (or a folder's) data to the disk; false when the system says it could not.
bool SyncPath(const std::string& path, bool folder)
{
  const int fd = open(path.c_str(), folder ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0)
  {
    return false;
  }
  const bool ok = fsync(fd) == 0;
  close(fd);
  return ok;
}

double Seconds(std::chrono::steady_clock::duration d)
{
  return std::chrono::duration<double>(d).count();
}
} // namespace

Recorder::Recorder(const std::string& folder, const std::string& sourceDescription, VolumeSink& next)
  : Folder(folder)
  , SourceDescription(sourceDescription)
  , Next(next)
  , Started(std::chrono::steady_clock::now())
{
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
  this->Log = std::fopen(log.c_str(), "a");
  if (!this->Log)
  {
    throw InputError(log + ": cannot write (" + std::strerror(errno) + ")");
  }
  nlohmann::json start = { { "event", "start" }, { "source", sourceDescription },
    { "wall_clock_unix_s",
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() } };
  this->AppendLine(ToJsonText(start));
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
  if (std::fputs((json + "\n").c_str(), this->Log) < 0 || std::fflush(this->Log) != 0 ||
    fsync(fileno(this->Log)) != 0)
  {
    ++this->Failures;
    this->Next.Report(LogLevel::Error, this->Folder + "/" + SessionLogName + ": write failed (" +
        std::strerror(errno) + ")");
  }
}

void Recorder::Deliver(AcquiredVolume volume)
{
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    char name[64];
    std::snprintf(name, sizeof(name), "vol_%06ld.nii", volume.index);
    const fs::path final = fs::path(this->Folder) / name;
    const fs::path temp = fs::path(this->Folder) / (std::string(".tmp-") + name);
    const auto begin = std::chrono::steady_clock::now();
    nlohmann::json line = { { "event", "volume" }, { "index", volume.index }, { "file", name },
      { "arrival_s", Seconds(volume.arrival - this->Started) }, { "source", this->SourceDescription },
      { "origin", volume.origin }, { "series", volume.series }, { "tr_s", volume.trSeconds },
      { "stored_type", volume.storedType }, { "missing_before", volume.missingBefore },
      { "late", volume.late }, { "dims", volume.volume.GetGeometry().dims } };
    try
    {
      std::error_code error;
      if (fs::exists(final, error))
      {
        throw InputError(final.string() + " exists already (acquisition recorded twice)");
      }
      line["sha256"] = VoxelSha256(volume.volume);
      // Kept in the type it arrived in when every value fits (bit for bit either way).
      const std::string type =
        FitsStoredType(volume.volume, volume.storedType) ? volume.storedType : "float32";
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
    }
    catch (const std::exception& e)
    {
      ++this->Failures;
      std::error_code ignored;
      fs::remove(temp, ignored);
      this->Next.Report(LogLevel::Error, "acquisition " + std::to_string(volume.index) +
          " NOT RECORDED: " + e.what() + "; processing goes on");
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
    nlohmann::json line;
    try
    {
      line = nlohmann::json::parse(text);
      if (line.value("event", "") != "volume")
      {
        continue;
      }
      RecordedVolume v;
      v.index = line.at("index").get<long>();
      v.file = line.at("file").get<std::string>();
      v.sha256 = line.value("sha256", "");
      v.series = line.value("series", "");
      v.storedType = line.value("stored_type", "float32");
      v.trSeconds = line.value("tr_s", 0.0);
      v.arrivalSeconds = line.value("arrival_s", 0.0);
      v.missingBefore = line.value("missing_before", 0L);
      v.late = line.value("late", false);
      if (v.file.empty() || v.file.find('/') != std::string::npos || v.file.find("..") != std::string::npos)
      {
        throw InputError("file name '" + v.file + "' is not a plain name in the folder");
      }
      volumes.push_back(std::move(v));
    }
    catch (const std::exception& e)
    {
      notes.push_back(path + ": line " + std::to_string(lineNumber) + " is not a complete volume entry (" +
        e.what() + "); the log is read up to there");
      break;
    }
  }
  return volumes;
}

} // namespace neuroglow
