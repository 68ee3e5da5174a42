#pragma once
// Runs a piece of work in a forked child process first, to learn whether it would end the
// process. Debian's GDCM 3.0 has its assertions compiled in, and an assert in its parser
// aborts whatever process it runs in: fuzzing found one such file after another. Trying the
// decode in a child first means a file that would abort costs that file, not the session.
// The child only runs the work and leaves with _exit; nothing it does reaches the parent.

#include <functional>

namespace neuroglow
{

struct ChildProcessTrial
{
  enum class Outcome
  {
    Completed, // the work returned (or threw) in the child: safe to do here
    Died,      // the child was killed by a signal or did not exit cleanly
    Undecided  // no child could be made or waited for, or it ran past the time limit
  };
  Outcome outcome = Outcome::Undecided;
  int signal = 0; // when Died by a signal
};

/// Forks, runs `work` in the child with the default action for the fatal signals (so that
/// sanitizer or fuzzer handlers do not turn an abort into an exit code), and waits up to
/// `timeoutS` seconds (then kills it: Undecided).
ChildProcessTrial TryInChildProcess(const std::function<void()>& work, double timeoutS);

} // namespace neuroglow
