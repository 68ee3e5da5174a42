#pragma once
// A fuzz input as a file, for the parsers that take a path (the product reads files, so the
// targets do too): one file per process in /dev/shm (memory, not the disk), rewritten for
// every input.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace neuroglow
{

inline std::string ScratchFolder()
{
  const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  const std::filesystem::path folder = base / ("neuroglow-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  return folder.string();
}

/// Writes the input to `name` in this process's scratch folder and returns the path.
inline std::string WriteScratchFile(const std::string& name, const std::uint8_t* data, std::size_t size)
{
  static const std::string folder = ScratchFolder();
  const std::string path = folder + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
    .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

} // namespace neuroglow
