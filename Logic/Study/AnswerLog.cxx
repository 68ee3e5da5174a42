#include "AnswerLog.h"

#include "InputError.h"
#include "JsonText.h"
#include "StudyFiles.h"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
constexpr const char* Header = "trial\tpart\tcondition\tpair\tset\ttruth\tresponse\tresponse_time_s\tonset_s";

bool ValidLabel(const std::string& participant)
{
  if (participant.empty())
  {
    return false;
  }
  for (char c : participant)
  {
    if (!std::isalnum(static_cast<unsigned char>(c)))
    {
      return false;
    }
  }
  return true;
}

// BIDS' sidecar: what each column holds, and its unit.
std::string Sidecar()
{
  const nlohmann::json j = { { "trial", { { "Description", "1-based position in the participant's order" } } },
    { "part", { { "Description", "0-based part of the session (one condition per part)" } } },
    { "condition", { { "Description", "the visualisation shown (study.json's conditions)" } } },
    { "pair", { { "Description", "the stimulus pair's id (study.json, stimuli.tsv)" } } },
    { "set", { { "Description", "the pair's set: its displacement when different" } } },
    { "truth",
      { { "Levels",
        { { "same", "the patterns differ by noise only" }, { "different", "also by the set's shift" } } } } },
    { "response",
      { { "Levels",
        { { "same", "answered same" }, { "different", "answered different" },
          { "dontknow", "answered I don't know (or did not answer in time)" } } } } },
    { "response_time_s", { { "Description", "from the pair's onset to the answer" }, { "Units", "s" } } },
    { "onset_s",
      { { "Description", "the pair's onset since the part started (monotonic clock)" }, { "Units", "s" } } } };
  return ToJsonText(j, 2) + "\n";
}

int IntField(const std::string& text, const std::string& where)
{
  std::size_t used = 0;
  int value = 0;
  try
  {
    value = std::stoi(text, &used);
  }
  catch (const std::exception&)
  {
    used = 0;
  }
  if (used == 0 || used != text.size())
  {
    throw InputError(where + ": '" + text + "' is not an integer");
  }
  return value;
}

double SecondsField(const std::string& text, const std::string& where)
{
  if (text == "n/a")
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::size_t used = 0;
  double value = 0.0;
  try
  {
    value = std::stod(text, &used);
  }
  catch (const std::exception&)
  {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value))
  {
    throw InputError(where + ": '" + text + "' is not a number of seconds");
  }
  return value;
}

StudyResponse ResponseNamed(const std::string& name, const std::string& where)
{
  for (StudyResponse r : { StudyResponse::Same, StudyResponse::Different, StudyResponse::DontKnow })
  {
    if (name == StudyResponseName(r))
    {
      return r;
    }
  }
  throw InputError(where + ": response '" + name + "' is not same, different or dontknow");
}

StudyAnswer AnswerFrom(const std::vector<std::string>& f, const std::string& where)
{
  StudyAnswer a;
  a.trial = IntField(f[0], where);
  a.part = IntField(f[1], where);
  a.condition = f[2];
  a.pair = f[3];
  a.set = f[4];
  if (f[5] != "same" && f[5] != "different")
  {
    throw InputError(where + ": truth '" + f[5] + "' is neither same nor different");
  }
  a.truth = f[5] == "same" ? PairTruth::Same : PairTruth::Different;
  a.response = ResponseNamed(f[6], where);
  a.responseTimeS = SecondsField(f[7], where);
  a.onsetS = SecondsField(f[8], where);
  return a;
}

std::string Seconds(double s)
{
  if (!std::isfinite(s))
  {
    return "n/a";
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", s);
  return text;
}
} // namespace

const char* StudyResponseName(StudyResponse response)
{
  switch (response)
  {
    case StudyResponse::Same: return "same";
    case StudyResponse::Different: return "different";
    default: return "dontknow";
  }
}

