#include "StudyScore.h"

#include "InputError.h"
#include "ReportTables.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
struct ScoredAnswer
{
  std::string participant;
  int condition = 0;
  const StudyPair* pair = nullptr;
  StudyResponse response = StudyResponse::DontKnow;
  double responseTimeS = 0.0;
};

std::string AnswersPath(const std::string& folder, const std::string& participant)
{
  return (fs::path(folder) / ("sub-" + participant) / "beh" / ("sub-" + participant + "_task-compare_beh.tsv"))
    .string();
}

std::vector<std::string> ParticipantsIn(const std::string& folder)
{
  std::vector<std::string> labels;
  for (const auto& entry : fs::directory_iterator(folder))
  {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.rfind("sub-", 0) == 0 && name.size() > 4)
    {
      labels.push_back(name.substr(4));
    }
  }
  std::sort(labels.begin(), labels.end());
  return labels;
}

// Every answer checked against the manifest: its pair, condition, set and truth.
std::vector<ScoredAnswer> ReadParticipant(const std::string& folder, const std::string& label, const StudyManifest& m,
  const std::map<std::string, const StudyPair*>& pairs)
{
  const std::string path = AnswersPath(folder, label);
  if (!fs::is_regular_file(path))
  {
    throw InputError(path + ": participant " + label + " has no answers file");
  }
  std::vector<ScoredAnswer> scored;
  std::set<std::pair<int, std::string>> seen;
  for (const StudyAnswer& a : ReadAnswers(path))
  {
    const std::string where = path + ": trial " + std::to_string(a.trial);
    const auto pair = pairs.find(a.pair);
    if (pair == pairs.end())
    {
      throw InputError(where + " answers pair '" + a.pair + "', which study.json does not list");
    }
    const int condition = m.ConditionIndex(a.condition);
    if (condition < 0)
    {
      throw InputError(where + " names condition '" + a.condition + "', which study.json does not list");
    }
    if (a.set != pair->second->set || a.truth != pair->second->truth)
    {
      throw InputError(where + ": pair " + a.pair + "'s set or truth is not study.json's (another study's answers?)");
    }
    if (!seen.insert({ condition, a.pair }).second)
    {
      throw InputError(where + " answers pair " + a.pair + " in " + a.condition + " a second time");
    }
    scored.push_back({ label, condition, pair->second, a.response, a.responseTimeS });
  }
  return scored;
}

StudyCellStatistics Cell(const std::vector<const ScoredAnswer*>& answers)
{
  StudyCellStatistics s;
  std::vector<double> times;
  for (const ScoredAnswer* a : answers)
  {
    const bool different = a->pair->truth == PairTruth::Different;
    if (a->response == StudyResponse::DontKnow)
    {
      ++s.count.dontKnow;
    }
    else if ((a->response == StudyResponse::Different) == different)
    {
      ++s.count.accurate;
    }
    else
    {
      ++s.count.error;
    }
    (different ? s.differentTrials : s.sameTrials) += 1;
    if (a->response == StudyResponse::Different)
    {
      (different ? s.hits : s.falseAlarms) += 1;
    }
    if (std::isfinite(a->responseTimeS))
    {
      times.push_back(a->responseTimeS);
    }
  }
  const int n = s.count.accurate + s.count.error + s.count.dontKnow;
  s.accuracy = n > 0 ? static_cast<double>(s.count.accurate) / n : std::nan("");
  s.accuracyCi = WilsonInterval(s.count.accurate, n);
  s.dPrime = ComputeDPrime(s.hits, s.differentTrials, s.falseAlarms, s.sameTrials);
  s.timedAnswers = static_cast<int>(times.size());
  const double none = std::nan(""); // no timed answer: no time (Quantile would say 0)
  s.rtMedianS = times.empty() ? none : Quantile(times, 0.5);
  s.rtQ1S = times.empty() ? none : Quantile(times, 0.25);
  s.rtQ3S = times.empty() ? none : Quantile(times, 0.75);
  return s;
}

