#include "Interruption.h"

#include <atomic>
#include <csignal>

namespace neuroglow::cli
{
namespace
{
std::atomic<bool> Arrived{ false };

extern "C" void OnInterruption(int)
{
  Arrived = true;
}
} // namespace

void CatchInterruptions()
{
  std::signal(SIGINT, OnInterruption);
  std::signal(SIGTERM, OnInterruption);
}

bool Interrupted()
{
  return Arrived;
}

} // namespace neuroglow::cli
