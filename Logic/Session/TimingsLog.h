#pragma once
// OUT/timings.jsonl: one JSON line per volume, completed as the volume's map is lit and shown.
// Processing ends on the session's worker, the lighting of the map on the lighting worker and
// its display in a view's render, each on its own thread and time, so a mapped volume's line
// waits for them and is written once it can no longer change:
//  - at once for a volume without a map;
//  - when a view has shown the map: displayed_s (its textures uploaded and the view asked to
//    draw them) and frame_done_s (that frame finished);
//  - when a later map was lit or shown first ("superseded": the view never drew this one);
//  - headless, with no view taking part, when its lighting is complete: displayed_s is then
//    the moment a view would have had all it uploads;
//  - at the latest HoldSeconds after it was lit ("displayed": false), and at Close().
// Lines go out in processing order. Times are seconds from the session's start.

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>

namespace neuroglow
{

class TimingsLog
{
public:
  using Clock = std::chrono::steady_clock;
  /// A mapped volume's line waits at most this long for a view to show it (s): a software
  /// OpenGL frame of the whole brain takes up to 7 s here, and a map may wait for the frame in
  /// progress and the pause after it before its own frame starts and ends.
  static constexpr double HoldSeconds = 20.0;

  /// Appends to `file` (owned by the caller, open while this lives).
  TimingsLog(std::FILE* file, Clock::time_point started);
  TimingsLog(const TimingsLog&) = delete;
  TimingsLog& operator=(const TimingsLog&) = delete;

  /// Volume `index`'s map is about to go to the lighting (call before handing it over: the
  /// lighting may be done before Processed() is called).
  void Expect(long index);
  /// A volume is processed: its line so far (what the lighting and the views add is merged
  /// into it) and the arrival time the latency counts from. `mapped`: Expect() was called.
  /// Returns arrival -> displayed in ms when the map counts as displayed already (headless, lit).
  std::optional<double> Processed(long index, nlohmann::json line, Clock::time_point arrival, bool mapped);
  /// A view takes part: mapped lines wait for it to show them.
  void ViewTakesPart();
  /// Map `mapId`'s lighting is published (`glowMs`: its cE + AE time). Returns arrival ->
  /// lit in ms when headless (the map counts as displayed then).
  std::optional<double> Lit(long mapId, Clock::time_point when, double glowMs);
  /// A view has shown map `mapId`; returns arrival -> displayed in ms for its first showing.
  std::optional<double> Displayed(long mapId, Clock::time_point uploaded, Clock::time_point frameDone);
  /// Writes what can be written (lines held too long go out undisplayed).
  void Flush();
  /// Writes everything, complete or not.
  void Close();

private:
  struct Entry
  {
    long index = 0;
    nlohmann::json line = nlohmann::json::object();
    Clock::time_point arrival;
    bool processed = false; // Processed() has given the line
    bool mapped = false, lit = false, done = false;
    Clock::time_point litAt;
  };
  double Seconds(Clock::time_point t) const;
  Entry* Find(long index);
  void Supersede(long before, const char* why);
  void WriteReady(bool all);

  std::FILE* File;
  Clock::time_point Started;
  std::mutex Mutex;
  std::deque<Entry> Entries;
  bool Viewed = false;
};

} // namespace neuroglow
