#include "StudyManifest.h"

#include "InputError.h"
#include "JsonText.h"
#include "StudyFiles.h"

#include <cstdint>
#include <filesystem>
#include <sstream>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
constexpr const char* ManifestName = "study.json";

nlohmann::json PairJson(const StudyManifest& m, const StudyPair& p)
{
  nlohmann::json images = nlohmann::json::object();
  for (std::size_t c = 0; c < m.conditions.size() && c < p.images.size(); ++c)
  {
    images[m.conditions[c].name] = { p.images[c].first, p.images[c].second };
  }
  const auto& c = p.centreVoxels;
  return { { "id", p.id }, { "set", p.set }, { "truth", PairTruthName(p.truth) },
    { "shift_voxels", { p.shiftVoxels[0], p.shiftVoxels[1], p.shiftVoxels[2] } },
    { "centre_voxels", { { c[0][0], c[0][1], c[0][2] }, { c[1][0], c[1][1], c[1][2] } } }, { "side_view", p.sideView },
    { "images", images } };
}

std::string StimuliTsv(const StudyManifest& m)
{
  std::ostringstream out;
  out << "id\tset\ttruth\tshift_x\tshift_y\tshift_z";
  for (const StudyCondition& c : m.conditions)
  {
    out << "\t" << c.name << "_first\t" << c.name << "_second";
  }
  out << "\n";
  for (const StudyPair& p : m.pairs)
  {
    out << p.id << "\t" << p.set << "\t" << PairTruthName(p.truth) << "\t" << p.shiftVoxels[0] << "\t"
        << p.shiftVoxels[1] << "\t" << p.shiftVoxels[2];
    for (const auto& image : p.images)
    {
      out << "\t" << image.first << "\t" << image.second;
    }
    out << "\n";
  }
  return out.str();
}

PairTruth TruthNamed(const std::string& name, const std::string& where)
{
  if (name == "same")
  {
    return PairTruth::Same;
  }
  if (name == "different")
  {
    return PairTruth::Different;
  }
  throw InputError(where + ": truth '" + name + "' is neither 'same' nor 'different'");
}

StudyPair PairFrom(const nlohmann::json& j, const StudyManifest& m, const std::string& path)
{
  StudyPair p;
  p.id = j.at("id").get<std::string>();
  p.set = j.at("set").get<std::string>();
  p.truth = TruthNamed(j.at("truth").get<std::string>(), path + ": pair " + p.id);
  for (int a = 0; a < 3; ++a)
  {
    p.shiftVoxels[a] = j.at("shift_voxels").at(a).get<double>();
    for (int n = 0; n < 2 && j.contains("centre_voxels"); ++n)
    {
      p.centreVoxels[n][a] = j["centre_voxels"].at(n).at(a).get<double>();
    }
  }
  p.sideView = j.value("side_view", std::string());
  const nlohmann::json& images = j.at("images");
  for (const StudyCondition& c : m.conditions)
  {
    if (!images.contains(c.name))
    {
      throw InputError(path + ": pair " + p.id + " has no images for condition '" + c.name + "'");
    }
    p.images.emplace_back(images[c.name].at(0).get<std::string>(), images[c.name].at(1).get<std::string>());
  }
  return p;
}

void CheckImagesExist(const StudyManifest& m, const std::string& folder, const std::string& path)
{
  for (const StudyPair& p : m.pairs)
  {
    for (const auto& image : p.images)
    {
      for (const std::string* name : { &image.first, &image.second })
      {
        if (!fs::is_regular_file(fs::path(folder) / *name))
        {
          throw InputError(path + ": pair " + p.id + "'s image " + *name + " does not exist");
        }
      }
    }
  }
}

StudyManifest ManifestFrom(const nlohmann::json& j, const std::string& path)
{
  StudyManifest m;
  m.version = j.at("version").get<int>();
  m.screenWidth = j.at("screen").at("width").get<int>();
  m.screenHeight = j.at("screen").at("height").get<int>();
  m.presentationS = j.at("presentation_s").get<double>();
  m.seed = j.at("seed").get<unsigned>();
  for (const auto& c : j.at("conditions"))
  {
    m.conditions.push_back({ c.at("name").get<std::string>(), c.value("description", std::string()) });
  }
  for (const auto& p : j.at("pairs"))
  {
    m.pairs.push_back(PairFrom(p, m, path));
  }
  if (j.contains("made") && j["made"].is_object())
  {
    for (const auto& [key, value] : j["made"].items())
    {
      m.made.emplace_back(key, value.is_string() ? value.get<std::string>() : ToJsonText(value));
    }
  }
  return m;
}

