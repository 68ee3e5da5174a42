#pragma once
// A session's neurofeedback, volume by volume: the value computed (FeedbackSignal), sent
// (FeedbackSender; none for a session that only records and shows it) and recorded as sent
// in OUT/feedback.jsonl. A gap in the acquisition indices (a volume the scanner never
// delivered) is sent as "missing" values first, so the stimulus program gets every index once,
// in order, whatever happens to the volumes.
// Sham feedback (the control condition of a neurofeedback study) shows the subject another
// session's values, index by index, from its feedback.jsonl: the line sent carries that value
// and the flag "sham"; its raw and target fields stay this subject's own, for the analysis.

#include "FeedbackSender.h"
#include "FeedbackSignal.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace neuroglow
{

class LiveFeedback
{
public:
  using Clock = std::chrono::steady_clock;

  /// `record`: the feedback.jsonl path (appended to); `run`: the name the lines carry;
  /// `started`: the session's clock zero; TR in s (the acquisition time of a missing index).
  /// Throws InputError when the record cannot be opened.
  LiveFeedback(FeedbackSignal signal, std::unique_ptr<FeedbackSender> sender, const std::string& record,
    std::string run, Clock::time_point started, double trSeconds);
  ~LiveFeedback();
  LiveFeedback(const LiveFeedback&) = delete;
  LiveFeedback& operator=(const LiveFeedback&) = delete;

  /// A processed volume: its value, after any missing ones before it. Returns what was sent.
  FeedbackValue Deliver(const FeedbackInput& volume, Clock::time_point arrival);
  /// A volume that arrived but could not be processed: the held value, flagged "unusable".
  FeedbackValue DeliverUnusable(long index, double acquisitionS, Clock::time_point arrival);

  /// Shows the values of the session recorded in `feedbackJsonl` instead (its last value for
  /// indices past its end). Throws InputError when it cannot be read or holds no value.
  void UseSham(const std::string& feedbackJsonl);

  FeedbackSignal& Signal() { return this->Values; }
  /// The sender's problems since the last call, for the session log.
  std::vector<std::string> TakeProblems();
  /// The sender's address ("" without one).
  std::string Destination() const;
  /// When the last value went out (s on the session's clock).
  double LastSentS() const { return this->LastSent; }

private:
  void SendMissingBefore(long index);
  FeedbackValue Send(const FeedbackValue& value, double arrivalS); // returns what was sent
  double Seconds(Clock::time_point t) const;

  FeedbackSignal Values;
  std::unique_ptr<FeedbackSender> Sender;
  std::FILE* Record = nullptr;
  std::string Run;
  Clock::time_point Started;
  double TrSeconds;
  long NextIndex = -1;         // the index expected next (-1 before the first)
  std::map<long, double> Sham; // index -> the value shown instead
  double LastSent = 0.0;
};

} // namespace neuroglow
