#pragma once
// Task designs from the files peers and protocols use:
//  - BIDS events.tsv: tab-separated with a header; columns onset and duration (s from the
//    run's first acquisition) are required, trial_type names the condition (rows without one,
//    or "n/a", are "task"); other columns are ignored.
//  - BrainVoyager .prt (FileVersion 1-3): per condition a name, the number of intervals and
//    the intervals; ResolutionOfTime Volumes (1-based, inclusive volume ranges: onset
//    (start - 1) TR, duration (end - start + 1) TR) or msec (start and end in ms).
// Rows of a condition named rest, baseline, fixation or null (any case) are the implicit
// baseline and are not modelled. Conditions keep the order in which they first appear.
// Bad files (missing, not that format, a row that does not parse, more than MaxEvents rows)
// give one InputError naming the file and the line.

#include "TaskDesign.h"

#include <string>

namespace neuroglow
{

constexpr std::size_t MaxDesignEvents = 100000;

TaskDesign ReadEventsTsv(const std::string& path);
/// `trS` converts a Volumes-resolution file (ignored for msec).
TaskDesign ReadPrt(const std::string& path, double trS);
/// By extension: .tsv is events.tsv, .prt BrainVoyager; anything else is refused.
TaskDesign ReadDesign(const std::string& path, double trS);

} // namespace neuroglow