// The same generator on every machine (std::shuffle's and the distributions' draws are not
// specified by the standard): a 64-bit FNV-1a of the participant, mixed with the seed, then
// splitmix64.
struct OrderGenerator
{
  std::uint64_t state;
  OrderGenerator(unsigned seed, const std::string& participant)
  {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : participant)
    {
      h = (h ^ c) * 1099511628211ull;
    }
    state = h ^ (static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ull);
  }
  std::uint64_t Next()
  {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) (the modulo bias is below 2^-40 for any study's size).
  int Below(int n) { return static_cast<int>(Next() % static_cast<std::uint64_t>(n)); }
};
} // namespace

int StudyManifest::ConditionIndex(const std::string& name) const
{
  for (std::size_t c = 0; c < this->conditions.size(); ++c)
  {
    if (this->conditions[c].name == name)
    {
      return static_cast<int>(c);
    }
  }
  return -1;
}

const char* PairTruthName(PairTruth truth)
{
  return truth == PairTruth::Same ? "same" : "different";
}

StudyManifest ReadStudyManifest(const std::string& studyFolder)
{
  StudyManifest m = ReadStudyManifestTruth(studyFolder);
  CheckImagesExist(m, studyFolder, (fs::path(studyFolder) / ManifestName).string());
  return m;
}

StudyManifest ReadStudyManifestTruth(const std::string& studyFolder)
{
  const std::string path = (fs::path(studyFolder) / ManifestName).string();
  if (!fs::is_regular_file(path))
  {
    throw InputError(path + ": no study manifest (make the study first: neuroglow study make)");
  }
  StudyManifest m;
  try
  {
    m = ManifestFrom(nlohmann::json::parse(ReadTextFile(path)), path);
  }
  catch (const nlohmann::json::exception& e)
  {
    throw InputError(path + ": not a study manifest (" + e.what() + ")");
  }
  if (m.conditions.empty() || m.pairs.empty())
  {
    throw InputError(path + ": the manifest lists no conditions or no pairs");
  }
  return m;
}

void WriteStudyManifest(const std::string& studyFolder, const StudyManifest& m)
{
  nlohmann::json j = { { "version", m.version },
    { "screen", { { "width", m.screenWidth }, { "height", m.screenHeight } } }, { "presentation_s", m.presentationS },
    { "seed", m.seed } };
  j["conditions"] = nlohmann::json::array();
  for (const StudyCondition& c : m.conditions)
  {
    j["conditions"].push_back({ { "name", c.name }, { "description", c.description } });
  }
  j["pairs"] = nlohmann::json::array();
  for (const StudyPair& p : m.pairs)
  {
    j["pairs"].push_back(PairJson(m, p));
  }
  j["made"] = nlohmann::json::object();
  for (const auto& [key, value] : m.made)
  {
    j["made"][key] = value;
  }
  fs::create_directories(studyFolder);
  WriteTextFileAtomically((fs::path(studyFolder) / ManifestName).string(), ToJsonText(j, 2) + "\n");
  WriteTextFileAtomically((fs::path(studyFolder) / "stimuli.tsv").string(), StimuliTsv(m));
}

std::vector<StudyTrial> PresentationOrder(
  const StudyManifest& manifest, const std::string& participant, const std::vector<int>& conditionOrder)
{
  OrderGenerator generator(manifest.seed, participant);
  std::vector<StudyTrial> trials;
  for (std::size_t part = 0; part < conditionOrder.size(); ++part)
  {
    const int condition = conditionOrder[part];
    if (condition < 0 || condition >= static_cast<int>(manifest.conditions.size()))
    {
      throw InputError("study: condition " + std::to_string(condition) + " is not in the manifest");
    }
    std::vector<int> pairs(manifest.pairs.size());
    for (std::size_t n = 0; n < pairs.size(); ++n)
    {
      pairs[n] = static_cast<int>(n);
    }
    for (int n = static_cast<int>(pairs.size()) - 1; n > 0; --n) // Fisher-Yates
    {
      std::swap(pairs[static_cast<std::size_t>(n)], pairs[static_cast<std::size_t>(generator.Below(n + 1))]);
    }
    for (int pair : pairs)
    {
      trials.push_back({ static_cast<int>(part), condition, pair });
    }
  }
  return trials;
}

} // namespace neuroglow
