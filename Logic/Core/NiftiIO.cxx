#include "NiftiIO.h"

#include "InputError.h"
#include "ItkNifti.h"
#include "NiftiHeader.h"
#include "StoredType.h"

#include <cmath>
#include <sstream>

namespace neuroglow
{
namespace
{
// LPS (ITK) <-> RAS (NIfTI world): negate the first two world axes.
const Eigen::Matrix3d LpsToRas = Eigen::Vector3d(-1, -1, 1).asDiagonal();

itkbridge::RawImage ToRaw(const Geometry& g, int components, int volumes, double trSeconds)
{
  itkbridge::RawImage raw;
  const Eigen::Matrix3d dirLps = LpsToRas * g.direction;
  const Eigen::Vector3d originLps = LpsToRas * Eigen::Vector3d(g.origin[0], g.origin[1], g.origin[2]);
  for (int a = 0; a < 3; ++a)
  {
    raw.size[a] = g.dims[a];
    raw.spacing[a] = g.spacing[a];
    raw.originLps[a] = originLps[a];
    for (int b = 0; b < 3; ++b)
    {
      raw.directionLps[3 * a + b] = dirLps(a, b);
    }
  }
  raw.size[3] = volumes;
  raw.spacing[3] = trSeconds;
  raw.components = components;
  raw.voxels.reserve(g.VoxelCount() * components * volumes);
  return raw;
}
} // namespace

NiftiFile ReadNifti(const std::string& path)
{
  const NiftiHeader header = ReadNiftiHeader(path); // refuses truncated and hostile files
  const itkbridge::RawImage raw = itkbridge::ReadNifti(path);
  NiftiFile file;
  file.storedType = header.TypeName();
  Geometry& g = file.series.geometry;
  Eigen::Matrix3d dirLps;
  for (int a = 0; a < 3; ++a)
  {
    g.dims[a] = raw.size[a];
    g.spacing[a] = raw.spacing[a];
    for (int b = 0; b < 3; ++b)
    {
      dirLps(a, b) = raw.directionLps[3 * a + b];
    }
  }
  g.direction = LpsToRas * dirLps;
  const Eigen::Vector3d origin = LpsToRas * Eigen::Vector3d(raw.originLps[0], raw.originLps[1], raw.originLps[2]);
  g.origin = { origin[0], origin[1], origin[2] };
  if (g.VoxelCount() == 0 || raw.size[3] < 1)
  {
    throw InputError(path + ": NIfTI header describes an empty image");
  }

  if (raw.size[3] > 1)
  {
    double tr = header.pixdim[4];
    if (header.timeUnits == 16)
    {
      tr *= 1e-3; // ms
    }
    else if (header.timeUnits == 24)
    {
      tr *= 1e-6; // us
    }
    if (tr >= 100.0)
    {
      // A known converter quirk: pixdim[4] written in ms while xyzt_units say seconds.
      std::ostringstream note;
      note << path << ": pixdim[4] = " << tr << " s is implausible for a TR; read as " << tr << " ms";
      file.notes.push_back(note.str());
      tr /= 1000.0;
    }
    if (!(tr > 0.0))
    {
      file.notes.push_back(path + ": 4D file without a TR (pixdim[4] = 0)");
    }
    // pixdim is float32: round to microseconds so 1.35 reads as 1.35, not 1.3500000238.
    file.series.trSeconds = tr > 0.0 ? std::round(tr * 1e6) / 1e6 : 0.0;
  }

  const std::size_t perVolume = g.VoxelCount() * static_cast<std::size_t>(raw.components);
  file.series.volumes.reserve(static_cast<std::size_t>(raw.size[3]));
  for (int t = 0; t < raw.size[3]; ++t)
  {
    Volume v(g, raw.components);
    std::copy(raw.voxels.begin() + perVolume * t, raw.voxels.begin() + perVolume * (t + 1), v.Data().begin());
    file.series.volumes.push_back(std::move(v));
  }
  return file;
}

Volume ReadNiftiVolume(const std::string& path)
{
  NiftiFile file = ReadNifti(path);
  if (file.series.volumes.size() != 1)
  {
    throw InputError(path + ": is 4D with " + std::to_string(file.series.volumes.size()) +
      " volumes; a single 3D volume is needed here");
  }
  return std::move(file.series.volumes.front());
}

void WriteNifti(const std::string& path, const Volume& volume)
{
  itkbridge::RawImage raw = ToRaw(volume.GetGeometry(), volume.GetComponents(), 1, 0.0);
  raw.voxels = volume.Data();
  itkbridge::WriteNifti(path, raw);
}

void WriteNifti(const std::string& path, const Volume& volume, const std::string& storedType)
{
  if (!IsStorableType(storedType))
  {
    throw InputError(path + ": cannot write voxels as '" + storedType + "' (float32, uint8, int16 or uint16)");
  }
  if (storedType != "float32" && volume.GetComponents() != 1)
  {
    throw InputError(path + ": only scalar volumes can be written as " + storedType);
  }
  if (!FitsStoredType(volume, storedType))
  {
    throw InputError(path + ": voxel values do not fit " + storedType);
  }
  itkbridge::RawImage raw = ToRaw(volume.GetGeometry(), volume.GetComponents(), 1, 0.0);
  raw.voxels = volume.Data();
  raw.storedType = storedType;
  itkbridge::WriteNifti(path, raw);
}

void WriteNifti(const std::string& path, const VolumeSeries& series)
{
  if (series.volumes.empty())
  {
    throw InputError(path + ": refusing to write a series with no volumes");
  }
  const int components = series.volumes.front().GetComponents();
  itkbridge::RawImage raw =
    ToRaw(series.geometry, components, static_cast<int>(series.volumes.size()), series.trSeconds);
  for (std::size_t t = 0; t < series.volumes.size(); ++t)
  {
    const Volume& v = series.volumes[t];
    if (!v.GetGeometry().SameGrid(series.geometry) || v.GetComponents() != components)
    {
      throw InputError(path + ": volume " + std::to_string(t) + " is not on the series grid");
    }
    raw.voxels.insert(raw.voxels.end(), v.Data().begin(), v.Data().end());
  }
  itkbridge::WriteNifti(path, raw);
}

} // namespace neuroglow
