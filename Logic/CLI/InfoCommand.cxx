// neuroglow info FILE: the geometry and value range of a NIfTI file as JSON (RAS mm).
#include "Commands.h"

#include "JsonText.h"
#include "NiftiIO.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <utility>

namespace neuroglow::cli
{

namespace
{
struct InfoOptions
{
  std::string file; // NIfTI, 3D or 4D
};

// The smallest and largest finite voxel values of the series; infinities when it has none.
std::pair<double, double> FiniteRange(const VolumeSeries& series)
{
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Volume& v : series.volumes)
  {
    for (float x : v.Data())
    {
      if (std::isfinite(x))
      {
        lo = std::min<double>(lo, x);
        hi = std::max<double>(hi, x);
      }
    }
  }
  return { lo, hi };
}

nlohmann::json DirectionRows(const Geometry& g)
{
  nlohmann::json direction = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
  {
    direction.push_back({ g.direction(r, 0), g.direction(r, 1), g.direction(r, 2) });
  }
  return direction;
}

// A number, or null when there is none (JSON has no infinity or NaN).
nlohmann::json NumberOrNull(double value, bool present)
{
  return present ? nlohmann::json(value) : nlohmann::json();
}

nlohmann::json InfoReport(const std::string& path, const NiftiFile& file)
{
  const Geometry& g = file.series.geometry;
  const auto [lo, hi] = FiniteRange(file.series);
  nlohmann::json out;
  out["file"] = path;
  out["dims"] = g.dims;
  out["spacing"] = g.spacing;
  out["origin"] = g.origin;
  out["direction"] = DirectionRows(g);
  out["world_bounds"] = g.WorldBounds();
  out["volumes"] = file.series.volumes.size();
  out["components"] = file.series.volumes.front().GetComponents();
  out["tr_s"] = NumberOrNull(file.series.trSeconds, file.series.trSeconds > 0);
  out["datatype"] = file.storedType;
  out["min"] = NumberOrNull(lo, std::isfinite(lo));
  out["max"] = NumberOrNull(hi, std::isfinite(hi));
  return out;
}

void RunInfo(const InfoOptions& o)
{
  const NiftiFile file = ReadNifti(o.file);
  for (const auto& note : file.notes)
  {
    std::cerr << "neuroglow: note: " << note << "\n";
  }
  std::cout << ToJsonText(InfoReport(o.file, file), 2) << "\n";
}
} // namespace

void AddInfoCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand("info", "Print the geometry (RAS mm) and value range of a NIfTI file as JSON");
  auto o = std::make_shared<InfoOptions>();
  cmd->add_option("FILE", o->file, "NIfTI file (.nii or .nii.gz, 3D or 4D)")->required();
  cmd->callback([o] { RunInfo(*o); });
}

} // namespace neuroglow::cli
