#include "AnatomyReader.h"

#include "DicomFile.h"
#include "InputError.h"
#include "NiftiIO.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace neuroglow
{
namespace
{
namespace fs = std::filesystem;

struct SeriesFiles
{
  std::string description;
  std::vector<std::pair<std::string, DicomImage>> images; // file path, its image
};

// The DICOM files directly in `folder` (not DICOMDIR, which only indexes files), sorted by
// name so that every message is the same whatever order the folder lists them in.
std::vector<std::string> DicomFilesIn(const std::string& folder)
{
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
  {
    std::error_code kind;
    if (it->is_regular_file(kind) && it->path().filename() != "DICOMDIR" && LooksLikeDicom(it->path().string()))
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

// Every DICOM file of `folder` decoded, by Series Instance UID (only `onlySeriesUid`'s when
// it is not empty).
std::map<std::string, SeriesFiles> ReadSeriesFiles(const std::string& folder, const std::string& onlySeriesUid)
{
  std::map<std::string, SeriesFiles> series;
  for (const std::string& file : DicomFilesIn(folder))
  {
    DicomImage image = ReadDicom(file);
    if (!onlySeriesUid.empty() && image.seriesUid != onlySeriesUid)
    {
      continue;
    }
    SeriesFiles& s = series[image.seriesUid];
    if (s.description.empty())
    {
      s.description = image.seriesDescription;
    }
    s.images.emplace_back(file, std::move(image));
  }
  return series;
}

// `1.2.3 "T1 MPRAGE" (176 files), 1.2.4 "localizer" (3 files)`: what an operator needs to pick
// the series out of the folder.
std::string SeriesList(const std::map<std::string, SeriesFiles>& series)
{
  std::string list;
  for (const auto& [uid, files] : series)
  {
    list += (list.empty() ? "" : ", ") + (uid.empty() ? std::string("(no UID)") : uid);
    if (!files.description.empty())
    {
      list += " \"" + files.description + "\"";
    }
    list += " (" + std::to_string(files.images.size()) + (files.images.size() == 1 ? " file)" : " files)");
  }
  return list;
}

// The one 3D volume of a mosaic or enhanced multi-frame image.
Volume OneVolume(DicomImage image, const std::string& what)
{
  if (image.layout == DicomImage::Layout::Mosaic)
  {
    throw InputError(what + ": a Siemens mosaic (an fMRI volume), not a T1");
  }
  if (image.volumes.size() != 1)
  {
    throw InputError(what + ": " + std::to_string(image.volumes.size()) +
      " volumes (temporal positions) in this series; a 3D T1 is needed");
  }
  return std::move(image.volumes.front());
}

// "256x256 pixels of 1.000x1.000 mm": a slice's in-plane grid, for a message.
std::string InPlaneGrid(const Geometry& g)
{
  std::ostringstream out;
  out << g.dims[0] << "x" << g.dims[1] << " pixels of " << std::fixed << std::setprecision(3) << g.spacing[0] << "x"
      << g.spacing[1] << " mm";
  return out.str();
}

// Refuses, naming the file, a slice that is not on the first slice's in-plane grid (the
// tolerances of StackSlices, which would refuse it without saying which file).
void RequireOneGrid(const std::vector<std::pair<std::string, DicomImage>>& files, const std::string& folder)
{
  const Geometry& g0 = files.front().second.volumes.front().GetGeometry();
  for (const auto& [file, image] : files)
  {
    const Geometry& g = image.volumes.front().GetGeometry();
    const bool sameSize = g.dims[0] == g0.dims[0] && g.dims[1] == g0.dims[1];
    const bool sameSpacing =
      std::abs(g.spacing[0] - g0.spacing[0]) <= 1e-4 && std::abs(g.spacing[1] - g0.spacing[1]) <= 1e-4;
    if (!sameSize || !sameSpacing || !g.direction.isApprox(g0.direction, 1e-4))
    {
      const std::string how = sameSize && sameSpacing ? "another slice orientation than"
                                                      : InPlaneGrid(g) + ", not the " + InPlaneGrid(g0) + " of";
      throw InputError(folder + ": slices of different grids in one series: " + fs::path(file).filename().string() +
        " has " + how + " " + fs::path(files.front().first).filename().string());
    }
  }
}

// The series' volume: its one enhanced (multi-frame) file, or its classic slices stacked.
Volume SeriesVolume(std::vector<std::pair<std::string, DicomImage>> files, const std::string& folder)
{
  const bool allSlices =
    std::all_of(files.begin(), files.end(), [](const auto& f) { return f.second.layout == DicomImage::Layout::Slice; });
  if (!allSlices)
  {
    if (files.size() == 1)
    {
      return OneVolume(std::move(files.front().second), files.front().first);
    }
    throw InputError(folder + ": " + std::to_string(files.size()) +
      " files of one series that are not all classic slices (several enhanced or mosaic files); "
      "a folder holding one T1 series is needed");
  }
  if (files.size() < 2)
  {
    throw InputError(folder + ": the series has one slice (" + fs::path(files.front().first).filename().string() +
      "); a T1 of several slices is needed");
  }
  RequireOneGrid(files, folder);
  std::vector<Volume> slices;
  slices.reserve(files.size());
  for (auto& file : files)
  {
    slices.push_back(std::move(file.second.volumes.front()));
  }
  return StackSlices(std::move(slices), folder);
}

// The T1 of the one series in `folder` (of `onlySeriesUid` when it is not empty).
Volume ReadSeriesFolder(const std::string& folder, const std::string& onlySeriesUid)
{
  std::map<std::string, SeriesFiles> series = ReadSeriesFiles(folder, onlySeriesUid);
  if (series.empty())
  {
    throw InputError(
      folder + ": no DICOM files in this folder (the T1 is a NIfTI file or a folder holding its DICOM series)");
  }
  if (series.size() > 1)
  {
    throw InputError(folder + ": " + std::to_string(series.size()) +
      " DICOM series in this folder: " + SeriesList(series) + "; give a folder holding one series");
  }
  return SeriesVolume(std::move(series.begin()->second.images), folder);
}
} // namespace

Volume ReadAnatomy(const std::string& path)
{
  std::error_code ec;
  if (fs::is_directory(path, ec))
  {
    return ReadSeriesFolder(path, "");
  }
  if (LooksLikeDicom(path))
  {
    DicomImage image = ReadDicom(path);
    if (image.layout == DicomImage::Layout::Slice)
    {
      // One file of a classic series stands for its series: the rest is in its folder.
      const fs::path parent = fs::path(path).parent_path();
      return ReadSeriesFolder(parent.empty() ? std::string(".") : parent.string(), image.seriesUid);
    }
    return OneVolume(std::move(image), path);
  }
  return ReadNiftiVolume(path);
}

} // namespace neuroglow
