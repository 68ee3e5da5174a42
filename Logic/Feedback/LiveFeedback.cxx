#include "LiveFeedback.h"

#include "InputError.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace neuroglow
{

LiveFeedback::LiveFeedback(FeedbackSignal signal, std::unique_ptr<FeedbackSender> sender, const std::string& record,
  std::string run, Clock::time_point started, double trSeconds)
  : Values(std::move(signal))
  , Sender(std::move(sender))
  , Run(std::move(run))
  , Started(started)
  , TrSeconds(trSeconds)
{
  this->Record = std::fopen(record.c_str(), "a");
  if (!this->Record)
  {
    throw InputError("feedback: cannot write " + record + " (" + std::strerror(errno) + ")");
  }
}

LiveFeedback::~LiveFeedback()
{
  std::fclose(this->Record);
}

double LiveFeedback::Seconds(Clock::time_point t) const
{
  return std::chrono::duration<double>(t - this->Started).count();
}

void LiveFeedback::UseSham(const std::string& feedbackJsonl)
{
  std::ifstream in(feedbackJsonl);
  if (!in)
  {
    throw InputError("feedback: sham values " + feedbackJsonl + " cannot be read");
  }
  std::map<long, double> values;
  std::string line;
  long lineNumber = 0;
  while (std::getline(in, line))
  {
    ++lineNumber;
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("index") || !j.contains("value") || !j["index"].is_number_integer())
    {
      throw InputError(
        "feedback: sham values " + feedbackJsonl + ", line " + std::to_string(lineNumber) + ": not a feedback line");
    }
    if (j["value"].is_number())
    {
      values[j["index"].get<long>()] = j["value"].get<double>();
    }
  }
  if (values.empty())
  {
    throw InputError("feedback: sham values " + feedbackJsonl + " hold no value");
  }
  this->Sham = std::move(values);
}

FeedbackValue LiveFeedback::Send(const FeedbackValue& sent, double arrivalS)
{
  FeedbackValue value = sent;
  if (!this->Sham.empty())
  {
    auto at = this->Sham.upper_bound(value.index);
    value.value = at == this->Sham.begin() ? this->Sham.begin()->second : std::prev(at)->second;
    value.flags.emplace_back("sham");
  }
  const double sentS = this->Seconds(Clock::now());
  const double unixS = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  value.arrivalS = arrivalS;
  value.sentS = sentS;
  const std::string line = FeedbackJsonLine(value, this->Run, arrivalS, sentS, unixS);
  if (this->Sender)
  {
    this->Sender->Send(line);
  }
  // The record is for the analysis after the session: flushed per line, so that a crash
  // keeps every value sent.
  std::fprintf(this->Record, "%s\n", line.c_str());
  std::fflush(this->Record);
  this->LastSent = sentS;
  this->NextIndex = value.index + 1;
  return value;
}

void LiveFeedback::SendMissingBefore(long index)
{
  for (long k = this->NextIndex < 0 ? index : this->NextIndex; k < index; ++k)
  {
    this->Send(this->Values.Missing(k, k * this->TrSeconds), std::numeric_limits<double>::quiet_NaN());
  }
}

FeedbackValue LiveFeedback::Deliver(const FeedbackInput& volume, Clock::time_point arrival)
{
  this->SendMissingBefore(volume.index);
  return this->Send(this->Values.Next(volume), this->Seconds(arrival));
}

FeedbackValue LiveFeedback::DeliverUnusable(long index, double acquisitionS, Clock::time_point arrival)
{
  this->SendMissingBefore(index);
  return this->Send(this->Values.Missing(index, acquisitionS, "unusable"), this->Seconds(arrival));
}

std::vector<std::string> LiveFeedback::TakeProblems()
{
  return this->Sender ? this->Sender->TakeProblems() : std::vector<std::string>{};
}

std::string LiveFeedback::Destination() const
{
  return this->Sender ? this->Sender->Describe() : std::string();
}

} // namespace neuroglow
