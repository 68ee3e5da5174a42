#include "TimingsLog.h"

#include "JsonText.h"

namespace neuroglow
{

TimingsLog::TimingsLog(std::FILE* file, Clock::time_point started)
  : File(file)
  , Started(started)
{
}

double TimingsLog::Seconds(Clock::time_point t) const
{
  return std::chrono::duration<double>(t - this->Started).count();
}

TimingsLog::Entry* TimingsLog::Find(long index)
{
  for (Entry& e : this->Entries)
  {
    if (e.mapped && e.index == index)
    {
      return &e;
    }
  }
  return nullptr;
}

void TimingsLog::Expect(long index)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  Entry e;
  e.index = index;
  e.mapped = true;
  this->Entries.push_back(std::move(e));
}

std::optional<double> TimingsLog::Processed(long index, nlohmann::json line, Clock::time_point arrival, bool mapped)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  Entry* e = mapped ? this->Find(index) : nullptr;
  if (!e)
  {
    this->Entries.emplace_back();
    e = &this->Entries.back();
    e->index = index;
    e->mapped = mapped;
  }
  line.merge_patch(e->line); // what the lighting or a view said already
  e->line = std::move(line);
  e->arrival = arrival;
  e->processed = true;
  e->done = e->done || !mapped;
  std::optional<double> latency;
  if (e->mapped && e->lit && !this->Viewed && !e->line.contains("displayed_s"))
  {
    e->line["displayed_s"] = e->line["lit_s"];
    e->done = true;
    latency = std::chrono::duration<double, std::milli>(e->litAt - arrival).count();
  }
  this->WriteReady(false);
  return latency;
}

void TimingsLog::ViewTakesPart()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->Viewed = true;
}

void TimingsLog::Supersede(long before, const char* why)
{
  // Maps before `before` still waiting will never be lit or shown: the view moved on.
  for (Entry& e : this->Entries)
  {
    if (e.mapped && !e.done && e.index < before)
    {
      e.line["superseded"] = why;
      e.done = true;
    }
  }
}

std::optional<double> TimingsLog::Lit(long mapId, Clock::time_point when, double glowMs)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  std::optional<double> latency;
  for (Entry& e : this->Entries)
  {
    if (e.mapped && !e.lit && e.index < mapId)
    {
      e.line["superseded"] = "a newer map was lit first";
      e.done = true;
    }
  }
  if (Entry* e = this->Find(mapId); e && !e->lit)
  {
    e->lit = true;
    e->litAt = when;
    e->line["lit_s"] = this->Seconds(when);
    e->line["ms"]["illumination"] = glowMs;
    if (!this->Viewed && e->processed)
    {
      e->line["displayed_s"] = this->Seconds(when);
      e->done = true;
      latency = std::chrono::duration<double, std::milli>(when - e->arrival).count();
    }
  }
  this->WriteReady(false);
  return latency;
}

std::optional<double> TimingsLog::Displayed(long mapId, Clock::time_point uploaded, Clock::time_point frameDone)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->Viewed = true;
  std::optional<double> latency;
  Entry* e = this->Find(mapId);
  if (e && !e->line.contains("displayed_s"))
  {
    e->line["displayed_s"] = this->Seconds(uploaded);
    e->line["frame_done_s"] = this->Seconds(frameDone);
    e->done = true;
    if (e->processed)
    {
      latency = std::chrono::duration<double, std::milli>(uploaded - e->arrival).count();
    }
    this->Supersede(mapId, "a newer map was shown first");
  }
  this->WriteReady(false);
  return latency;
}

void TimingsLog::Flush()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->WriteReady(false);
}

void TimingsLog::Close()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->WriteReady(true);
}

void TimingsLog::WriteReady(bool all)
{
  const Clock::time_point now = Clock::now();
  bool wrote = false;
  while (!this->Entries.empty())
  {
    Entry& e = this->Entries.front();
    const bool held = e.lit && std::chrono::duration<double>(now - e.litAt).count() > HoldSeconds;
    if (!all && (!e.processed || (!e.done && !held)))
    {
      break;
    }
    if (!e.done)
    {
      e.line["displayed"] = false; // no view showed it in time (or the session stopped first)
    }
    const std::string text = ToJsonText(e.line) + "\n";
    std::fputs(text.c_str(), this->File);
    this->Entries.pop_front();
    wrote = true;
  }
  if (wrote)
  {
    std::fflush(this->File);
  }
}

} // namespace neuroglow
