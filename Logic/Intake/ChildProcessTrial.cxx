#include "ChildProcessTrial.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <thread>

namespace neuroglow
{

ChildProcessTrial TryInChildProcess(const std::function<void()>& work, double timeoutS)
{
  ChildProcessTrial trial;
  const pid_t child = fork();
  if (child < 0)
  {
    return trial; // Undecided: the caller goes on without the trial
  }
  if (child == 0)
  {
    for (const int s : { SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL })
    {
      std::signal(s, SIG_DFL);
    }
    const int quiet = open("/dev/null", O_WRONLY); // an assert's message: the parent says it
    if (quiet >= 0)
    {
      dup2(quiet, STDERR_FILENO);
    }
    try
    {
      work();
    }
    catch (...)
    {
      // an exception is the work's own clean refusal: the parent will see it again
    }
    _exit(0);
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutS);
  for (;;)
  {
    int status = 0;
    const pid_t done = waitpid(child, &status, WNOHANG);
    if (done == child)
    {
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
      {
        trial.outcome = ChildProcessTrial::Outcome::Completed;
      }
      else
      {
        trial.outcome = ChildProcessTrial::Outcome::Died;
        trial.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
      }
      return trial;
    }
    if (done < 0) // e.g. a host that reaps children itself: no verdict
    {
      return trial;
    }
    if (std::chrono::steady_clock::now() > until)
    {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
      return trial;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

} // namespace neuroglow
