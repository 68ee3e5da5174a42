#pragma once
// `neuroglow study score DIR`: every participant's answers (sub-*/beh/*_beh.tsv) against the
// manifest's truth. Table 1 of the paper (accurate / error / don't know per participant,
// condition and set) is DIR/results/table1.tsv with the columns
//   participant  condition  set  accurate  error  dontknow
// one row per (participant, condition, set), participants in label order, conditions in the
// manifest's order, sets A before B. The rest (accuracy and d' with confidence intervals,
// response times, the paired comparison of the conditions, charts, report.md) is below.

#include "AnswerLog.h"
#include "StudyManifest.h"
#include "StudyStatistics.h"

#include <string>
#include <vector>

namespace neuroglow
{

struct StudyCount
{
  int accurate = 0, error = 0, dontKnow = 0;
};

struct StudyTableRow
{
  std::string participant, condition, set;
  StudyCount count;
};

/// One cell's statistics: a participant's (or "all" participants' pooled answers) in one
/// condition and set ("all": both sets).
struct StudyCellStatistics
{
  std::string participant, condition, set;
  StudyCount count;
  double accuracy = 0.0; // accurate / (accurate + error + dontknow)
  Interval accuracyCi;   // Wilson, 95 %
  // Signal detection, "different" the signal: hits are "different" answers to different
  // pairs, false alarms "different" answers to same pairs ("I don't know" is neither).
  int hits = 0, differentTrials = 0, falseAlarms = 0, sameTrials = 0;
  DPrime dPrime;
  // Response times of the answers that have one, seconds.
  int timedAnswers = 0;
  double rtMedianS = 0.0, rtQ1S = 0.0, rtQ3S = 0.0;
};

/// One condition against the first condition, across participants (paired: one value each).
struct StudyComparison
{
  std::string measure; // "accuracy" or "dprime"
  std::string first, second, set;
  double meanFirst = 0.0, meanSecond = 0.0;
  PairedTest test; // on second minus first
};

struct StudyScores
{
  std::vector<StudyTableRow> table;                        // Table 1, in the order above
  std::vector<std::string> participants, conditions, sets; // in the order above
  std::vector<std::string> conditionDescriptions;
  std::vector<StudyCellStatistics> cells;  // per participant, condition, set (A, B, all)
  std::vector<StudyCellStatistics> pooled; // participant "all", per condition and set
  std::vector<StudyComparison> comparisons;
};

/// Reads the manifest and every participant's answers; throws InputError on a missing
/// manifest, an unreadable answers file (named), or an answer to a pair the manifest lacks.
StudyScores ScoreStudy(const std::string& studyFolder);
/// Writes DIR/results/: table1.tsv, the statistics, the charts (PNG) and report.md.
void WriteStudyResults(const std::string& studyFolder, const StudyScores& scores);

} // namespace neuroglow
