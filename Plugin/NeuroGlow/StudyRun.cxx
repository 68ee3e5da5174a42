#include "StudyRun.h"

#include "AnswerLog.h"
#include "InputError.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace neuroglow
{
namespace
{

std::string KnownConditions(const StudyManifest& manifest)
{
  std::string names;
  for (const StudyCondition& c : manifest.conditions)
  {
    names += (names.empty() ? "" : ", ") + c.name;
  }
  return names;
}

int NamedCondition(const StudyManifest& manifest, const std::string& name, const std::string& order)
{
  const int index = manifest.ConditionIndex(name);
  if (index < 0)
  {
    throw InputError("study: order '" + order + "' names condition '" + name + "', the study has " +
      KnownConditions(manifest) + " (orders: NAME-first, or a list a,b,c)");
  }
  return index;
}

StudyResponse ResponseOf(StudyReply reply)
{
  switch (reply)
  {
    case StudyReply::Same: return StudyResponse::Same;
    case StudyReply::Different: return StudyResponse::Different;
    default: return StudyResponse::DontKnow;
  }
}

// The answers already recorded must be this order's first trials, one each, in order (not
// those of another --order, nor of a changed study); the run continues after them.
int RecordedTrials(
  const StudyManifest& manifest, const std::vector<StudyTrial>& order, const AnswerLog& log, const std::string& how)
{
  const std::vector<StudyAnswer>& recorded = log.Answers();
  for (std::size_t i = 0; i < recorded.size(); ++i)
  {
    const StudyAnswer& a = recorded[i];
    const bool inOrder = i < order.size() && a.trial == static_cast<int>(i) + 1 &&
      a.condition == manifest.conditions[order[i].condition].name && a.pair == manifest.pairs[order[i].pair].id;
    if (!inOrder)
    {
      std::ostringstream line;
      line << log.Path() << ": recorded answer " << i + 1 << " (trial " << a.trial << ", " << a.condition << ", pair "
           << a.pair << ") is not trial " << i + 1 << " of the order " << how << " for this participant";
      throw InputError(line.str());
    }
  }
  if (recorded.size() >= order.size())
  {
    throw InputError(
      log.Path() + ": this participant has answered all " + std::to_string(order.size()) + " trials already");
  }
  return static_cast<int>(recorded.size());
}

} // namespace

std::vector<int> StudyConditionOrder(const StudyManifest& manifest, const std::string& order)
{
  std::vector<int> conditions;
  const std::string suffix = "-first";
  if (order.size() > suffix.size() && order.compare(order.size() - suffix.size(), suffix.size(), suffix) == 0)
  {
    conditions.push_back(NamedCondition(manifest, order.substr(0, order.size() - suffix.size()), order));
    for (int c = 0; c < static_cast<int>(manifest.conditions.size()); ++c)
    {
      if (c != conditions.front())
      {
        conditions.push_back(c); // the others in the manifest's order
      }
    }
    return conditions;
  }
  std::istringstream list(order);
  for (std::string name; std::getline(list, name, ',');)
  {
    const int c = NamedCondition(manifest, name, order);
    if (std::find(conditions.begin(), conditions.end(), c) != conditions.end())
    {
      throw InputError("study: order '" + order + "' names '" + name + "' twice");
    }
    conditions.push_back(c);
  }
  if (conditions.size() != manifest.conditions.size())
  {
    throw InputError("study: order '" + order + "' must name every condition once (" + KnownConditions(manifest) + ")");
  }
  return conditions;
}

StudyRun::StudyRun(const StudyRunOptions& options, QObject* parent)
  : QObject(parent)
  , Options(options)
  , Manifest(ReadStudyManifest(options.studyFolder))
{
  this->Trials =
    PresentationOrder(this->Manifest, options.participant, StudyConditionOrder(this->Manifest, options.order));
  this->Log = std::make_unique<AnswerLog>(options.studyFolder, options.participant);
  this->First = RecordedTrials(this->Manifest, this->Trials, *this->Log, "'" + options.order + "'");
  this->Answered = this->First;

  const std::filesystem::path folder(options.studyFolder);
  QVector<StudyWindowTrial> shown;
  for (const StudyTrial& t : this->Trials)
  {
    const StudyPair& pair = this->Manifest.pairs[t.pair];
    const auto& images = pair.images[t.condition];
    shown.push_back({ QString::fromStdString(pair.id), QString::fromStdString((folder / images.first).string()),
      QString::fromStdString((folder / images.second).string()), t.part,
      QString::fromStdString(this->Manifest.conditions[t.condition].name) });
  }
  StudyTiming timing;
  timing.presentationS = options.presentationS > 0.0 ? options.presentationS : this->Manifest.presentationS;
  timing.blankS = options.blankS;
  this->Shown = std::make_unique<StudyWindow>(shown, this->First, timing);
  QObject::connect(this->Shown.get(), &StudyWindow::Answered, this, &StudyRun::Record);
  QObject::connect(this->Shown.get(), &StudyWindow::Ended, this,
    [this](bool complete) { Q_EMIT this->Ended(complete && this->Failure.isEmpty()); });
}

StudyRun::~StudyRun()
{
  if (this->Shown)
  {
    QObject::disconnect(this->Shown.get(), nullptr, this, nullptr); // no Ended from a run being destroyed
  }
}

void StudyRun::Start()
{
  this->Shown->ShowOn(this->Options.screen, this->Options.fullScreen);
  this->Shown->Start();
}

std::string StudyRun::LogPath() const
{
  return this->Log->Path();
}

// Called in the window's signal, so the row is on disk before the next pair appears.
void StudyRun::Record(int trial, StudyReply reply, double responseTimeS, double onsetS)
{
  const StudyTrial& t = this->Trials[trial];
  const StudyPair& pair = this->Manifest.pairs[t.pair];
  StudyAnswer answer;
  answer.trial = trial + 1;
  answer.part = t.part;
  answer.condition = this->Manifest.conditions[t.condition].name;
  answer.pair = pair.id;
  answer.set = pair.set;
  answer.truth = pair.truth;
  answer.response = ResponseOf(reply);
  answer.responseTimeS = responseTimeS;
  answer.onsetS = onsetS;
  try
  {
    this->Log->Append(answer);
    this->Answered = trial + 1;
  }
  catch (const std::exception& e)
  {
    this->Failure = QString::fromStdString(e.what()); // no further pair without its answer kept
    this->Shown->close();
  }
}

} // namespace neuroglow
