#include "AnatomyReader.h"

#include "AnatomySeries.h"
#include "DicomDirectory.h"
#include "DicomFile.h"
#include "InputError.h"
#include "NiftiIO.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <utility>
#include <vector>

namespace neuroglow
{
namespace
{
namespace fs = std::filesystem;

using DecodedFiles = std::vector<std::pair<std::string, DicomImage>>; // file path, its image

DecodedFiles Decode(const AnatomySeries& series)
{
  DecodedFiles images;
  images.reserve(series.files.size());
  for (const std::string& file : series.files)
  {
    images.emplace_back(file, ReadDicom(file));
  }
  return images;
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
void RequireOneGrid(const DecodedFiles& files, const std::string& folder)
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
Volume SeriesVolume(DecodedFiles files, const std::string& folder)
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

} // namespace

Volume ReadAnatomy(const std::string& path)
{
  std::error_code ec;
  if (!fs::is_directory(path, ec) && !IsDicomDirectoryName(path) && LooksLikeDicom(path))
  {
    DicomImage image = ReadDicom(path);
    if (image.layout == DicomImage::Layout::Slice)
    {
      // One file of a classic series stands for its series: the rest is in its folder.
      const fs::path parent = fs::path(path).parent_path();
      const std::string folder = parent.empty() ? std::string(".") : parent.string();
      return SeriesVolume(Decode(FindSeriesInFolder(folder, image.seriesUid)), folder);
    }
    return OneVolume(std::move(image), path);
  }
  const AnatomySeries series = FindAnatomySeries(path); // a folder or a DICOMDIR
  if (series.files.empty())
  {
    return ReadNiftiVolume(path);
  }
  return SeriesVolume(Decode(series), series.where);
}

} // namespace neuroglow
