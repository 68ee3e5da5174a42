#include "AtlasLookup.h"

#include "InputError.h"
#include "NiftiIO.h"
#include "TransformFiles.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace neuroglow
{
namespace
{
// FOLDER/aal.nii.txt as MRIcron ships it: "number name code" per line. (ReadLabelNames reads
// the same file for matching and lower-cases the names; the report shows them as written.)
std::map<int, std::string> NamesBesideAtlas(const std::string& folder)
{
  std::map<int, std::string> names;
  std::ifstream in(std::filesystem::path(folder) / "aal.nii.txt");
  for (std::string line; std::getline(in, line);)
  {
    std::istringstream row(line);
    int number = 0;
    std::string name;
    if (row >> number >> name)
    {
      names[number] = name;
    }
  }
  return names;
}
} // namespace

std::optional<AtlasLookup> AtlasLookup::Open(const std::string& folder, std::string& whyNot)
{
  const std::string path = (std::filesystem::path(folder) / "aal.nii.gz").string();
  if (!std::filesystem::exists(path))
  {
    whyNot = "no AAL atlas in " + folder + " (aal.nii.gz; Debian's mricron-data, or --atlas DIR)";
    return std::nullopt;
  }
  try
  {
    AtlasLookup atlas;
    atlas.Labels = ReadNiftiVolume(path);
    atlas.Names = NamesBesideAtlas(folder);
    if (atlas.Names.empty())
    {
      whyNot = "the AAL atlas in " + folder + " has no names (aal.nii.txt)";
      return std::nullopt;
    }
    return atlas;
  }
  catch (const InputError& e)
  {
    whyNot = e.what();
    return std::nullopt;
  }
}

std::string AtlasLookup::LabelAt(const Eigen::Vector3d& templateMm) const
{
  const Eigen::Vector3d ijk = (this->Labels.GetGeometry().WorldToIndex() * templateMm.homogeneous()).head<3>();
  const int label = static_cast<int>(std::lround(this->Labels.NearestIndex(ijk)));
  const auto named = this->Names.find(label);
  if (label == 0 || named == this->Names.end())
  {
    return "outside the atlas's regions";
  }
  return named->second;
}

std::optional<Eigen::Matrix4d> T1ToTemplate(
  const std::string& sessionFolder, const Geometry& t1Grid, const std::string& atlasFolder, std::string& whyNot)
{
  const std::string registration = (std::filesystem::path(sessionFolder) / "t1_to_template.txt").string();
  try
  {
    if (std::filesystem::exists(registration))
    {
      return ReadMatrixFile(registration);
    }
    const std::string colin = (std::filesystem::path(atlasFolder) / "ch2.nii.gz").string();
    if (std::filesystem::exists(colin) && ReadNiftiVolume(colin).GetGeometry().SameGrid(t1Grid, 1e-3))
    {
      return Eigen::Matrix4d::Identity(); // the T1 is Colin27 itself
    }
  }
  catch (const InputError& e)
  {
    whyNot = e.what();
    return std::nullopt;
  }
  whyNot = "the T1 is not registered to the Colin27 template (no t1_to_template.txt) and is not Colin27 itself";
  return std::nullopt;
}

} // namespace neuroglow
