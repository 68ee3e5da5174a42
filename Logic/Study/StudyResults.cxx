// WriteStudyResults: DIR/results/ from the scores (StudyScore.h).
#include "StudyScore.h"

#include "SliceMosaic.h"
#include "StudyChart.h"
#include "StudyFiles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
std::string Num(double value, const char* format = "%.4g")
{
  if (!std::isfinite(value))
  {
    return std::isnan(value) ? "n/a" : (value > 0 ? "inf" : "-inf");
  }
  char text[48];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

int Trials(const StudyCount& c)
{
  return c.accurate + c.error + c.dontKnow;
}

std::string Table1Tsv(const StudyScores& s)
{
  std::ostringstream out;
  out << "participant\tcondition\tset\taccurate\terror\tdontknow\n";
  for (const StudyTableRow& r : s.table)
  {
    out << r.participant << "\t" << r.condition << "\t" << r.set << "\t" << r.count.accurate << "\t" << r.count.error
        << "\t" << r.count.dontKnow << "\n";
  }
  return out.str();
}

std::string StatisticsTsv(const StudyScores& s)
{
  std::ostringstream out;
  out << "participant\tcondition\tset\ttrials\taccurate\terror\tdontknow\taccuracy\taccuracy_ci_low\taccuracy_ci_"
         "high\thits\tdifferent_trials\tfalse_alarms\tsame_trials\thit_rate\tfalse_alarm_rate\tdprime\tdprime_se\t"
         "dprime_ci_low\tdprime_ci_high\ttimed_answers\trt_median_s\trt_q1_s\trt_q3_s\n";
  for (const auto* cells : { &s.cells, &s.pooled })
  {
    for (const StudyCellStatistics& c : *cells)
    {
      out << c.participant << "\t" << c.condition << "\t" << c.set << "\t" << Trials(c.count) << "\t"
          << c.count.accurate << "\t" << c.count.error << "\t" << c.count.dontKnow << "\t" << Num(c.accuracy) << "\t"
          << Num(c.accuracyCi.low) << "\t" << Num(c.accuracyCi.high) << "\t" << c.hits << "\t" << c.differentTrials
          << "\t" << c.falseAlarms << "\t" << c.sameTrials << "\t" << Num(c.dPrime.hitRate) << "\t"
          << Num(c.dPrime.falseAlarmRate) << "\t" << Num(c.dPrime.value) << "\t" << Num(c.dPrime.standardError) << "\t"
          << Num(c.dPrime.ci.low) << "\t" << Num(c.dPrime.ci.high) << "\t" << c.timedAnswers << "\t" << Num(c.rtMedianS)
          << "\t" << Num(c.rtQ1S) << "\t" << Num(c.rtQ3S) << "\n";
    }
  }
  return out.str();
}

std::string ComparisonsTsv(const StudyScores& s)
{
  std::ostringstream out;
  out << "measure\tfirst\tsecond\tset\tparticipants\tmean_first\tmean_second\tmean_difference\tsd_difference\tt\tdof"
         "\tp_t\tcohen_dz\twilcoxon_n\twilcoxon_w_plus\tp_wilcoxon\twilcoxon_exact\n";
  for (const StudyComparison& c : s.comparisons)
  {
    const PairedTest& t = c.test;
    out << c.measure << "\t" << c.first << "\t" << c.second << "\t" << c.set << "\t" << t.n << "\t" << Num(c.meanFirst)
        << "\t" << Num(c.meanSecond) << "\t" << Num(t.meanDifference) << "\t" << Num(t.sdDifference) << "\t" << Num(t.t)
        << "\t" << Num(t.dof) << "\t" << Num(t.p) << "\t" << Num(t.cohenDz) << "\t" << t.wilcoxonN << "\t"
        << Num(t.wilcoxonWPlus) << "\t" << Num(t.wilcoxonP) << "\t" << (t.wilcoxonExact ? "yes" : "no") << "\n";
  }
  return out.str();
}

const StudyCellStatistics* Pooled(const StudyScores& s, const std::string& condition, const std::string& set)
{
  for (const StudyCellStatistics& c : s.pooled)
  {
    if (c.condition == condition && c.set == set)
    {
      return &c;
    }
  }
  return nullptr;
}

enum class Measure
{
  Accuracy,
  DPrime,
  ResponseTime
};

// Each participant's accuracy (both sets) per condition: Table 1 at a glance.
BarChart ParticipantChart(const StudyScores& s)
{
  BarChart chart;
  chart.groups = s.participants;
  chart.title = "Accuracy per participant and condition (both sets), Wilson 95% CI";
  chart.axisLabel = "accurate / pairs";
  chart.width = std::max(900, 200 + 60 * static_cast<int>(s.participants.size() * s.conditions.size()));
  for (const std::string& condition : s.conditions)
  {
    BarSeries series{ condition, {}, {} };
    for (const std::string& participant : s.participants)
    {
      const auto c = std::find_if(s.cells.begin(), s.cells.end(), [&](const StudyCellStatistics& cell) {
        return cell.participant == participant && cell.condition == condition && cell.set == "all";
      });
      series.values.push_back(c == s.cells.end() ? NAN : c->accuracy);
      series.ranges.push_back(c == s.cells.end() ? Interval{ NAN, NAN } : c->accuracyCi);
    }
    chart.series.push_back(series);
  }
  return chart;
}

// The pooled cells of every condition, one group per set (and "all").
BarChart PooledChart(const StudyScores& s, Measure measure)
{
  BarChart chart;
  chart.groups = s.sets;
  chart.groups.push_back("all");
  double top = measure == Measure::Accuracy ? 1.0 : 0.0, bottom = 0.0;
  for (const std::string& condition : s.conditions)
  {
    BarSeries series{ condition, {}, {} };
    for (const std::string& set : chart.groups)
    {
      const StudyCellStatistics* c = Pooled(s, condition, set);
      const double v = !c
        ? NAN
        : (measure == Measure::Accuracy ? c->accuracy : (measure == Measure::DPrime ? c->dPrime.value : c->rtMedianS));
      const Interval r = !c
        ? Interval{ NAN, NAN }
        : (measure == Measure::Accuracy ? c->accuracyCi
                                        : (measure == Measure::DPrime ? c->dPrime.ci : Interval{ c->rtQ1S, c->rtQ3S }));
      series.values.push_back(v);
      series.ranges.push_back(r);
      top = std::isfinite(r.high) ? std::max(top, r.high) : top;
      top = std::isfinite(v) ? std::max(top, v) : top;
      bottom = std::isfinite(r.low) ? std::min(bottom, r.low) : bottom;
    }
    chart.series.push_back(series);
  }
  chart.high = measure == Measure::Accuracy ? 1.0 : std::max(1.0, std::ceil(top));
  chart.low = measure == Measure::DPrime ? std::floor(bottom) : 0.0; // d' can fall below zero
  chart.title = measure == Measure::Accuracy
    ? "Accuracy per condition and set (all participants pooled), Wilson 95% CI"
    : (measure == Measure::DPrime ? "d' per condition and set (all pooled), 95% CI"
                                  : "Response time per condition and set (all pooled): median, IQR");
  chart.axisLabel = measure == Measure::Accuracy ? "accurate / pairs" : (measure == Measure::DPrime ? "d'" : "seconds");
  return chart;
}

void Table1Markdown(std::ostream& out, const StudyScores& s)
{
  out << "## Table 1: answers per participant, condition and set\n\n";
  out << "| participant | condition | set | accurate | error | don't know |\n|---|---|---|---:|---:|---:|\n";
  for (const StudyTableRow& r : s.table)
  {
    out << "| " << r.participant << " | " << r.condition << " | " << r.set << " | " << r.count.accurate << " | "
        << r.count.error << " | " << r.count.dontKnow << " |\n";
  }
  out << "\n";
}

void PooledMarkdown(std::ostream& out, const StudyScores& s)
{
  out << "## All participants pooled\n\n";
  out << "| condition | set | pairs | accuracy [95% CI] | H | F | d' [95% CI] | RT median (IQR), s |\n"
         "|---|---|---:|---|---:|---:|---|---|\n";
  for (const StudyCellStatistics& c : s.pooled)
  {
    out << "| " << c.condition << " | " << c.set << " | " << Trials(c.count) << " | " << Num(c.accuracy, "%.3f") << " ["
        << Num(c.accuracyCi.low, "%.3f") << ", " << Num(c.accuracyCi.high, "%.3f") << "] | "
        << Num(c.dPrime.hitRate, "%.3f") << " | " << Num(c.dPrime.falseAlarmRate, "%.3f") << " | "
        << Num(c.dPrime.value, "%.2f") << " [" << Num(c.dPrime.ci.low, "%.2f") << ", " << Num(c.dPrime.ci.high, "%.2f")
        << "] | " << Num(c.rtMedianS, "%.2f") << " (" << Num(c.rtQ1S, "%.2f") << "-" << Num(c.rtQ3S, "%.2f") << ") |\n";
  }
  out << "\n";
}

void ComparisonsMarkdown(std::ostream& out, const StudyScores& s)
{
  out << "## Paired comparison of the conditions (per participant)\n\n";
  if (s.comparisons.empty())
  {
    out << "One condition only: nothing to compare.\n\n";
    return;
  }
  out << "| measure | set | first | second | n | mean first | mean second | difference (sd) | t (dof), p | "
         "Cohen's d_z | Wilcoxon W+, p |\n|---|---|---|---|---:|---:|---:|---|---|---:|---|\n";
  for (const StudyComparison& c : s.comparisons)
  {
    const PairedTest& t = c.test;
    out << "| " << c.measure << " | " << c.set << " | " << c.first << " | " << c.second << " | " << t.n << " | "
        << Num(c.meanFirst, "%.3f") << " | " << Num(c.meanSecond, "%.3f") << " | " << Num(t.meanDifference, "%.3f")
        << " (" << Num(t.sdDifference, "%.3f") << ") | " << Num(t.t, "%.2f") << " (" << Num(t.dof, "%.0f") << "), "
        << Num(t.p, "%.3g") << " | " << Num(t.cohenDz, "%.2f") << " | " << Num(t.wilcoxonWPlus, "%.1f") << ", "
        << Num(t.wilcoxonP, "%.3g") << (t.wilcoxonExact ? " (exact)" : " (normal)") << " |\n";
  }
  out << "\n";
}

std::string ReportMarkdown(const StudyScores& s)
{
  std::ostringstream out;
  out << "# User study results\n\n" << s.participants.size() << " participants; conditions:";
  for (std::size_t c = 0; c < s.conditions.size(); ++c)
  {
    out << (c ? "; " : " ") << "`" << s.conditions[c] << "`"
        << (s.conditionDescriptions[c].empty() ? "" : " (" + s.conditionDescriptions[c] + ")");
  }
  out << ".\n\nAccuracy is accurate / (accurate + error + don't know), with Wilson's 95% interval. d' = z(H) - "
         "z(F), H = P(\"different\" | different pair), F = P(\"different\" | same pair), log-linear corrected "
         "((k + 0.5) / (n + 1)); its 95% interval is d' -+ 1.96 SE (Macmillan & Creelman). The comparison is "
         "paired across participants: each participant's value in the second condition minus the first; "
         "paired t-test and exact Wilcoxon signed-rank test, two-sided. See docs/study.md.\n\n";
  Table1Markdown(out, s);
  PooledMarkdown(out, s);
  ComparisonsMarkdown(out, s);
  out << "## Charts\n\n![accuracy](accuracy.png)\n\n![d'](dprime.png)\n\n![response times](response_times.png)\n\n"
         "![accuracy per participant](participants.png)\n\n"
         "Files: `table1.tsv` (Table 1), `statistics.tsv` (every cell, per participant and pooled), "
         "`comparisons.tsv`.\n";
  return out.str();
}
} // namespace

void WriteStudyResults(const std::string& studyFolder, const StudyScores& scores)
{
  const fs::path folder = fs::path(studyFolder) / "results";
  fs::create_directories(folder);
  WriteTextFileAtomically((folder / "table1.tsv").string(), Table1Tsv(scores));
  WriteTextFileAtomically((folder / "statistics.tsv").string(), StatisticsTsv(scores));
  WriteTextFileAtomically((folder / "comparisons.tsv").string(), ComparisonsTsv(scores));
  WritePng((folder / "accuracy.png").string(), DrawBarChart(PooledChart(scores, Measure::Accuracy)));
  WritePng((folder / "dprime.png").string(), DrawBarChart(PooledChart(scores, Measure::DPrime)));
  WritePng((folder / "response_times.png").string(), DrawBarChart(PooledChart(scores, Measure::ResponseTime)));
  WritePng((folder / "participants.png").string(), DrawBarChart(ParticipantChart(scores)));
  WriteTextFileAtomically((folder / "report.md").string(), ReportMarkdown(scores));
}

} // namespace neuroglow
