#include "DesignFiles.h"

#include "InputError.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace neuroglow
{
namespace
{
constexpr std::size_t MaxLineBytes = 1 << 16;

std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string Trim(const std::string& s)
{
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos)
  {
    return {};
  }
  return s.substr(begin, s.find_last_not_of(" \t\r\n") - begin + 1);
}

bool IsBaseline(const std::string& name)
{
  const std::string n = Lower(name);
  return n == "rest" || n == "baseline" || n == "fixation" || n == "null";
}

// Reads a design file line by line, with the file and line in every error.
class DesignReader
{
public:
  DesignReader(const std::string& path, const char* kind)
    : Path(path)
    , Kind(kind)
    , In(path, std::ios::binary)
  {
    if (!this->In)
    {
      throw InputError(this->Path + ": cannot open the " + this->Kind + " file");
    }
  }
  bool Next(std::string& line)
  {
    if (!std::getline(this->In, line))
    {
      return false;
    }
    ++this->Line;
    if (line.size() > MaxLineBytes || line.find('\0') != std::string::npos)
    {
      this->Fail(
        "not a text line (binary data or longer than 64 KiB): is this a " + std::string(this->Kind) + " file?");
    }
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    return true;
  }
  /// The next line that is not blank, trimmed; fails saying the file "ends before `what`".
  std::string NextNonEmpty(const char* what)
  {
    std::string line;
    while (this->Next(line))
    {
      if (!Trim(line).empty())
      {
        return Trim(line);
      }
    }
    this->Fail(std::string("ends before ") + what);
  }
  [[noreturn]] void Fail(const std::string& why) const
  {
    throw InputError(this->Path + ":" + std::to_string(this->Line) + ": " + why);
  }
  double Number(const std::string& text, const char* what) const
  {
    const std::string t = Trim(text);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
    {
      this->Fail(std::string(what) + " \"" + t + "\" is not a finite number");
    }
    return v;
  }
  int Condition(const std::string& name)
  {
    const auto at = std::find(this->Names.begin(), this->Names.end(), name);
    if (at != this->Names.end())
    {
      return static_cast<int>(at - this->Names.begin());
    }
    this->Names.push_back(name);
    return static_cast<int>(this->Names.size()) - 1;
  }
  void Add(const DesignEvent& e)
  {
    if (this->Events.size() >= MaxDesignEvents)
    {
      this->Fail("more than " + std::to_string(MaxDesignEvents) + " events");
    }
    this->Events.push_back(e);
  }
  TaskDesign Design()
  {
    if (this->Names.empty())
    {
      throw InputError(this->Path + ": no task condition (only baseline rows, or none)");
    }
    try
    {
      return TaskDesign::FromEvents(this->Names, this->Events);
    }
    catch (const InputError& e)
    {
      throw InputError(this->Path + ": " + e.what());
    }
  }

private:
  std::string Path;
  const char* Kind;
  std::ifstream In;
  long Line = 0;
  std::vector<std::string> Names;
  std::vector<DesignEvent> Events;
};

std::vector<std::string> SplitTabs(const std::string& line)
{
  std::vector<std::string> fields;
  std::stringstream s(line);
  std::string f;
  while (std::getline(s, f, '\t'))
  {
    fields.push_back(Trim(f));
  }
  return fields;
}
} // namespace

TaskDesign ReadEventsTsv(const std::string& path)
{
  DesignReader reader(path, "BIDS events.tsv");
  std::string line;
  if (!reader.Next(line))
  {
    reader.Fail("empty: an events.tsv starts with a header naming onset and duration");
  }
  const std::vector<std::string> header = SplitTabs(line);
  auto column = [&](const char* name) {
    const auto at = std::find(header.begin(), header.end(), name);
    return at == header.end() ? -1 : static_cast<int>(at - header.begin());
  };
  const int onset = column("onset"), duration = column("duration"), type = column("trial_type");
  if (onset < 0 || duration < 0)
  {
    reader.Fail("the header has no onset and duration columns (tab-separated): not a BIDS events.tsv");
  }
  while (reader.Next(line))
  {
    if (Trim(line).empty())
    {
      continue;
    }
    const std::vector<std::string> f = SplitTabs(line);
    if (static_cast<int>(f.size()) <= std::max({ onset, duration, type }))
    {
      reader.Fail("fewer columns than the header");
    }
    const std::string name = type >= 0 && !f[type].empty() && f[type] != "n/a" ? f[type] : "task";
    DesignEvent e;
    e.onsetS = reader.Number(f[onset], "onset");
    e.durationS = reader.Number(f[duration], "duration");
    if (e.durationS < 0.0)
    {
      reader.Fail("negative duration");
    }
    if (IsBaseline(name))
    {
      continue;
    }
    e.condition = reader.Condition(name);
    reader.Add(e);
  }
  return reader.Design();
}

