#pragma once
// Keeps a run to one series and one grid: the first volume accepted defines both; a volume of
// another series, or with other dimensions or voxel size (a sequence changed mid-run), is
// refused with the reason, so that motion correction never meets two geometries.

#include "AcquiredVolume.h"
#include "DicomIdentity.h"

#include <string>

namespace neuroglow
{

class SeriesGuard
{
public:
  /// Empty when `volume` belongs to the run, else a one-line reason it does not.
  std::string Refusal(const AcquiredVolume& volume);
  bool Started() const { return this->HaveFirst; }
  const std::string& Series() const { return this->SeriesName; }

private:
  bool HaveFirst = false;
  std::string SeriesName;
  Geometry First;
};

/// Which of the scanner's series a watched folder takes. A scanner exporting in real time also
/// writes series of its own making into the same folder: motion-corrected copies (MoCoSeries,
/// ImageType DERIVED or MOCO), phase images (ImageType P or PHASE) and localisers (ImageType
/// LOCALIZER, or a description such as "localizer", "scout", "AAHScout"). Without a choice they
/// are left out and every other series is taken (the first to arrive then makes the run,
/// SeriesGuard); with a choice, by Series Number ("12") or by Series Description (any case,
/// "ep2d_bold"), only the chosen series is taken, whatever its kind.
class SeriesChoice
{
public:
  /// `chosen`: a series number (digits), a series description, or empty for no choice.
  explicit SeriesChoice(std::string chosen = "");
  /// Empty when the series' files are taken, else why not ("a motion-corrected copy (ImageType
  /// ...)", "not the chosen series 12").
  std::string Refusal(const DicomIdentity& series) const;

private:
  std::string Chosen; // trimmed
  long ChosenNumber = -1;
};

/// Why a series is the scanner's own derived series, phase images or a localiser rather than
/// an acquisition to analyse; empty when it is none of those.
std::string DerivedSeriesReason(const DicomIdentity& series);

} // namespace neuroglow
