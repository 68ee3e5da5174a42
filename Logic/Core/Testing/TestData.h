#pragma once
// Where tests find real data (the cache Testing/Data/fetch-data.sh fills) and scratch space.
// A missing data file fails the test with the command that fetches it; it never skips.

#include "InputError.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace neuroglow::testing
{

inline std::string DataFile(const std::string& name)
{
  const char* overridden = std::getenv("NEUROGLOW_DATA");
  const std::filesystem::path dir = overridden ? overridden : NEUROGLOW_DATA_DIR;
  return (dir / name).string();
}

/// The message of the InputError that `f` throws ("" when it throws none).
template <typename F>
std::string InputErrorOf(F&& f)
{
  try
  {
    f();
  }
  catch (const InputError& e)
  {
    return e.what();
  }
  return "";
}

/// Asserts (fatally) that a real data file is present.
#define NEUROGLOW_REQUIRE_DATA(path)                                                                                   \
  ASSERT_TRUE(std::filesystem::exists(path))                                                                           \
    << path << " is missing: run Testing/Data/fetch-data.sh (it fills the data cache)"

/// A fresh, empty scratch folder per test, removed when the object goes.
class ScratchDir
{
public:
  ScratchDir()
  {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    this->Path = std::filesystem::temp_directory_path() /
      ("neuroglow-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(this->Path);
    std::filesystem::create_directories(this->Path);
  }
  ~ScratchDir() { std::filesystem::remove_all(this->Path); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string File(const std::string& name) const { return (this->Path / name).string(); }
  const std::filesystem::path& Get() const { return this->Path; }

private:
  std::filesystem::path Path;
};

} // namespace neuroglow::testing
