#include "DicomManifest.h"

#include "InputError.h"
#include "JsonText.h"

#include <openssl/evp.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace neuroglow
{

std::string FileSha256(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw std::runtime_error(path + ": cannot be read");
  }
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr);
  std::vector<char> buffer(1 << 16);
  while (in)
  {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    EVP_DigestUpdate(context.get(), buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(context.get(), digest, &length);
  std::string hex;
  char two[3];
  for (unsigned int b = 0; b < length; ++b)
  {
    std::snprintf(two, sizeof(two), "%02x", digest[b]);
    hex += two;
  }
  return hex;
}

void WriteJsonFileAtomically(const std::string& path, const nlohmann::json& value)
{
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << ToJsonText(value, 2) << "\n";
    out.flush();
    if (!out)
    {
      throw std::runtime_error(temporary + ": cannot be written");
    }
  }
  std::filesystem::rename(temporary, path);
}

void WriteManifest(const std::string& exportFolder, const DicomManifest& manifest)
{
  nlohmann::json text = manifest.about;
  text["files"] = nlohmann::json::array();
  for (const ManifestFile& f : manifest.files)
  {
    text["files"].push_back({ { "file", f.file }, { "series_instance_uid", f.seriesInstanceUid },
      { "sop_class_uid", f.sopClassUid }, { "sop_instance_uid", f.sopInstanceUid }, { "sha256", f.sha256 } });
  }
  WriteJsonFileAtomically((std::filesystem::path(exportFolder) / ManifestName).string(), text);
}

DicomManifest ReadManifest(const std::string& exportFolder)
{
  const std::string path = (std::filesystem::path(exportFolder) / ManifestName).string();
  std::ifstream in(path);
  if (!in)
  {
    throw InputError("dicom: " + exportFolder + " has no " + ManifestName + " (not a NeuroGlow DICOM export)");
  }
  DicomManifest manifest;
  try
  {
    manifest.about = nlohmann::json::parse(in);
    for (const auto& f : manifest.about.at("files"))
    {
      manifest.files.push_back({ f.at("file").get<std::string>(), f.at("series_instance_uid").get<std::string>(),
        f.at("sop_class_uid").get<std::string>(), f.at("sop_instance_uid").get<std::string>(),
        f.at("sha256").get<std::string>() });
    }
  }
  catch (const nlohmann::json::exception& e)
  {
    throw InputError("dicom: " + path + " is not a NeuroGlow manifest (" + e.what() + ")");
  }
  manifest.about.erase("files");
  return manifest;
}

} // namespace neuroglow
