#include "FolderSource.h"

#include "AcquisitionOrder.h"
#include "DicomFile.h"
#include "FolderWatcher.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "SeriesGuard.h"
#include "SliceAssembler.h"

#include <algorithm>
#include <filesystem>
#include <map>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
bool EndsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Names a writer uses before renaming the finished file into place.
bool IsTemporaryName(const std::string& name)
{
  return name.empty() || name[0] == '.' || EndsWith(name, ".tmp") || EndsWith(name, ".part") || EndsWith(name, "~") ||
    EndsWith(name, ".partial");
}

// What the folder knows about one file name.
struct FileState
{
  std::uintmax_t size = 0;
  fs::file_time_type modified{};
  SteadyTime lastChange{};
  bool stableOnce = false; // polling: the size was the same at the previous look
  bool closed = false;     // inotify said the writer closed it or renamed it here
  bool done = false;       // read (accepted or refused): not looked at again unless it changes
  std::string lastError;
};
} // namespace

bool IsNiftiFileName(const std::string& name)
{
  return EndsWith(name, ".nii") || EndsWith(name, ".nii.gz");
}

long IndexFromFileName(const std::string& name)
{
  std::string stem = name;
  for (const char* ext : { ".nii.gz", ".nii", ".dcm", ".ima", ".IMA" })
  {
    if (EndsWith(stem, ext))
    {
      stem.resize(stem.size() - std::string(ext).size());
      break;
    }
  }
  const auto last = stem.find_last_of("0123456789");
  if (last == std::string::npos)
  {
    return -1;
  }
  auto first = stem.find_last_not_of("0123456789", last);
  first = first == std::string::npos ? 0 : first + 1;
  const std::string digits = stem.substr(first, last - first + 1);
  return digits.size() > 9 ? -1 : std::stol(digits);
}

FolderSource::FolderSource(const SourceUri& uri)
  : Folder(uri.target)
{
  uri.RequireOnly({ "poll", "gap_wait", "settle", "slices", "interval" });
  this->Poll = uri.Number("poll", 0.0) != 0.0;
  this->GapWait = uri.Number("gap_wait", 2.0);
  this->Settle = uri.Number("settle", 2.0);
  this->Slices = static_cast<long>(uri.Number("slices", 0.0));
  this->Interval = uri.Number("interval", 0.0);
  if (this->GapWait < 0 || this->Settle < 0 || this->Slices < 0 || this->Interval < 0)
  {
    throw InputError("folder:" + this->Folder + ": gap_wait, settle, slices and interval must not be negative");
  }
}

FolderSource::~FolderSource()
{
  this->Stop();
}

void FolderSource::Prepare()
{
  std::error_code error;
  if (!fs::is_directory(this->Folder, error))
  {
    throw InputError("folder:" + this->Folder + ": no such folder");
  }
}