std::vector<const ScoredAnswer*> Select(
  const std::vector<ScoredAnswer>& all, const std::string& participant, int condition, const std::string& set)
{
  std::vector<const ScoredAnswer*> chosen;
  for (const ScoredAnswer& a : all)
  {
    if ((participant == "all" || a.participant == participant) && a.condition == condition &&
      (set == "all" || a.pair->set == set))
    {
      chosen.push_back(&a);
    }
  }
  return chosen;
}

const StudyCellStatistics* Find(
  const StudyScores& s, const std::string& participant, const std::string& condition, const std::string& set)
{
  for (const StudyCellStatistics& c : s.cells)
  {
    if (c.participant == participant && c.condition == condition && c.set == set)
    {
      return &c;
    }
  }
  return nullptr;
}

// Each condition after the first against the first, per set, on the participants who saw both.
void Compare(StudyScores& s)
{
  std::vector<std::string> sets = s.sets;
  sets.push_back("all");
  for (std::size_t c = 1; c < s.conditions.size(); ++c)
  {
    for (const char* measure : { "accuracy", "dprime" })
    {
      for (const std::string& set : sets)
      {
        StudyComparison comparison;
        comparison.measure = measure;
        comparison.first = s.conditions[0];
        comparison.second = s.conditions[c];
        comparison.set = set;
        std::vector<double> differences;
        for (const std::string& p : s.participants)
        {
          const StudyCellStatistics* a = Find(s, p, s.conditions[0], set);
          const StudyCellStatistics* b = Find(s, p, s.conditions[c], set);
          if (!a || !b || a->count.accurate + a->count.error + a->count.dontKnow == 0 ||
            b->count.accurate + b->count.error + b->count.dontKnow == 0)
          {
            continue;
          }
          const double va = comparison.measure == "accuracy" ? a->accuracy : a->dPrime.value;
          const double vb = comparison.measure == "accuracy" ? b->accuracy : b->dPrime.value;
          comparison.meanFirst += va;
          comparison.meanSecond += vb;
          differences.push_back(vb - va);
        }
        const double n = static_cast<double>(differences.size());
        comparison.meanFirst = n > 0 ? comparison.meanFirst / n : std::nan("");
        comparison.meanSecond = n > 0 ? comparison.meanSecond / n : std::nan("");
        comparison.test = ComparePaired(differences);
        s.comparisons.push_back(comparison);
      }
    }
  }
}
} // namespace

StudyScores ScoreStudy(const std::string& studyFolder)
{
  const StudyManifest m = ReadStudyManifestTruth(studyFolder);
  std::map<std::string, const StudyPair*> pairs;
  std::set<std::string> sets;
  for (const StudyPair& p : m.pairs)
  {
    pairs[p.id] = &p;
    sets.insert(p.set);
  }
  StudyScores s;
  s.participants = ParticipantsIn(studyFolder);
  s.sets.assign(sets.begin(), sets.end()); // "A" before "B"
  for (const StudyCondition& c : m.conditions)
  {
    s.conditions.push_back(c.name);
    s.conditionDescriptions.push_back(c.description);
  }
  std::vector<ScoredAnswer> all;
  for (const std::string& p : s.participants)
  {
    const std::vector<ScoredAnswer> answers = ReadParticipant(studyFolder, p, m, pairs);
    all.insert(all.end(), answers.begin(), answers.end());
  }
  std::vector<std::string> cellSets = s.sets;
  cellSets.push_back("all");
  for (const std::string& participant : s.participants)
  {
    for (std::size_t c = 0; c < s.conditions.size(); ++c)
    {
      for (const std::string& set : cellSets)
      {
        StudyCellStatistics cell = Cell(Select(all, participant, static_cast<int>(c), set));
        cell.participant = participant;
        cell.condition = s.conditions[c];
        cell.set = set;
        if (set != "all")
        {
          s.table.push_back({ participant, cell.condition, set, cell.count });
        }
        s.cells.push_back(cell);
      }
    }
  }
  for (std::size_t c = 0; c < s.conditions.size(); ++c)
  {
    for (const std::string& set : cellSets)
    {
      StudyCellStatistics cell = Cell(Select(all, "all", static_cast<int>(c), set));
      cell.participant = "all";
      cell.condition = s.conditions[c];
      cell.set = set;
      s.pooled.push_back(cell);
    }
  }
  Compare(s);
  return s;
}

} // namespace neuroglow
