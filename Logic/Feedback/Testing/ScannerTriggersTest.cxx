// Trigger pulses through a real pseudo-terminal, as a serial trigger box would send them.
#include "ScannerTriggers.h"

#include "TestData.h"

#include <pty.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstring>
#include <thread>

namespace neuroglow
{

TEST(ScannerTriggers, CountsEachPulseByteFromASerialLineInOrder)
{
  int controller = -1, device = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&controller, &device, name, nullptr, nullptr), 0);
  ScannerTriggers triggers;
  triggers.Listen(name);
  const auto before = ScannerTriggers::Clock::now();
  for (const char* bytes : { "5", "x5", "55" }) // 'x' is not a pulse
  {
    ASSERT_EQ(write(controller, bytes, std::strlen(bytes)), static_cast<ssize_t>(std::strlen(bytes)));
    std::this_thread::sleep_for(std::chrono::milliseconds(120));
  }
  triggers.Stop();
  ASSERT_EQ(triggers.Count(), 4);
  EXPECT_GE(*triggers.PulseTime(0), before);
  EXPECT_GE(*triggers.PulseTime(1) - *triggers.PulseTime(0), std::chrono::milliseconds(100));
  EXPECT_EQ(*triggers.PulseTime(3), *triggers.PulseTime(2)); // read together
  EXPECT_FALSE(triggers.PulseTime(4));
  close(controller);
  close(device);
}

TEST(ScannerTriggers, TakesKeyPressesAndRefusesAMissingDevice)
{
  ScannerTriggers triggers;
  const auto t = ScannerTriggers::Clock::now();
  triggers.Pulse(t);
  EXPECT_EQ(triggers.PulseTime(0), t);
  EXPECT_NE(testing::InputErrorOf([&] { triggers.Listen("/dev/no-such-trigger"); }).find("cannot be opened"),
    std::string::npos);
}

} // namespace neuroglow
