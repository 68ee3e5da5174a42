#include "SeriesGuard.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace neuroglow
{
namespace
{
std::string Size(const Geometry& g)
{
  char text[128];
  std::snprintf(text, sizeof(text), "%dx%dx%d of %.3gx%.3gx%.3g mm", g.dims[0], g.dims[1], g.dims[2], g.spacing[0],
    g.spacing[1], g.spacing[2]);
  return text;
}
std::string Lower(std::string text)
{
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return text;
}

std::string Trim(const std::string& text)
{
  const auto first = text.find_first_not_of(" \t");
  const auto last = text.find_last_not_of(" \t");
  return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
}

bool HasValue(const std::vector<std::string>& values, std::initializer_list<const char*> wanted)
{
  return std::any_of(values.begin(), values.end(), [&](const std::string& v) {
    return std::any_of(wanted.begin(), wanted.end(), [&](const char* w) { return Lower(v) == Lower(w); });
  });
}

std::string Joined(const std::vector<std::string>& values)
{
  std::string text;
  for (const std::string& v : values)
  {
    text += (text.empty() ? "" : "\\") + v;
  }
  return text;
}
} // namespace

std::string DerivedSeriesReason(const DicomIdentity& series)
{
  const std::string imageType = " (ImageType " + Joined(series.imageType) + ")";
  if (HasValue(series.imageType, { "MOCO" }))
  {
    return "the scanner's motion-corrected copy" + imageType;
  }
  if (HasValue(series.imageType, { "DERIVED" }))
  {
    return "a series the scanner derived" + imageType;
  }
  if (HasValue(series.imageType, { "P", "PHASE" }))
  {
    return "phase images" + imageType;
  }
  if (HasValue(series.imageType, { "LOCALIZER" }))
  {
    return "a localiser" + imageType;
  }
  const std::string description = Lower(series.seriesDescription);
  for (const char* localiser : { "localizer", "localiser", "scout" }) // "AAHScout", "3-plane localizer"
  {
    if (description.find(localiser) != std::string::npos)
    {
      return "a localiser (\"" + series.seriesDescription + "\")";
    }
  }
  return {};
}

SeriesChoice::SeriesChoice(std::string chosen)
  : Chosen(Trim(chosen))
{
  if (!this->Chosen.empty() && this->Chosen.size() <= 9 &&
    std::all_of(this->Chosen.begin(), this->Chosen.end(), [](unsigned char c) { return std::isdigit(c); }))
  {
    this->ChosenNumber = std::stol(this->Chosen);
  }
}

std::string SeriesChoice::Refusal(const DicomIdentity& series) const
{
  if (this->Chosen.empty())
  {
    const std::string derived = DerivedSeriesReason(series);
    return derived.empty() ? std::string() : derived + ", not an acquisition (choose its series to take it)";
  }
  const bool chosen = this->ChosenNumber >= 0 ? series.seriesNumber == this->ChosenNumber
                                              : Lower(series.seriesDescription) == Lower(this->Chosen);
  return chosen ? std::string() : "not the chosen series (" + this->Chosen + ")";
}

std::string SeriesGuard::Refusal(const AcquiredVolume& volume)
{
  const Geometry& g = volume.volume.GetGeometry();
  if (!this->HaveFirst)
  {
    this->HaveFirst = true;
    this->SeriesName = volume.series;
    this->First = g;
    return {};
  }
  if (volume.series != this->SeriesName)
  {
    return "another series (" + volume.series + ", the run is " + this->SeriesName + "); ignored";
  }
  bool same = g.dims == this->First.dims;
  for (int a = 0; a < 3; ++a)
  {
    same = same && std::abs(g.spacing[a] - this->First.spacing[a]) < 1e-3;
  }
  if (!same)
  {
    return "grid " + Size(g) + " differs from the run's " + Size(this->First) + " (sequence changed mid-run); refused";
  }
  return {};
}

} // namespace neuroglow
