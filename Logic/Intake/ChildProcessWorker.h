#pragma once
// Runs a piece of work on requests in a child process that is kept alive from one request to
// the next, so that a request that would end the process ends only the child. Debian's GDCM
// 3.0 has its assertions compiled in, and an assert in its parser aborts whatever process it
// runs in: fuzzing found one such DICOM file after another. Decoding in the worker means a
// file that aborts costs that file, not the session, and costs no fork per file: the child
// is forked once, and again only after one has died or been killed.
//
// The child is forked from the calling process on the first request (so it has the work's
// code and state as they were then). It keeps only its socket of the parent's descriptors,
// ignores the terminal's and the host's stop signals (it ends when the parent closes the
// socket or dies: it reads end-of-file) and its stderr goes to /dev/null (an assert's message:
// the caller says what happened, in one line). Requests and replies are length-prefixed byte
// strings on a Unix stream socket pair. One request at a time (Run locks).

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace neuroglow
{

class ChildProcessWorker
{
public:
  /// The work runs in the child on each request's bytes; it may throw (the what() reaches the
  /// parent as Threw).
  using Work = std::function<std::vector<char>(const std::vector<char>& request)>;

  struct Reply
  {
    enum class Outcome
    {
      Completed,  // the work returned `bytes`
      Threw,      // the work threw; `message` is its what()
      Died,       // the child ended while on this request (killed by `signal`, or exited)
      TimedOut,   // the child ran past the time limit on this request (it is killed)
      Unavailable // no child could be started, or none would take the request
    };
    Outcome outcome = Outcome::Unavailable;
    std::vector<char> bytes;
    std::string message;
    int signal = 0;
  };

  explicit ChildProcessWorker(Work work);
  /// Closes the socket and kills and reaps the child.
  ~ChildProcessWorker();
  ChildProcessWorker(const ChildProcessWorker&) = delete;
  ChildProcessWorker& operator=(const ChildProcessWorker&) = delete;

  /// Hands `request` to the child (starting one if none is running) and waits up to
  /// `timeoutS` seconds for its reply. A child found gone before it took the request (killed
  /// from outside between requests) is replaced and the request sent again, once.
  Reply Run(const std::vector<char>& request, double timeoutS);

  /// The running child's process id, or -1 when none is running.
  pid_t ChildPid() const;

private:
  bool Start();
  void Stop(); // kills and reaps the child, if any
  /// Waits for the reply to the request the child has taken.
  Reply ReadReply(std::chrono::steady_clock::time_point deadline);
  /// The child ended on a request: closes its socket and reaps it; returns the signal that
  /// ended it (0 when it exited, or when the signal is unknown).
  int ReapDeadChild();

  const Work Task;
  mutable std::mutex Lock;
  pid_t Child = -1;
  int Socket = -1; // the parent's end
};

} // namespace neuroglow
