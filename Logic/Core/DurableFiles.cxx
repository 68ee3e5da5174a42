#include "DurableFiles.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace neuroglow
{

bool SyncPath(const std::string& path, bool folder)
{
  const int fd = open(path.c_str(), folder ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0)
  {
    return false;
  }
  const bool ok = fsync(fd) == 0;
  close(fd);
  return ok;
}

void WriteTextFileAtomically(const std::string& path, const std::string& text)
{
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out)
    {
      throw std::runtime_error(temporary + ": cannot be written");
    }
  }
  if (!SyncPath(temporary, false))
  {
    throw std::runtime_error(temporary + ": fsync failed (" + std::strerror(errno) + ")");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error)
  {
    throw std::runtime_error(path + ": rename failed (" + error.message() + ")");
  }
  SyncPath(std::filesystem::path(path).parent_path().string(), true);
}

} // namespace neuroglow
