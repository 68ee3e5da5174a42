// neuroglow info FILE: the geometry and value range of a NIfTI file as JSON (RAS mm).
#include "Commands.h"

#include "JsonText.h"
#include "NiftiIO.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

namespace neuroglow::cli
{

void AddInfoCommand(CLI::App& app)
{
  auto* cmd = app.add_subcommand("info", "Print the geometry (RAS mm) and value range of a NIfTI file as JSON");
  auto path = std::make_shared<std::string>();
  cmd->add_option("FILE", *path, "NIfTI file (.nii or .nii.gz, 3D or 4D)")->required();
  cmd->callback([path]() {
    const NiftiFile file = ReadNifti(*path);
    for (const auto& note : file.notes)
    {
      std::cerr << "neuroglow: note: " << note << "\n";
    }
    const Geometry& g = file.series.geometry;
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const Volume& v : file.series.volumes)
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
    nlohmann::json out;
    out["file"] = *path;
    out["dims"] = g.dims;
    out["spacing"] = g.spacing;
    out["origin"] = g.origin;
    nlohmann::json direction = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
    {
      direction.push_back({ g.direction(r, 0), g.direction(r, 1), g.direction(r, 2) });
    }
    out["direction"] = direction;
    out["world_bounds"] = g.WorldBounds();
    out["volumes"] = file.series.volumes.size();
    out["components"] = file.series.volumes.front().GetComponents();
    out["tr_s"] = file.series.trSeconds > 0 ? nlohmann::json(file.series.trSeconds) : nlohmann::json();
    out["datatype"] = file.storedType;
    out["min"] = std::isfinite(lo) ? nlohmann::json(lo) : nlohmann::json();
    out["max"] = std::isfinite(hi) ? nlohmann::json(hi) : nlohmann::json();
    std::cout << ToJsonText(out, 2) << "\n";
  });
}

} // namespace neuroglow::cli
