#include "AtlasLabels.h"

#include "InputError.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace neuroglow
{
namespace
{
std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Trim(const std::string& s)
{
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

bool ParseInt(const std::string& s, int& value)
{
  if (s.empty())
  {
    return false;
  }
  std::size_t used = 0;
  try
  {
    value = std::stoi(s, &used);
  }
  catch (const std::exception&)
  {
    return false;
  }
  return used == s.size();
}
} // namespace

std::vector<int> LabelsPresent(const Volume& atlas)
{
  std::set<int> labels;
  for (float v : atlas.Data())
  {
    const long l = std::lround(v);
    if (l != 0 && std::isfinite(v))
    {
      labels.insert(static_cast<int>(l));
    }
  }
  return { labels.begin(), labels.end() };
}

std::map<std::string, int> ReadLabelNames(const std::string& atlasPath)
{
  std::vector<std::string> candidates;
  std::string stem = atlasPath;
  if (stem.size() > 3 && stem.compare(stem.size() - 3, 3, ".gz") == 0)
  {
    stem.resize(stem.size() - 3);
  }
  candidates.push_back(stem + ".txt"); // aal.nii.txt (MRIcron)
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".nii") == 0)
  {
    candidates.push_back(stem.substr(0, stem.size() - 4) + ".txt"); // aal.txt
  }
  std::map<std::string, int> names;
  for (const auto& path : candidates)
  {
    std::ifstream in(path);
    if (!in)
    {
      continue;
    }
    std::string line;
    while (std::getline(in, line))
    {
      std::istringstream row(line);
      int number;
      std::string name;
      if (row >> number >> name)
      {
        names[Lower(name)] = number;
      }
    }
    break;
  }
  return names;
}

std::vector<int> ResolveLabels(const std::string& spec, const std::string& atlasPath, const std::vector<int>& present)
{
  std::vector<int> labels;
  std::map<std::string, int> names; // read only when a name is used
  bool namesRead = false;
  std::istringstream in(spec);
  std::string item;
  while (std::getline(in, item, ','))
  {
    item = Trim(item);
    if (item.empty())
    {
      continue;
    }
    int number;
    if (!ParseInt(item, number))
    {
      if (!namesRead)
      {
        names = ReadLabelNames(atlasPath);
        namesRead = true;
      }
      const auto found = names.find(Lower(item));
      if (found == names.end())
      {
        throw InputError("unknown label '" + item + "': not a number" +
          (names.empty() ? std::string(" and the atlas has no name sidecar (.txt)")
                         : " and not a name in the atlas sidecar of " + atlasPath));
      }
      number = found->second;
    }
    if (!std::binary_search(present.begin(), present.end(), number))
    {
      throw InputError("label " + std::to_string(number) + " ('" + item + "') does not occur in " + atlasPath);
    }
    labels.push_back(number);
  }
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  return labels;
}

Volume LabelMask(const Volume& atlas, const std::vector<int>& labels)
{
  Volume mask(atlas.GetGeometry(), 1);
  const auto& in = atlas.Data();
  auto& out = mask.Data();
  for (std::size_t i = 0; i < in.size(); ++i)
  {
    const int l = static_cast<int>(std::lround(in[i]));
    out[i] = (l != 0 && std::binary_search(labels.begin(), labels.end(), l)) ? 1.0f : 0.0f;
  }
  return mask;
}

} // namespace neuroglow
