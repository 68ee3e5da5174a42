// The worker process the DICOM decode runs in: one child serves request after request; a
// request that throws, aborts or hangs is told apart, and the next request gets a new child.
#include "ChildProcessWorker.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

using namespace neuroglow;
using Outcome = ChildProcessWorker::Reply::Outcome;

namespace
{
std::vector<char> Bytes(const std::string& text)
{
  return { text.begin(), text.end() };
}

std::string Text(const std::vector<char>& bytes)
{
  return { bytes.begin(), bytes.end() };
}

// Requests: "abort", "hang", "throw", "pid", "fd N" (is descriptor N open?), else the request
// reversed.
std::vector<char> Work(const std::vector<char>& request)
{
  const std::string text = Text(request);
  if (text == "abort")
  {
    std::abort();
  }
  if (text == "hang")
  {
    std::this_thread::sleep_for(std::chrono::seconds(30));
  }
  if (text == "throw")
  {
    throw std::runtime_error("refused: not an image");
  }
  if (text == "pid")
  {
    return Bytes(std::to_string(getpid()));
  }
  if (text.rfind("fd ", 0) == 0)
  {
    return Bytes(fcntl(std::stoi(text.substr(3)), F_GETFD) >= 0 ? "open" : "closed");
  }
  return { request.rbegin(), request.rend() };
}
} // namespace

TEST(ChildProcessWorker, ServesRequestAfterRequestInOneChildProcess)
{
  ChildProcessWorker worker(Work);
  EXPECT_EQ(worker.ChildPid(), -1) << "no child before the first request";
  const ChildProcessWorker::Reply first = worker.Run(Bytes("pid"), 10.0);
  ASSERT_EQ(first.outcome, Outcome::Completed);
  const pid_t child = std::stoi(Text(first.bytes));
  EXPECT_NE(child, getpid()) << "the work runs in another process";
  EXPECT_EQ(child, worker.ChildPid());
  // A request and a reply far larger than a socket's buffer (24 MB each way).
  std::vector<char> large(24 << 20);
  for (std::size_t n = 0; n < large.size(); ++n)
  {
    large[n] = static_cast<char>(n * 2654435761u >> 13);
  }
  const ChildProcessWorker::Reply reversed = worker.Run(large, 10.0);
  ASSERT_EQ(reversed.outcome, Outcome::Completed);
  EXPECT_TRUE(std::equal(reversed.bytes.begin(), reversed.bytes.end(), large.rbegin(), large.rend()));
  const ChildProcessWorker::Reply empty = worker.Run({}, 10.0);
  EXPECT_EQ(empty.outcome, Outcome::Completed);
  EXPECT_TRUE(empty.bytes.empty());
  EXPECT_EQ(Text(worker.Run(Bytes("pid"), 10.0).bytes), std::to_string(child)) << "still the same child";
}

TEST(ChildProcessWorker, PassesOnWhatTheWorkThrewAndKeepsItsChild)
{
  ChildProcessWorker worker(Work);
  const pid_t child = worker.Run(Bytes("x"), 10.0).outcome == Outcome::Completed ? worker.ChildPid() : -1;
  ASSERT_GT(child, 0);
  const ChildProcessWorker::Reply threw = worker.Run(Bytes("throw"), 10.0);
  EXPECT_EQ(threw.outcome, Outcome::Threw);
  EXPECT_EQ(threw.message, "refused: not an image");
  EXPECT_EQ(worker.ChildPid(), child);
}

TEST(ChildProcessWorker, ReportsAnAbortWithItsSignalAndStartsANewChildForTheNextRequest)
{
  ChildProcessWorker worker(Work);
  ASSERT_EQ(worker.Run(Bytes("x"), 10.0).outcome, Outcome::Completed);
  const pid_t first = worker.ChildPid();
  const ChildProcessWorker::Reply aborted = worker.Run(Bytes("abort"), 10.0);
  EXPECT_EQ(aborted.outcome, Outcome::Died);
  EXPECT_EQ(aborted.signal, SIGABRT);
  EXPECT_EQ(worker.ChildPid(), -1);
  EXPECT_EQ(waitpid(first, nullptr, WNOHANG), -1) << "the dead child was reaped (no zombie)";
  const ChildProcessWorker::Reply next = worker.Run(Bytes("abc"), 10.0);
  EXPECT_EQ(next.outcome, Outcome::Completed);
  EXPECT_EQ(Text(next.bytes), "cba");
  EXPECT_GT(worker.ChildPid(), 0);
  EXPECT_NE(worker.ChildPid(), first);
}

TEST(ChildProcessWorker, KillsAChildThatRunsPastTheTimeLimitAndGoesOn)
{
  ChildProcessWorker worker(Work);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(worker.Run(Bytes("hang"), 0.5).outcome, Outcome::TimedOut);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5)) << "the hung child is killed";
  EXPECT_EQ(worker.ChildPid(), -1);
  EXPECT_EQ(Text(worker.Run(Bytes("ok"), 10.0).bytes), "ko");
}

// A child killed from outside between requests (an operator's kill, the OOM killer) is not
// the next request's fault: that request is served by a new child.
TEST(ChildProcessWorker, ReplacesAChildKilledBetweenRequestsWithoutBlamingTheNextRequest)
{
  ChildProcessWorker worker(Work);
  ASSERT_EQ(worker.Run(Bytes("x"), 10.0).outcome, Outcome::Completed);
  const pid_t first = worker.ChildPid();
  ASSERT_EQ(kill(first, SIGKILL), 0);
  siginfo_t dead{};
  ASSERT_EQ(
    waitid(P_PID, static_cast<id_t>(first), &dead, WEXITED | WNOWAIT), 0); // dead (not reaped) before the request goes
  const ChildProcessWorker::Reply reply = worker.Run(Bytes("abc"), 10.0);
  EXPECT_EQ(reply.outcome, Outcome::Completed);
  EXPECT_EQ(Text(reply.bytes), "cba");
  EXPECT_NE(worker.ChildPid(), first);
}

// The child keeps none of the parent's descriptors but its socket (a listening IGTL socket or
// an open recording must not live on in it), and it ends with its owner.
TEST(ChildProcessWorker, KeepsNoneOfTheParentsDescriptorsAndEndsWithItsOwner)
{
  int pipeEnds[2];
  ASSERT_EQ(pipe(pipeEnds), 0);
  // Above 3, where the child keeps its socket.
  const int ends[2] = { fcntl(pipeEnds[0], F_DUPFD, 50), fcntl(pipeEnds[1], F_DUPFD, 50) };
  close(pipeEnds[0]);
  close(pipeEnds[1]);
  ASSERT_GE(ends[0], 50);
  ASSERT_GE(ends[1], 50);
  pid_t child = -1;
  {
    ChildProcessWorker worker(Work);
    EXPECT_EQ(Text(worker.Run(Bytes("fd " + std::to_string(ends[0])), 10.0).bytes), "closed");
    EXPECT_EQ(Text(worker.Run(Bytes("fd " + std::to_string(ends[1])), 10.0).bytes), "closed");
    EXPECT_EQ(Text(worker.Run(Bytes("fd 3"), 10.0).bytes), "open") << "its socket";
    child = worker.ChildPid();
  }
  EXPECT_EQ(kill(child, 0), -1) << "the child is gone once its worker is";
  close(ends[0]);
  close(ends[1]);
}
