#include "AnatomySeries.h"

#include "DicomDirectory.h"
#include "DicomStructure.h"
#include "InputError.h"

#include <algorithm>
#include <filesystem>
#include <map>

namespace neuroglow
{
namespace
{
namespace fs = std::filesystem;

// The DICOM files directly in `folder` (not DICOMDIR, which only indexes files), sorted by
// name so that every message is the same whatever order the folder lists them in.
std::vector<std::string> DicomFilesIn(const std::string& folder)
{
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
  {
    std::error_code kind;
    if (it->is_regular_file(kind) && !IsDicomDirectoryName(it->path().string()) && LooksLikeDicom(it->path().string()))
    {
      files.push_back(it->path().string());
    }
  }
  if (ec)
  {
    throw InputError(folder + ": the folder cannot be listed (" + ec.message() + ")");
  }
  std::sort(files.begin(), files.end());
  return files;
}

// `series 2: 1.2.3 "T1 MPRAGE" (176 files), series 1: 1.2.4 "localizer" (3 files)`: what an
// operator needs to pick the series out of the folder.
std::string SeriesList(const std::map<std::string, AnatomySeries>& series)
{
  std::string list;
  for (const auto& [uid, s] : series)
  {
    list += list.empty() ? "" : ", ";
    if (s.identity.seriesNumber >= 0)
    {
      list += "series " + std::to_string(s.identity.seriesNumber) + ": ";
    }
    list += uid.empty() ? std::string("(no UID)") : uid;
    if (!s.identity.seriesDescription.empty())
    {
      list += " \"" + s.identity.seriesDescription + "\"";
    }
    list += " (" + std::to_string(s.files.size()) + (s.files.size() == 1 ? " file)" : " files)");
  }
  return list;
}

// The one series among `files` (of `seriesUid` when it is not empty), grouped by their headers.
AnatomySeries OneSeriesOf(
  const std::vector<std::string>& files, const std::string& where, const std::string& seriesUid, const char* kind)
{
  std::map<std::string, AnatomySeries> series;
  for (const std::string& file : files)
  {
    DicomIdentity identity = ReadDicomIdentity(file);
    if (!seriesUid.empty() && identity.seriesInstanceUid != seriesUid)
    {
      continue;
    }
    AnatomySeries& s = series[identity.seriesInstanceUid];
    if (s.files.empty())
    {
      s.where = where;
      s.identity = std::move(identity);
    }
    s.files.push_back(file);
  }
  if (series.empty())
  {
    throw InputError(
      where + ": no DICOM files in this " + kind + " (the T1 is a NIfTI file or a folder holding its DICOM series)");
  }
  if (series.size() > 1)
  {
    throw InputError(where + ": " + std::to_string(series.size()) + " DICOM series in this " + kind + ": " +
      SeriesList(series) + "; give a folder holding one series");
  }
  return std::move(series.begin()->second);
}

AnatomySeries DicomDirectorySeries(const std::string& dicomdir)
{
  std::vector<std::string> files = DicomDirectoryImageFiles(dicomdir);
  std::sort(files.begin(), files.end());
  return OneSeriesOf(files, dicomdir, "", "DICOMDIR");
}
} // namespace

AnatomySeries FindSeriesInFolder(const std::string& folder, const std::string& seriesUid)
{
  return OneSeriesOf(DicomFilesIn(folder), folder, seriesUid, "folder");
}

AnatomySeries FindAnatomySeries(const std::string& path)
{
  std::error_code ec;
  if (fs::is_directory(path, ec))
  {
    const std::vector<std::string> files = DicomFilesIn(path);
    const fs::path dicomdir = fs::path(path) / "DICOMDIR";
    if (files.empty() && fs::is_regular_file(dicomdir, ec))
    {
      return DicomDirectorySeries(dicomdir.string());
    }
    return OneSeriesOf(files, path, "", "folder");
  }
  if (IsDicomDirectoryName(path) && fs::is_regular_file(path, ec))
  {
    return DicomDirectorySeries(path);
  }
  if (LooksLikeDicom(path))
  {
    AnatomySeries file;
    file.where = path;
    file.files = { path };
    file.identity = ReadDicomIdentity(path);
    return file;
  }
  return {};
}

} // namespace neuroglow
