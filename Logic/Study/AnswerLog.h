#pragma once
// One participant's answers, written as they are given: DIR/sub-P/beh/sub-P_task-compare_beh.tsv
// (BIDS-like: tab-separated, a header row, "n/a" for missing), one row per answer, flushed and
// fsync'ed before the next pair is shown, so that a crash loses nothing already answered. A
// JSON sidecar (..._beh.json) describes the columns. Reopening the log of a participant who
// already has answers continues after the last answered trial (a restart after a crash).
//
// Columns: trial (1-based position in the order), part, condition (name), pair (id), set,
// truth, response ("same", "different", "dontknow"), response_time_s (from the pair's onset,
// seconds), onset_s (seconds since the part started; monotonic clock).

#include "StudyManifest.h"

#include <memory>
#include <string>
#include <vector>

namespace neuroglow
{

enum class StudyResponse
{
  Same,
  Different,
  DontKnow
};
const char* StudyResponseName(StudyResponse response); // "same", "different", "dontknow"

struct StudyAnswer
{
  int trial = 0; // 1-based
  int part = 0;
  std::string condition, pair, set;
  PairTruth truth = PairTruth::Same;
  StudyResponse response = StudyResponse::DontKnow;
  double responseTimeS = 0.0, onsetS = 0.0;
};

class AnswerLog
{
public:
  /// Opens (creating) the participant's log in `studyFolder`. Throws InputError on a
  /// participant label that is not [A-Za-z0-9]+ or a folder that cannot be written.
  AnswerLog(const std::string& studyFolder, const std::string& participant);
  ~AnswerLog();
  AnswerLog(const AnswerLog&) = delete;
  AnswerLog& operator=(const AnswerLog&) = delete;

  /// The answers already on disk (a restart continues after them).
  const std::vector<StudyAnswer>& Answers() const;
  /// Appends one row and makes it durable (fsync) before returning; throws std::runtime_error
  /// naming the file when it cannot.
  void Append(const StudyAnswer& answer);
  const std::string& Path() const;

private:
  struct Impl;
  std::unique_ptr<Impl> P;
};

/// Reads one participant's TSV (as written above). Throws InputError naming the file and line.
std::vector<StudyAnswer> ReadAnswers(const std::string& tsvPath);

} // namespace neuroglow
