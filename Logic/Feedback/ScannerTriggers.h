#pragma once
// The scanner's trigger pulses: the moment each acquisition began, as the scanner itself says
// (a USB trigger box types "5" at every TR; a serial trigger line sends a byte), so that the
// latency of a value can be counted from the acquisition, not only from its file's arrival.
// Pulse n (from 0) belongs to the run's acquisition n: the first pulse starts the run.
// Sources: Pulse() (the GUI's key press), or a serial device read on this object's own thread
// (Listen). Times are steady-clock points, the session's clock.

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace neuroglow
{

class ScannerTriggers
{
public:
  using Clock = std::chrono::steady_clock;

  ScannerTriggers() = default;
  ~ScannerTriggers();
  ScannerTriggers(const ScannerTriggers&) = delete;
  ScannerTriggers& operator=(const ScannerTriggers&) = delete;

  /// One pulse, now or at `when`.
  void Pulse(Clock::time_point when = Clock::now());
  /// Reads pulses from a serial device (a tty, or a pseudo-terminal in tests): each `pulseByte`
  /// received is one pulse, other bytes are ignored. The line is put in raw mode; its speed
  /// is left as it is (trigger boxes send at whatever rate, one byte per pulse). Throws
  /// InputError when the device cannot be opened.
  void Listen(const std::string& device, char pulseByte = '5');
  /// Stops listening (idempotent).
  void Stop();

  /// Pulse n's time, when it has come.
  std::optional<Clock::time_point> PulseTime(long n) const;
  long Count() const;

private:
  void Read(int fd, char pulseByte);

  mutable std::mutex Mutex;
  std::vector<Clock::time_point> Pulses;
  std::atomic<bool> Listening{ false };
  std::thread Reader;
};

} // namespace neuroglow
