#include "StudyFiles.h"

#include "InputError.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace neuroglow
{

std::string ReadTextFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw InputError(path + ": cannot be read (" + std::strerror(errno) + ")");
  }
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> SplitTabs(const std::string& line)
{
  std::string text = line;
  if (!text.empty() && text.back() == '\r')
  {
    text.pop_back();
  }
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true)
  {
    const std::size_t tab = text.find('\t', start);
    fields.push_back(text.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos)
    {
      return fields;
    }
    start = tab + 1;
  }
}

} // namespace neuroglow
