#pragma once
// Where the feedback values go: the stimulus program (PsychoPy, Presentation, a game) reads
// one JSON object per line, one line per acquisition (FeedbackJsonLine). Two transports:
//  - udp://HOST:PORT  datagrams to HOST:PORT, one line each. HOST must be loopback unless it
//                     is also named in `allow=IP` (values about a patient leave the machine
//                     only when the operator says where to);
//  - tcp://HOST:PORT  a server bound to HOST only (127.0.0.1 by default), as the OpenIGTLink
//                     server: `allow=IP,IP` limits who may connect; every connected client gets
//                     every line from its connection on. A client that does not read is
//                     dropped rather than let it hold the session (sends never block).
// Send never throws and never waits on the network; what went wrong is kept for the session
// log (TakeProblems).

#include "FeedbackSignal.h"
#include "NetworkEndpoint.h"

#include <atomic>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace neuroglow
{

/// The protocol line for one value (no newline): {"run", "index", "acquisition_s", "value",
/// "raw", "target", "reference", "flags", "arrival_s", "sent_s", "sent_unix_s"}; times in s,
/// arrival and sent on the session's clock (from its start), sent_unix_s the wall clock (for
/// a stimulus computer that logs its own). Non-finite numbers are written as null.
std::string FeedbackJsonLine(
  const FeedbackValue& value, const std::string& run, double arrivalS, double sentS, double sentUnixS);

class FeedbackSender
{
public:
  /// Throws InputError on a bad URI (naming it), a non-loopback UDP destination not allowed,
  /// or a TCP port that cannot be bound.
  static std::unique_ptr<FeedbackSender> Open(const std::string& uri);

  virtual ~FeedbackSender() = default;
  FeedbackSender(const FeedbackSender&) = delete;
  FeedbackSender& operator=(const FeedbackSender&) = delete;

  /// Sends one line (a newline is added).
  virtual void Send(const std::string& line) = 0;
  /// The URI with the bound or destination port.
  virtual std::string Describe() const = 0;
  /// The TCP server's bound port (useful with port 0), or the UDP destination port.
  virtual int Port() const = 0;
  /// Problems since the last call (a refused datagram, a dropped or refused client).
  std::vector<std::string> TakeProblems();

protected:
  FeedbackSender() = default;
  void Problem(std::string what);

private:
  std::mutex ProblemsMutex;
  std::vector<std::string> Problems;
};

} // namespace neuroglow
