#include "FolderSource.h"

#include "AcquisitionOrder.h"
#include "DicomFile.h"
#include "DicomIdentity.h"
#include "FolderWatcher.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "SeriesGuard.h"
#include "SliceAssembler.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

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
  uri.RequireOnly({ "poll", "gap_wait", "settle", "slices", "interval", "series" });
  const auto series = uri.options.find("series");
  this->Series = series == uri.options.end() ? std::string() : series->second;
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

std::string ChooseSeriesInUri(const std::string& uri, const std::string& series)
{
  if (series.empty() || uri.rfind("folder:", 0) != 0)
  {
    return uri;
  }
  if (series.find('&') != std::string::npos)
  {
    throw InputError("series \"" + series + "\": a series named with '&' cannot be chosen; give its number");
  }
  return uri + (uri.find('?') == std::string::npos ? "?" : "&") + "series=" + series;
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

namespace
{
using NamedFileState = std::pair<const std::string, FileState>;

// An InputError's message without the path in front of it ("PATH: reason" -> "reason").
std::string ReasonOf(const std::string& error)
{
  const auto colon = error.find(": ");
  return error.substr(colon == std::string::npos ? 0 : colon + 2);
}

// Volume `n` of a DICOM file, numbered as the scanner numbered it.
AcquiredVolume DicomVolume(DicomImage& image, std::size_t n, const std::string& path, SteadyTime arrival)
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
  v.arrival = arrival;
  v.origin = path;
  return v;
}

// The watched folder while the source runs: what it knows about each file, and the buffers
// that turn complete files into volumes in acquisition order. Each public method is one step
// of the watch loop, called in the order they are declared. Times are steady-clock; the
// periods are seconds.
class FolderWatch
{
public:
  FolderWatch(const std::string& folder, bool poll, double gapWait, double settle, double interval, long slices,
    const std::string& series, VolumeSink& sink)
    : Folder(folder)
    , Watcher(folder, poll)
    , Interval(interval > 0 ? interval : (this->Watcher.Polling() ? 0.1 : 0.25))
    , Settle(settle)
    , Order(gapWait)
    , Slices(slices, gapWait)
    , Choice(series)
    , Sink(sink)
  {
    if (!poll && this->Watcher.Polling())
    {
      sink.Report(LogLevel::Warning, "folder:" + this->Folder + ": inotify unavailable, polling instead");
    }
  }

  /// Sleeps until a file event, the order buffer's next deadline or the rescan period, and
  /// marks the files that inotify says were closed after writing or renamed here.
  void WaitForFiles();
  /// Says once when the folder disappears, and again when it is back and watched.
  void FollowFolderPresence();
  /// Looks at every file (new ones when polling, files there before the start, retries).
  void RescanWhenDue();
  /// Reads the files that look complete, oldest first.
  void ReadReadyFiles();
  /// Hands whole acquisitions of a classic slice series to the order buffer.
  void OfferAssembledSlices();
  /// Delivers what the order buffer releases, saying which volumes are missing or late.
  void DeliverInOrder();
  /// At the end of the run: everything still held.
  void Flush();

private:
  void Refuse(const std::string& what, const std::string& reason);
  void Offer(AcquiredVolume v);
  void NoticeFile(const fs::directory_entry& entry, SteadyTime scanTime);
  std::vector<NamedFileState*> ReadyFilesOldestFirst();
  void ReadReadyFile(const std::string& name, FileState& state);
  bool Read(const std::string& name, FileState& state);
  void ReadNiftiFile(const std::string& name, const std::string& path);
  void ReadDicomFile(const std::string& path);
  bool IsChosen(const std::string& path);
  std::string PathOf(const std::string& name) const { return (fs::path(this->Folder) / name).string(); }

  const std::string Folder;
  FolderWatcher Watcher;
  const double Interval; // s between rescans
  const std::chrono::duration<double> Settle;
  AcquisitionOrder Order;
  SliceAssembler Slices;
  SeriesGuard Guard;
  SeriesChoice Choice;
  std::set<std::string> IgnoredSeries; // UIDs of the series left out (said once each)
  VolumeSink& Sink;
  std::map<std::string, FileState> Files;
  long Arrivals = 0;
  bool FolderGone = false;
  SteadyTime LastScan{};
};

void FolderWatch::Refuse(const std::string& what, const std::string& reason)
{
  this->Sink.Report(LogLevel::Warning, what + ": " + reason);
}

// Hands a complete volume to the order buffer, unless it is of another series or grid.
void FolderWatch::Offer(AcquiredVolume v)
{
  const std::string refusal = this->Guard.Refusal(v);
  if (!refusal.empty())
  {
    this->Refuse(v.origin, refusal);
    return;
  }
  const std::string origin = v.origin;
  const long index = v.index;
  if (!this->Order.Add(std::move(v)))
  {
    this->Refuse(origin, "duplicate of acquisition " + std::to_string(index) + "; ignored");
  }
}

void FolderWatch::WaitForFiles()
{
  const SteadyTime now = std::chrono::steady_clock::now();
  const auto deadline = this->Order.NextDeadline();
  int timeoutMs = static_cast<int>(this->Interval * 1000);
  if (deadline != SteadyTime::max())
  {
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    timeoutMs = static_cast<int>(std::clamp<long long>(wait, 0, timeoutMs));
  }
  for (const std::string& name : this->Watcher.Wait(timeoutMs, this->FolderGone))
  {
    if (!IsTemporaryName(name))
    {
      FileState& state = this->Files[name];
      state.closed = true;
      state.done = false;
      state.lastChange = std::chrono::steady_clock::now();
      std::error_code error;
      state.modified = fs::last_write_time(fs::path(this->Folder) / name, error);
    }
  }
}

void FolderWatch::FollowFolderPresence()
{
  if (!this->FolderGone)
  {
    return;
  }
  std::error_code error;
  if (fs::is_directory(this->Folder, error) && (this->Watcher.Polling() || this->Watcher.Rewatch()))
  {
    this->Sink.Report(LogLevel::Warning, "folder:" + this->Folder + ": folder is back; watching again");
    this->FolderGone = false;
    this->LastScan = {};
  }
  else if (this->LastScan != SteadyTime{})
  {
    this->Sink.Report(LogLevel::Error,
      "folder:" + this->Folder +
        ": the folder was removed or moved; waiting for it to come back (nothing received is lost)");
    this->LastScan = {};
  }
}

void FolderWatch::RescanWhenDue()
{
  const SteadyTime scanTime = std::chrono::steady_clock::now();
  const bool due = scanTime - this->LastScan >= std::chrono::duration<double>(this->Interval);
  if (!due || this->FolderGone)
  {
    return;
  }
  this->LastScan = scanTime;
  std::error_code error;
  for (fs::directory_iterator it(this->Folder, error), end; !error && it != end; it.increment(error))
  {
    this->NoticeFile(*it, scanTime);
  }
}

// One file seen by a rescan: a change restarts its wait; no change since the previous look
// makes it stable.
void FolderWatch::NoticeFile(const fs::directory_entry& entry, SteadyTime scanTime)
{
  const std::string name = entry.path().filename().string();
  std::error_code statError;
  if (IsTemporaryName(name) || !entry.is_regular_file(statError))
  {
    return;
  }
  const auto size = entry.file_size(statError);
  const auto modified = entry.last_write_time(statError);
  if (statError)
  {
    return;
  }
  auto [found, added] = this->Files.try_emplace(name);
  FileState& state = found->second;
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

// Oldest first: when two files claim one acquisition, the first written wins.
std::vector<NamedFileState*> FolderWatch::ReadyFilesOldestFirst()
{
  std::vector<NamedFileState*> ready;
  for (auto& entry : this->Files)
  {
    if (!entry.second.done && (entry.second.closed || entry.second.stableOnce))
    {
      ready.push_back(&entry);
    }
  }
  std::sort(ready.begin(), ready.end(), [](const auto* a, const auto* b) {
    return a->second.modified != b->second.modified ? a->second.modified < b->second.modified : a->first < b->first;
  });
  return ready;
}

void FolderWatch::ReadReadyFiles()
{
  for (NamedFileState* entry : this->ReadyFilesOldestFirst())
  {
    this->ReadReadyFile(entry->first, entry->second);
  }
}

// Reads one file that looks complete; one that still does not parse once it has been stable
// for the settle time is refused with its reason.
void FolderWatch::ReadReadyFile(const std::string& name, FileState& state)
{
  const std::string path = this->PathOf(name);
  std::error_code error;
  if (!fs::exists(path, error))
  {
    state.done = true; // removed before it was read: nothing to take
    return;
  }
  // Remember what was read, so that the next rescan does not take it for a new file.
  state.size = fs::file_size(path, error);
  state.modified = fs::last_write_time(path, error);
  if (this->Read(name, state))
  {
    state.done = true;
  }
  else if (std::chrono::steady_clock::now() - state.lastChange >= this->Settle)
  {
    this->Refuse(path, ReasonOf(state.lastError) + "; refused");
    state.done = true;
  }
  else
  {
    state.closed = false; // wait for the next change, or for it to stay stable
    state.stableOnce = false;
  }
}

// Returns false, with the reason in `state.lastError`, when the file does not parse (yet).
bool FolderWatch::Read(const std::string& name, FileState& state)
{
  try
  {
    if (IsNiftiFileName(name))
    {
      this->ReadNiftiFile(name, this->PathOf(name));
    }
    else
    {
      this->ReadDicomFile(this->PathOf(name));
    }
    return true;
  }
  catch (const InputError& e)
  {
    state.lastError = e.what();
    return false;
  }
}

void FolderWatch::ReadNiftiFile(const std::string& name, const std::string& path)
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
  v.index = index >= 0 ? index : this->Arrivals;
  v.series = "nifti:" + this->Folder;
  v.storedType = file.storedType;
  v.trSeconds = file.series.trSeconds;
  v.arrival = now;
  v.origin = path;
  ++this->Arrivals;
  this->Offer(std::move(v));
}

// A mosaic or multi-frame file is whole volumes; a classic slice waits in the assembler for
// the rest of its acquisition.
void FolderWatch::ReadDicomFile(const std::string& path)
{
  if (!this->IsChosen(path))
  {
    return;
  }
  DicomImage image = ReadDicom(path);
  const SteadyTime now = std::chrono::steady_clock::now();
  ++this->Arrivals;
  for (std::size_t n = 0; n < image.volumes.size(); ++n)
  {
    AcquiredVolume v = DicomVolume(image, n, path, now);
    if (image.layout != DicomImage::Layout::Slice)
    {
      this->Offer(std::move(v));
    }
    else if (this->Guard.Started() && v.series != this->Guard.Series())
    {
      this->Refuse(path, "another series (" + v.series + ", the run is " + this->Guard.Series() + "); ignored");
    }
    else if (!this->Slices.Add(std::move(v), image.imagesInAcquisition))
    {
      this->Refuse(
        path, "a second slice at the same position of acquisition " + std::to_string(image.Index()) + "; ignored");
    }
  }
}

// False, saying so once per series, for a file of a series SeriesChoice leaves out; its
// header alone is read (no decode).
bool FolderWatch::IsChosen(const std::string& path)
{
  const DicomIdentity identity = ReadDicomIdentity(path);
  const std::string refusal = this->Choice.Refusal(identity);
  if (refusal.empty())
  {
    return true;
  }
  if (this->IgnoredSeries.insert(identity.seriesInstanceUid).second)
  {
    this->Sink.Report(LogLevel::Warning,
      "folder:" + this->Folder + ": series " + SeriesName(identity) + " ignored: " + refusal + " (" +
        fs::path(path).filename().string() + " and the series' other files)");
  }
  return false;
}

void FolderWatch::OfferAssembledSlices()
{
  std::vector<std::string> problems;
  for (AcquiredVolume& v : this->Slices.Complete(std::chrono::steady_clock::now(), problems))
  {
    this->Offer(std::move(v));
  }
  for (const std::string& p : problems)
  {
    this->Refuse("folder:" + this->Folder, p);
  }
}

void FolderWatch::DeliverInOrder()
{
  for (AcquiredVolume& v : this->Order.Ready(std::chrono::steady_clock::now()))
  {
    if (v.missingBefore > 0)
    {
      this->Sink.Report(LogLevel::Warning,
        "folder:" + this->Folder + ": " + std::to_string(v.missingBefore) + " acquisition(s) missing before " +
          std::to_string(v.index) + " (dropped volume); going on");
    }
    if (v.late)
    {
      this->Sink.Report(LogLevel::Warning,
        v.origin + ": acquisition " + std::to_string(v.index) +
          " arrived after later ones were delivered; delivered late");
    }
    this->Sink.Deliver(std::move(v));
  }
}

void FolderWatch::Flush()
{
  for (AcquiredVolume& v : this->Order.Flush())
  {
    this->Sink.Deliver(std::move(v));
  }
}
} // namespace

void FolderSource::Run(VolumeSink& sink)
{
  FolderWatch watch(
    this->Folder, this->Poll, this->GapWait, this->Settle, this->Interval, this->Slices, this->Series, sink);
  while (this->KeepRunning())
  {
    watch.WaitForFiles();
    watch.FollowFolderPresence();
    watch.RescanWhenDue();
    watch.ReadReadyFiles();
    watch.OfferAssembledSlices();
    watch.DeliverInOrder();
  }
  watch.Flush();
}

} // namespace neuroglow
