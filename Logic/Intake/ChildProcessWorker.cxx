#include "ChildProcessWorker.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <thread>

namespace neuroglow
{

namespace
{
using Clock = std::chrono::steady_clock;

enum class Io
{
  Done,
  Closed, // the other end is gone (end of file, reset, broken pipe)
  TimedOut
};

// Milliseconds poll() may wait before `deadline` (-1: no deadline).
int PollTimeout(Clock::time_point deadline)
{
  if (deadline == Clock::time_point::max())
  {
    return -1;
  }
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return static_cast<int>(std::max<long long>(0, std::min<long long>(left, 60000)));
}

// Moves all `size` bytes in one direction, waiting at most until `deadline`.
Io Transfer(int fd, char* data, std::size_t size, bool sending, Clock::time_point deadline)
{
  while (size > 0)
  {
    pollfd p{ fd, static_cast<short>(sending ? POLLOUT : POLLIN), 0 };
    const int ready = poll(&p, 1, PollTimeout(deadline));
    if (ready < 0 && errno == EINTR)
    {
      continue;
    }
    if (ready < 0)
    {
      return Io::Closed;
    }
    if (ready == 0)
    {
      if (Clock::now() >= deadline)
      {
        return Io::TimedOut;
      }
      continue;
    }
    const ssize_t moved =
      sending ? send(fd, data, size, MSG_NOSIGNAL | MSG_DONTWAIT) : recv(fd, data, size, MSG_DONTWAIT);
    if (moved < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK))
    {
      continue;
    }
    if (moved <= 0)
    {
      return Io::Closed;
    }
    data += moved;
    size -= static_cast<std::size_t>(moved);
  }
  return Io::Done;
}

Io Send(int fd, const void* data, std::size_t size, Clock::time_point deadline)
{
  return Transfer(fd, const_cast<char*>(static_cast<const char*>(data)), size, true, deadline);
}

Io Receive(int fd, void* data, std::size_t size, Clock::time_point deadline)
{
  return Transfer(fd, static_cast<char*>(data), size, false, deadline);
}

// A request on the socket: its length (8 bytes, the host's order), then its bytes.
Io SendRequest(int fd, const std::vector<char>& request, Clock::time_point deadline)
{
  const std::uint64_t size = request.size();
  const Io sent = Send(fd, &size, sizeof size, deadline);
  return sent == Io::Done ? Send(fd, request.data(), request.size(), deadline) : sent;
}

// The child's life: request after request until the parent closes its end. Never returns.
[[noreturn]] void Serve(int fd, const ChildProcessWorker::Work& work)
{
  const auto never = Clock::time_point::max();
  for (;;)
  {
    std::uint64_t size = 0;
    if (Receive(fd, &size, sizeof size, never) != Io::Done)
    {
      _exit(0);
    }
    std::vector<char> request(size);
    if (Receive(fd, request.data(), request.size(), never) != Io::Done)
    {
      _exit(0);
    }
    std::uint8_t threw = 0;
    std::vector<char> reply;
    try
    {
      reply = work(request);
    }
    catch (const std::exception& e)
    {
      threw = 1;
      reply.assign(e.what(), e.what() + std::strlen(e.what()));
    }
    catch (...)
    {
      threw = 1;
      const std::string what = "an exception that is not a std::exception";
      reply.assign(what.begin(), what.end());
    }
    char header[1 + sizeof(std::uint64_t)];
    header[0] = static_cast<char>(threw);
    const std::uint64_t length = reply.size();
    std::memcpy(header + 1, &length, sizeof length);
    if (Send(fd, header, sizeof header, never) != Io::Done || Send(fd, reply.data(), reply.size(), never) != Io::Done)
    {
      _exit(0);
    }
  }
}

// The child's setup right after fork: its own signal dispositions, stderr to /dev/null, and
// only its socket (as descriptor 3) of the parent's descriptors.
[[noreturn]] void BecomeWorker(int socket, const ChildProcessWorker::Work& work)
{
  // The default action for the fatal signals, so that a sanitizer's or fuzzer's handler does
  // not turn an abort into an exit code the parent would take for a clean end.
  for (const int s : { SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL })
  {
    std::signal(s, SIG_DFL);
  }
  // Ctrl-C at a terminal and a host's stop reach the whole process group: the parent decides
  // what happens, and the worker ends when the parent does (end of file on its socket).
  for (const int s : { SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE })
  {
    std::signal(s, SIG_IGN);
  }
  const int quiet = open("/dev/null", O_WRONLY);
  if (quiet >= 0)
  {
    dup2(quiet, STDERR_FILENO);
  }
  constexpr int kept = 3;
  if (socket != kept && dup2(socket, kept) < 0)
  {
    _exit(0);
  }
  if (close_range(kept + 1, ~0U, 0) != 0)
  {
    for (int fd = kept + 1; fd < 4096; ++fd)
    {
      close(fd);
    }
  }
  Serve(kept, work);
}
} // namespace

