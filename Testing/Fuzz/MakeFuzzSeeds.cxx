// Writes the seeds that are not real files of their own: IGTL IMAGE messages of the first
// volume of a real fMRI run (float32 and the type it is stored in, through the product's encoder) and the
// session log and the volume files the product's recorder writes for them. Usage: MakeFuzzSeeds RUN.nii OUT_DIR
#include "IgtlImageCodec.h"
#include "NiftiIO.h"
#include "Recorder.h"

#include <filesystem>
#include <fstream>
#include <iostream>

#include <unistd.h>

namespace
{
class Discard final : public neuroglow::VolumeSink
{
public:
  void Deliver(neuroglow::AcquiredVolume) override {}
  void Report(neuroglow::LogLevel, const std::string&) override {}
};

void Write(const std::filesystem::path& path, const std::vector<unsigned char>& bytes)
{
  std::ofstream(path, std::ios::binary)
    .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
} // namespace

int main(int argc, char** argv)
{
  if (argc != 3)
  {
    std::cerr << "usage: MakeFuzzSeeds RUN.nii OUT_DIR\n";
    return 2;
  }
  namespace fs = std::filesystem;
  const neuroglow::NiftiFile run = neuroglow::ReadNifti(argv[1]);
  const fs::path out = argv[2];
  fs::create_directories(out / "igtl");
  fs::create_directories(out / "session");
  fs::create_directories(out / "nifti");
  const neuroglow::Volume& first = run.series.volumes.at(0);
  Write(out / "igtl" / "image_float32", neuroglow::EncodeIgtlImage(first, "float32", "fMRI"));
  if (run.storedType != "float32")
  {
    Write(out / "igtl" / ("image_" + run.storedType), neuroglow::EncodeIgtlImage(first, run.storedType, "fMRI"));
  }

  const fs::path recording = fs::temp_directory_path() / ("neuroglow-seed-recording-" + std::to_string(::getpid()));
  fs::remove_all(recording);
  {
    Discard discard;
    neuroglow::Recorder recorder(recording.string(), "replay:" + std::string(argv[1]), discard);
    for (std::size_t i = 0; i < 3 && i < run.series.volumes.size(); ++i)
    {
      neuroglow::AcquiredVolume v;
      v.volume = run.series.volumes[i];
      v.index = static_cast<long>(i + 1);
      v.trSeconds = run.series.trSeconds;
      v.series = "fMRI";
      v.origin = argv[1];
      v.storedType = run.storedType;
      v.arrival = std::chrono::steady_clock::now();
      recorder.Deliver(std::move(v));
    }
  }
  fs::copy_file(
    recording / neuroglow::SessionLogName, out / "session" / "session.jsonl", fs::copy_options::overwrite_existing);
  fs::copy_file(
    recording / "vol_000001.nii", out / "nifti" / "recorded_volume.nii", fs::copy_options::overwrite_existing);
  fs::remove_all(recording);
  return 0;
}