namespace
{
// What a .prt header says before its conditions.
struct PrtHeader
{
  bool volumes = true;  // ResolutionOfTime Volumes (else msec)
  long conditions = -1; // NrOfConditions
};

// Reads key: value lines up to NrOfConditions, which ends the header.
PrtHeader ReadPrtHeader(DesignReader& reader)
{
  PrtHeader header;
  bool sawVersion = false;
  std::string line;
  while (header.conditions < 0 && reader.Next(line))
  {
    const auto colon = line.find(':');
    if (Trim(line).empty() || colon == std::string::npos)
    {
      continue;
    }
    const std::string key = Lower(Trim(line.substr(0, colon))), value = Lower(Trim(line.substr(colon + 1)));
    if (key == "fileversion")
    {
      sawVersion = true;
    }
    else if (key == "resolutionoftime")
    {
      if (value != "volumes" && value != "msec")
      {
        reader.Fail("ResolutionOfTime \"" + value + "\": expected Volumes or msec");
      }
      header.volumes = value == "volumes";
    }
    else if (key == "nrofconditions")
    {
      const double n = reader.Number(value, "NrOfConditions");
      if (n < 1 || n > 1000 || n != std::floor(n))
      {
        reader.Fail("NrOfConditions must be a whole number from 1 to 1000");
      }
      header.conditions = static_cast<long>(n);
    }
  }
  if (!sawVersion || header.conditions < 0)
  {
    reader.Fail("no FileVersion and NrOfConditions header: not a BrainVoyager .prt");
  }
  return header;
}

// One interval line, "start end", as an event in seconds: volumes are 1-based and inclusive
// (onset (start - 1) TR, duration (end - start + 1) TR), msec run from start to end.
DesignEvent ReadPrtInterval(DesignReader& reader, bool volumes, double trS, int condition)
{
  std::istringstream fields(reader.NextNonEmpty("all intervals are listed"));
  std::string a, b, extra;
  fields >> a >> b;
  if (b.empty() || (fields >> extra))
  {
    reader.Fail("an interval is two numbers, start and end");
  }
  const double start = reader.Number(a, "start"), end = reader.Number(b, "end");
  if (end < start || (volumes && start < 1.0))
  {
    reader.Fail(volumes ? "an interval needs 1 <= start <= end (volumes)" : "an interval needs start <= end (ms)");
  }
  return volumes ? DesignEvent{ (start - 1.0) * trS, (end - start + 1.0) * trS, condition }
                 : DesignEvent{ start / 1000.0, (end - start) / 1000.0, condition };
}

// One condition: its name (after the previous one's optional colour), its interval count and
// its intervals. A baseline condition's intervals are read and checked, not modelled.
void ReadPrtCondition(DesignReader& reader, bool volumes, double trS)
{
  std::string name = reader.NextNonEmpty("a condition's name");
  while (Lower(name).rfind("color:", 0) == 0) // the previous condition's optional colour
  {
    name = reader.NextNonEmpty("a condition's name");
  }
  const double count = reader.Number(reader.NextNonEmpty("a condition's interval count"), "interval count");
  if (count < 0 || count != std::floor(count) || count > static_cast<double>(MaxDesignEvents))
  {
    reader.Fail("the interval count must be a whole number from 0 to " + std::to_string(MaxDesignEvents));
  }
  const bool baseline = IsBaseline(name);
  const int condition = baseline ? -1 : reader.Condition(name);
  for (long i = 0; i < static_cast<long>(count); ++i)
  {
    const DesignEvent event = ReadPrtInterval(reader, volumes, trS, condition);
    if (!baseline)
    {
      reader.Add(event);
    }
  }
}
} // namespace

TaskDesign ReadPrt(const std::string& path, double trS)
{
  DesignReader reader(path, "BrainVoyager .prt");
  const PrtHeader header = ReadPrtHeader(reader);
  if (header.volumes && !(trS > 0.0))
  {
    reader.Fail("a .prt in Volumes needs the run's TR: give the TR (--tr), or use a .prt in msec");
  }
  for (long c = 0; c < header.conditions; ++c)
  {
    ReadPrtCondition(reader, header.volumes, trS);
  }
  return reader.Design();
}

TaskDesign ReadDesign(const std::string& path, double trS)
{
  const std::string lower = Lower(path);
  auto endsWith = [&](const std::string& tail) {
    return lower.size() >= tail.size() && lower.compare(lower.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (endsWith(".tsv"))
  {
    return ReadEventsTsv(path);
  }
  if (endsWith(".prt"))
  {
    return ReadPrt(path, trS);
  }
  throw InputError(path + ": a task design is a BIDS events .tsv or a BrainVoyager .prt");
}

} // namespace neuroglow
