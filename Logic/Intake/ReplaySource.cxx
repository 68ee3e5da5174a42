#include "ReplaySource.h"

#include "FolderSource.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "Recorder.h"
#include "VoxelDigest.h"

#include <algorithm>
#include <filesystem>

namespace neuroglow
{
namespace fs = std::filesystem;

ReplaySource::ReplaySource(const SourceUri& uri)
  : Uri(uri.scheme + ":" + uri.target)
  , Path(uri.target)
{
  uri.RequireOnly({ "speed", "tr" });
  this->Speed = uri.Number("speed", 1.0);
  this->Tr = uri.Number("tr", 0.0);
  if (this->Speed < 0 || this->Tr < 0)
  {
    throw InputError(this->Uri + ": speed and tr must not be negative");
  }
  std::error_code error;
  if (fs::is_directory(this->Path, error))
  {
    if (fs::exists(fs::path(this->Path) / SessionLogName, error))
    {
      for (const RecordedVolume& r : ReadSessionLog(this->Path, this->Notes))
      {
        this->Items.push_back({ r.index, r.runFirstIndex, (fs::path(this->Path) / r.file).string(), r.sha256, r.series,
          r.trSeconds, r.missingBefore, r.late });
      }
    }
    else
    {
      for (const auto& entry : fs::directory_iterator(this->Path, error))
      {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && name[0] != '.' && IsNiftiFileName(name))
        {
          this->Items.push_back(
            { IndexFromFileName(name), 0, entry.path().string(), "", "replay:" + this->Path, 0.0, 0, false });
        }
      }
      std::sort(this->Items.begin(), this->Items.end(),
        [](const Item& a, const Item& b) { return a.index != b.index ? a.index < b.index : a.file < b.file; });
      for (std::size_t n = 0; n < this->Items.size(); ++n)
      {
        if (this->Items[n].index < 0)
        {
          this->Items[n].index = static_cast<long>(n);
        }
      }
    }
    if (this->Items.empty())
    {
      throw InputError(this->Uri + ": no volumes (no NIfTI files, or an empty session log)");
    }
  }
  else
  {
    NiftiFile file = ReadNifti(this->Path);
    this->Series = std::move(file.series);
    this->SeriesType = file.storedType;
    for (std::size_t t = 0; t < this->Series.volumes.size(); ++t)
    {
      this->Items.push_back(
        { static_cast<long>(t), 0, "", "", "replay:" + this->Path, this->Series.trSeconds, 0, false });
    }
  }
}

ReplaySource::~ReplaySource()
{
  this->Stop();
}

void ReplaySource::Run(VolumeSink& sink)
{
  for (const std::string& note : this->Notes)
  {
    sink.Report(LogLevel::Warning, note);
  }
  if (this->Speed > 0 && this->Tr <= 0 &&
    std::all_of(this->Items.begin(), this->Items.end(), [](const Item& i) { return i.trSeconds <= 0; }))
  {
    sink.Report(LogLevel::Warning, this->Uri + ": the files carry no TR; pacing at 2 s (give ?tr=S)");
  }
  const SteadyTime start = std::chrono::steady_clock::now();
  double due = 0.0; // seconds after start, at the replay's speed
  for (std::size_t n = 0; n < this->Items.size() && this->KeepRunning(); ++n)
  {
    const Item& item = this->Items[n];
    AcquiredVolume v;
    v.index = item.index;
    v.runFirstIndex = item.runFirstIndex;
    v.series = item.series;
    v.missingBefore = item.missingBefore;
    v.late = item.late;
    try
    {
      if (item.file.empty())
      {
        v.volume = this->Series.volumes[n];
        v.storedType = this->SeriesType;
        v.origin = this->Path;
      }
      else
      {
        NiftiFile file = ReadNifti(item.file);
        if (file.series.volumes.size() != 1)
        {
          throw InputError(item.file + ": holds " + std::to_string(file.series.volumes.size()) + " volumes, not one");
        }
        v.volume = std::move(file.series.volumes.front());
        v.storedType = file.storedType;
        v.origin = item.file;
        if (!item.sha256.empty() && VoxelSha256(v.volume) != item.sha256)
        {
          throw InputError(item.file + ": voxels differ from the recorded SHA-256 (file altered or damaged)");
        }
      }
    }
    catch (const InputError& e)
    {
      sink.Report(LogLevel::Warning, std::string(e.what()) + "; skipped");
      continue;
    }
    v.trSeconds = this->Tr > 0 ? this->Tr : item.trSeconds;
    if (this->Speed > 0 && n > 0)
    {
      due += (v.trSeconds > 0 ? v.trSeconds : 2.0) / this->Speed;
      const SteadyTime at =
        start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(due));
      while (this->KeepRunning() && std::chrono::steady_clock::now() < at)
      {
        std::this_thread::sleep_until(std::min(at, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
      }
      if (!this->KeepRunning())
      {
        break;
      }
    }
    v.arrival = std::chrono::steady_clock::now();
    sink.Deliver(std::move(v));
  }
  this->Done = true;
}

} // namespace neuroglow