std::vector<StudyAnswer> ReadAnswers(const std::string& tsvPath)
{
  std::istringstream in(ReadTextFile(tsvPath));
  std::string line;
  if (!std::getline(in, line) || SplitTabs(line) != SplitTabs(Header))
  {
    throw InputError(tsvPath + ":1: not an answers file (the header must be: " + Header + ")");
  }
  std::vector<StudyAnswer> answers;
  for (int number = 2; std::getline(in, line); ++number)
  {
    if (line.empty())
    {
      continue;
    }
    const std::string where = tsvPath + ":" + std::to_string(number);
    const std::vector<std::string> fields = SplitTabs(line);
    if (fields.size() != 9)
    {
      throw InputError(where + ": " + std::to_string(fields.size()) + " fields, 9 expected (truncated?)");
    }
    answers.push_back(AnswerFrom(fields, where));
  }
  return answers;
}

struct AnswerLog::Impl
{
  std::string path;
  std::vector<StudyAnswer> answers;
  std::FILE* file = nullptr;
};

AnswerLog::AnswerLog(const std::string& studyFolder, const std::string& participant)
  : P(std::make_unique<Impl>())
{
  if (!ValidLabel(participant))
  {
    throw InputError("study: participant label '" + participant + "' is not letters and digits only ([A-Za-z0-9]+)");
  }
  const fs::path folder = fs::path(studyFolder) / ("sub-" + participant) / "beh";
  std::error_code error;
  fs::create_directories(folder, error);
  if (error)
  {
    throw InputError(folder.string() + ": cannot be created (" + error.message() + ")");
  }
  const std::string stem = "sub-" + participant + "_task-compare_beh";
  this->P->path = (folder / (stem + ".tsv")).string();
  const bool exists = fs::is_regular_file(this->P->path) && fs::file_size(this->P->path) > 0;
  if (exists)
  {
    // A crash can leave the last row half written: keep only complete rows.
    const std::string text = ReadTextFile(this->P->path);
    if (!text.empty() && text.back() != '\n')
    {
      fs::resize_file(this->P->path, text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
    }
  }
  const bool hasHeader = exists && fs::file_size(this->P->path) > 0;
  if (hasHeader)
  {
    this->P->answers = ReadAnswers(this->P->path);
  }
  this->P->file = std::fopen(this->P->path.c_str(), "a");
  if (!this->P->file)
  {
    throw InputError(this->P->path + ": cannot be written (" + std::strerror(errno) + ")");
  }
  if (!hasHeader)
  {
    if (std::fputs((std::string(Header) + "\n").c_str(), this->P->file) < 0 || std::fflush(this->P->file) != 0 ||
      fsync(fileno(this->P->file)) != 0)
    {
      throw InputError(this->P->path + ": cannot be written (" + std::strerror(errno) + ")");
    }
    SyncPath(folder.string(), true);
    WriteTextFileAtomically((folder / (stem + ".json")).string(), Sidecar());
  }
}

AnswerLog::~AnswerLog()
{
  if (this->P && this->P->file)
  {
    std::fclose(this->P->file);
  }
}

const std::vector<StudyAnswer>& AnswerLog::Answers() const
{
  return this->P->answers;
}

const std::string& AnswerLog::Path() const
{
  return this->P->path;
}

void AnswerLog::Append(const StudyAnswer& a)
{
  std::ostringstream row;
  row << a.trial << "\t" << a.part << "\t" << a.condition << "\t" << a.pair << "\t" << a.set << "\t"
      << PairTruthName(a.truth) << "\t" << StudyResponseName(a.response) << "\t" << Seconds(a.responseTimeS) << "\t"
      << Seconds(a.onsetS) << "\n";
  if (std::fputs(row.str().c_str(), this->P->file) < 0 || std::fflush(this->P->file) != 0 ||
    fsync(fileno(this->P->file)) != 0)
  {
    throw std::runtime_error(this->P->path + ": the answer could not be written (" + std::strerror(errno) + ")");
  }
  this->P->answers.push_back(a);
}

} // namespace neuroglow
