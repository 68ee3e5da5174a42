#include "DicomDirectory.h"

#include "DicomStructure.h"
#include "DicomTags.h"
#include "DicomValues.h"
#include "InputError.h"

#include <gdcmDataSet.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace neuroglow
{
namespace
{
namespace fs = std::filesystem;

std::string Upper(std::string text)
{
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::toupper(c)); });
  return text;
}

// `IMAGES\IM0001` below `root`. File IDs are ISO 9660 names, upper case; a copy of the medium
// on a case-sensitive file system may have them in lower case, so a component not found as
// written is looked for in any case.
fs::path ResolveFileId(const fs::path& root, const std::string& fileId)
{
  fs::path path = root;
  std::stringstream in(fileId);
  std::string component;
  while (std::getline(in, component, '\\'))
  {
    component = TrimPadding(component);
    fs::path next = path / component;
    std::error_code ec;
    if (!fs::exists(next, ec))
    {
      for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec))
      {
        if (Upper(it->path().filename().string()) == Upper(component))
        {
          next = it->path();
          break;
        }
      }
    }
    path = next;
  }
  return path;
}

gdcm::DataSet ReadDirectoryDataSet(const std::string& dicomdir)
{
  std::ifstream in(dicomdir, std::ios::binary);
  if (!in)
  {
    throw InputError(dicomdir + ": no such file or not readable");
  }
  const std::vector<char> bytes{ std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>() };
  CheckDicomStructure(bytes, dicomdir);
  std::istringstream stream(std::string(bytes.data(), bytes.size()));
  gdcm::Reader reader;
  reader.SetStream(stream);
  if (!reader.Read())
  {
    throw InputError(dicomdir + ": GDCM cannot read this DICOMDIR");
  }
  return reader.GetFile().GetDataSet();
}
} // namespace

bool IsDicomDirectoryName(const std::string& path)
{
  return Upper(fs::path(path).filename().string()) == "DICOMDIR";
}

std::vector<std::string> DicomDirectoryImageFiles(const std::string& dicomdir)
{
  const gdcm::DataSet ds = ReadDirectoryDataSet(dicomdir);
  const gdcm::DataElement* records = FindElement(ds, Tags::DirectoryRecordSequence);
  const auto sq = records ? records->GetValueAsSQ() : nullptr;
  if (!sq)
  {
    throw InputError(dicomdir + ": not a DICOMDIR (no directory records)");
  }
  const fs::path root = fs::path(dicomdir).parent_path();
  std::vector<std::string> files, missing;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= sq->GetNumberOfItems(); ++i)
  {
    const gdcm::DataSet& record = sq->GetItem(i).GetNestedDataSet();
    const std::string fileId = TextValue(record, Tags::ReferencedFileID);
    if (TextValue(record, Tags::DirectoryRecordType) != "IMAGE" || fileId.empty())
    {
      continue;
    }
    const fs::path file = ResolveFileId(root, fileId);
    std::error_code ec;
    (fs::is_regular_file(file, ec) ? files : missing).push_back(file.string());
  }
  if (!missing.empty())
  {
    throw InputError(dicomdir + ": " + std::to_string(missing.size()) + " of the " +
      std::to_string(missing.size() + files.size()) +
      " image files it lists are missing (the first: " + missing.front() + "); copy the whole medium or export");
  }
  if (files.empty())
  {
    throw InputError(dicomdir + ": this DICOMDIR lists no image files");
  }
  return files;
}

} // namespace neuroglow
