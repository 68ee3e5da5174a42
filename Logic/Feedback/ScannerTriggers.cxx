#include "ScannerTriggers.h"

#include "InputError.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace neuroglow
{
namespace
{
constexpr int PollMs = 50; // how soon Stop() is noticed
} // namespace

ScannerTriggers::~ScannerTriggers()
{
  this->Stop();
}

void ScannerTriggers::Pulse(Clock::time_point when)
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->Pulses.push_back(when);
}

std::optional<ScannerTriggers::Clock::time_point> ScannerTriggers::PulseTime(long n) const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  if (n < 0 || n >= static_cast<long>(this->Pulses.size()))
  {
    return std::nullopt;
  }
  return this->Pulses[static_cast<std::size_t>(n)];
}

long ScannerTriggers::Count() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return static_cast<long>(this->Pulses.size());
}

void ScannerTriggers::Listen(const std::string& device, char pulseByte)
{
  this->Stop();
  const int fd = open(device.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
  {
    throw InputError("trigger " + device + ": cannot be opened (" + std::strerror(errno) + ")");
  }
  termios mode{};
  if (isatty(fd) && tcgetattr(fd, &mode) == 0)
  {
    cfmakeraw(&mode); // bytes as they come: no line buffering, no echo
    tcsetattr(fd, TCSANOW, &mode);
  }
  this->Listening = true;
  this->Reader = std::thread([this, fd, pulseByte] { this->Read(fd, pulseByte); });
}

void ScannerTriggers::Read(int fd, char pulseByte)
{
  char bytes[64];
  while (this->Listening)
  {
    pollfd p{ fd, POLLIN, 0 };
    if (poll(&p, 1, PollMs) <= 0)
    {
      continue;
    }
    const auto when = Clock::now(); // the pulse's time is when its byte is readable
    const ssize_t n = read(fd, bytes, sizeof(bytes));
    if (n <= 0)
    {
      if (n == 0 || (errno != EAGAIN && errno != EINTR))
      {
        break; // the device went away; pulses already read are kept
      }
      continue;
    }
    for (ssize_t b = 0; b < n; ++b)
    {
      if (bytes[b] == pulseByte)
      {
        this->Pulse(when);
      }
    }
  }
  close(fd);
}

void ScannerTriggers::Stop()
{
  this->Listening = false;
  if (this->Reader.joinable())
  {
    this->Reader.join();
  }
}

} // namespace neuroglow
