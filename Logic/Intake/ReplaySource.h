#pragma once
// `replay:PATH`: plays back a 4D NIfTI, a folder of 3D NIfTI files (ordered by the number in
// their names), or a recorded session folder (its session.jsonl: same indices, same voxels
// bit for bit, each checked against its recorded SHA-256), paced at the TR. Options:
// speed=N (N times faster; 0 = as fast as possible), tr=S (seconds, when the files have no
// TR). Volumes that cannot be read are reported and skipped; the replay goes on.

#include "Source.h"

#include <atomic>
#include <vector>

namespace neuroglow
{

class ReplaySource final : public ThreadedSource
{
public:
  /// Throws InputError on unknown options or a path that is none of the three kinds.
  explicit ReplaySource(const SourceUri& uri);
  ~ReplaySource() override;

  bool Finished() const override { return this->Done; }
  std::string Describe() const override { return this->Uri; }

private:
  struct Item
  {
    long index = 0;
    long runFirstIndex = 0; // a recording's numbering (DICOM's from 1)
    std::string file;       // empty: taken from the 4D series
    std::string sha256;     // recorded digest to check, if any
    std::string series;
    double trSeconds = 0.0;
    long missingBefore = 0;
    bool late = false;
  };
  void Run(VolumeSink& sink) override;

  std::string Uri, Path;
  double Speed = 1.0, Tr = 0.0;
  std::vector<Item> Items;
  std::vector<std::string> Notes;
  VolumeSeries Series; // a 4D file, read when opened
  std::string SeriesType;
  std::atomic<bool> Done{ false };
};

} // namespace neuroglow