void FolderSource::Run(VolumeSink& sink)
{
  FolderWatcher watcher(this->Folder, this->Poll);
  if (!this->Poll && watcher.Polling())
  {
    sink.Report(LogLevel::Warning, "folder:" + this->Folder + ": inotify unavailable, polling instead");
  }
  const double interval = this->Interval > 0 ? this->Interval : (watcher.Polling() ? 0.1 : 0.25);
  const auto settle = std::chrono::duration<double>(this->Settle);
  AcquisitionOrder order(this->GapWait);
  SliceAssembler slices(this->Slices, this->GapWait);
  SeriesGuard guard;
  std::map<std::string, FileState> files;
  long arrivals = 0;
  bool folderGone = false;
  SteadyTime lastScan{};

  auto refuse = [&](const std::string& what, const std::string& reason) {
    sink.Report(LogLevel::Warning, what + ": " + reason);
  };
  // Hands a complete volume to the order buffer, unless it is of another series or grid.
  auto offer = [&](AcquiredVolume v) {
    const std::string refusal = guard.Refusal(v);
    if (!refusal.empty())
    {
      refuse(v.origin, refusal);
    }
    else
    {
      const std::string origin = v.origin;
      const long index = v.index;
      if (!order.Add(std::move(v)))
      {
        refuse(origin, "duplicate of acquisition " + std::to_string(index) + "; ignored");
      }
    }
  };
  // Reads one file; returns false when it does not parse (yet).
  auto read = [&](const std::string& name, FileState& state) {
    const std::string path = (fs::path(this->Folder) / name).string();
    try
    {
      if (IsNiftiFileName(name))
      {
        NiftiFile file = ReadNifti(path);
        const SteadyTime now = std::chrono::steady_clock::now(); // decoded: in hand
        if (file.series.volumes.size() != 1)
        {
          throw InputError(path + ": holds " + std::to_string(file.series.volumes.size()) +
            " volumes; a watched folder takes one volume per file");
        }
        AcquiredVolume v;
        v.volume = std::move(file.series.volumes.front());
        const long index = IndexFromFileName(name);
        v.index = index >= 0 ? index : arrivals;
        v.series = "nifti:" + this->Folder;
        v.storedType = file.storedType;
        v.trSeconds = file.series.trSeconds;
        v.arrival = now;
        v.origin = path;
        ++arrivals;
        offer(std::move(v));
        return true;
      }
      DicomImage image = ReadDicom(path);
      const SteadyTime now = std::chrono::steady_clock::now();
      ++arrivals;
      for (std::size_t n = 0; n < image.volumes.size(); ++n)
      {
        AcquiredVolume v;
        v.volume = std::move(image.volumes[n]);
        v.index = image.volumes.size() > 1 ? image.temporalIndices[n] : image.Index();
        if (image.layout == DicomImage::Layout::Slice && image.temporalPosition >= 0)
        {
          v.index = image.temporalPosition;
        }
        v.series = image.seriesUid;
        v.runFirstIndex = 1; // DICOM acquisition and temporal position numbers start at 1
        v.storedType = image.storedType;
        v.trSeconds = image.trSeconds;
        v.arrival = now;
        v.origin = path;
        if (image.layout == DicomImage::Layout::Slice)
        {
          if (guard.Started() && v.series != guard.Series())
          {
            refuse(path, "another series (" + v.series + ", the run is " + guard.Series() + "); ignored");
          }
          else if (!slices.Add(std::move(v), image.imagesInAcquisition))
          {
            refuse(path,
              "a second slice at the same position of acquisition " + std::to_string(image.Index()) + "; ignored");
          }
        }
        else
        {
          offer(std::move(v));
        }
      }
      return true;
    }
    catch (const InputError& e)
    {
      state.lastError = e.what();
      return false;
    }
  };

  while (this->KeepRunning())
  {
    const SteadyTime now = std::chrono::steady_clock::now();
    const auto deadline = order.NextDeadline();
    int timeoutMs = static_cast<int>(interval * 1000);
    if (deadline != SteadyTime::max())
    {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
      timeoutMs = static_cast<int>(std::clamp<long long>(wait, 0, timeoutMs));
    }
    std::vector<std::string> closed = watcher.Wait(timeoutMs, folderGone);
    if (folderGone)
    {
      std::error_code error;
      if (fs::is_directory(this->Folder, error) && (watcher.Polling() || watcher.Rewatch()))
      {
        sink.Report(LogLevel::Warning, "folder:" + this->Folder + ": folder is back; watching again");
        folderGone = false;
        lastScan = {};
      }
      else if (lastScan != SteadyTime{})
      {
        sink.Report(LogLevel::Error,
          "folder:" + this->Folder +
            ": the folder was removed or moved; waiting for it to come back (nothing received is lost)");
        lastScan = {};
      }
    }
    for (const std::string& name : closed)
    {
      if (!IsTemporaryName(name))
      {
        FileState& state = files[name];
        state.closed = true;
        state.done = false;
        state.lastChange = std::chrono::steady_clock::now();
        std::error_code error;
        state.modified = fs::last_write_time(fs::path(this->Folder) / name, error);
      }
    }
    // Rescan: new files (polling, or files there before we started) and retries.
    const SteadyTime scanTime = std::chrono::steady_clock::now();
    const bool rescan = scanTime - lastScan >= std::chrono::duration<double>(interval);
    if (rescan && !folderGone)
    {
      lastScan = scanTime;
      std::error_code error;
      for (fs::directory_iterator it(this->Folder, error), end; !error && it != end; it.increment(error))
      {
        const std::string name = it->path().filename().string();
        std::error_code statError;
        if (IsTemporaryName(name) || !it->is_regular_file(statError))
        {
          continue;
        }
        const auto size = it->file_size(statError);
        const auto modified = it->last_write_time(statError);
        if (statError)
        {
          continue;
        }
        auto [entry, added] = files.try_emplace(name);
        FileState& state = entry->second;
        if (added || size != state.size || modified != state.modified)
        {
          const bool wasDone = state.done && !added;
          state.stableOnce = false;
          state.size = size;
          state.modified = modified;
          state.lastChange = scanTime;
          state.done = false;
          if (wasDone)
          {
            state.closed = false; // rewritten in place: read again once it is complete
          }
          // A file already there at start (or seen for the first time) is stable enough when
          // it does not change until the next look.
        }
        else if (!state.done)
        {
          state.stableOnce = true;
        }
      }
    }
    // Ready files, oldest first: when two claim one acquisition, the first written wins.
    std::vector<std::pair<const std::string, FileState>*> ready;
    for (auto& entry : files)
    {
      if (!entry.second.done && (entry.second.closed || entry.second.stableOnce))
      {
        ready.push_back(&entry);
      }
    }
    std::sort(ready.begin(), ready.end(), [](const auto* a, const auto* b) {
      return a->second.modified != b->second.modified ? a->second.modified < b->second.modified : a->first < b->first;
    });
    for (auto* entry : ready)
    {
      const std::string& name = entry->first;
      FileState& state = entry->second;
      const std::string path = (fs::path(this->Folder) / name).string();
      std::error_code error;
      if (!fs::exists(path, error))
      {
        state.done = true; // removed before it was read: nothing to take
        continue;
      }
      // Remember what was read, so that the next rescan does not take it for a new file.
      state.size = fs::file_size(path, error);
      state.modified = fs::last_write_time(path, error);
      if (read(name, state))
      {
        state.done = true;
      }
      else if (std::chrono::steady_clock::now() - state.lastChange >= settle)
      {
        refuse(path,
          state.lastError.substr(state.lastError.find(": ") == std::string::npos ? 0 : state.lastError.find(": ") + 2) +
            "; refused");
        state.done = true;
      }
      else
      {
        state.closed = false; // wait for the next change, or for it to stay stable
        state.stableOnce = false;
      }
    }
    std::vector<std::string> problems;
    for (AcquiredVolume& v : slices.Complete(std::chrono::steady_clock::now(), problems))
    {
      offer(std::move(v));
    }
    for (const std::string& p : problems)
    {
      refuse("folder:" + this->Folder, p);
    }
    for (AcquiredVolume& v : order.Ready(std::chrono::steady_clock::now()))
    {
      if (v.missingBefore > 0)
      {
        sink.Report(LogLevel::Warning,
          "folder:" + this->Folder + ": " + std::to_string(v.missingBefore) + " acquisition(s) missing before " +
            std::to_string(v.index) + " (dropped volume); going on");
      }
      if (v.late)
      {
        sink.Report(LogLevel::Warning,
          v.origin + ": acquisition " + std::to_string(v.index) +
            " arrived after later ones were delivered; delivered late");
      }
      sink.Deliver(std::move(v));
    }
  }
  for (AcquiredVolume& v : order.Flush())
  {
    sink.Deliver(std::move(v));
  }
}

} // namespace neuroglow