ChildProcessWorker::ChildProcessWorker(Work work)
  : Task(std::move(work))
{
}

ChildProcessWorker::~ChildProcessWorker()
{
  const std::lock_guard<std::mutex> hold(this->Lock);
  this->Stop();
}

pid_t ChildProcessWorker::ChildPid() const
{
  const std::lock_guard<std::mutex> hold(this->Lock);
  return this->Child;
}

bool ChildProcessWorker::Start()
{
  int ends[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0)
  {
    return false;
  }
  const pid_t child = fork();
  if (child < 0)
  {
    close(ends[0]);
    close(ends[1]);
    return false;
  }
  if (child == 0)
  {
    close(ends[0]);
    BecomeWorker(ends[1], this->Task);
  }
  close(ends[1]);
  this->Child = child;
  this->Socket = ends[0];
  return true;
}

void ChildProcessWorker::Stop()
{
  if (this->Socket >= 0)
  {
    close(this->Socket);
    this->Socket = -1;
  }
  if (this->Child > 0)
  {
    kill(this->Child, SIGKILL);
    int status = 0;
    while (waitpid(this->Child, &status, 0) < 0 && errno == EINTR)
    {
    }
    this->Child = -1;
  }
}

ChildProcessWorker::Reply ChildProcessWorker::Run(const std::vector<char>& request, double timeoutS)
{
  const std::lock_guard<std::mutex> hold(this->Lock);
  Reply reply;
  const auto deadline =
    Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeoutS));
  for (int attempt = 0;; ++attempt)
  {
    if (this->Child < 0 && !this->Start())
    {
      return reply; // Unavailable: no child could be made
    }
    const Io sent = SendRequest(this->Socket, request, deadline);
    if (sent == Io::Done)
    {
      return this->ReadReply(deadline);
    }
    this->Stop();
    if (sent == Io::TimedOut)
    {
      // An idle child is always reading: the time went on moving the request itself.
      reply.outcome = Reply::Outcome::TimedOut;
      return reply;
    }
    // The child takes a request whole before it works on it: one that will not take it was
    // gone before this request (killed from outside). Not the request's fault: once more.
    if (attempt == 1)
    {
      return reply; // Unavailable
    }
  }
}

ChildProcessWorker::Reply ChildProcessWorker::ReadReply(std::chrono::steady_clock::time_point deadline)
{
  Reply reply;
  char header[1 + sizeof(std::uint64_t)]; // threw (0 or 1), then the reply's length
  Io received = Receive(this->Socket, header, sizeof header, deadline);
  std::uint64_t length = 0;
  if (received == Io::Done)
  {
    std::memcpy(&length, header + 1, sizeof length);
    reply.bytes.resize(length);
    received = Receive(this->Socket, reply.bytes.data(), reply.bytes.size(), deadline);
  }
  if (received == Io::TimedOut)
  {
    this->Stop();
    reply.outcome = Reply::Outcome::TimedOut;
    reply.bytes.clear();
    return reply;
  }
  if (received == Io::Closed)
  {
    reply.outcome = Reply::Outcome::Died;
    reply.bytes.clear();
    reply.signal = this->ReapDeadChild();
    return reply;
  }
  if (header[0] != 0)
  {
    reply.outcome = Reply::Outcome::Threw;
    reply.message.assign(reply.bytes.begin(), reply.bytes.end());
    reply.bytes.clear();
  }
  else
  {
    reply.outcome = Reply::Outcome::Completed;
  }
  return reply;
}

int ChildProcessWorker::ReapDeadChild()
{
  // Ended while on a request: how, from its exit status (reaped within a second, else
  // killed; a host that reaps children itself leaves the signal unknown).
  close(this->Socket);
  this->Socket = -1;
  int status = 0, endedBy = 0;
  pid_t done = 0;
  for (int wait = 0; wait < 1000 && (done = waitpid(this->Child, &status, WNOHANG)) == 0; ++wait)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (done == this->Child && WIFSIGNALED(status))
  {
    endedBy = WTERMSIG(status);
  }
  if (done == 0)
  {
    kill(this->Child, SIGKILL);
    waitpid(this->Child, &status, 0);
  }
  this->Child = -1;
  return endedBy;
}

} // namespace neuroglow
