// Acquisition order, slice assembly and the one-series-one-grid rule, on small synthetic input
// with a controlled clock.
#include "AcquisitionOrder.h"
#include "IntakeFixtures.h"
#include "SeriesGuard.h"
#include "SliceAssembler.h"

#include <gtest/gtest.h>

using namespace neuroglow;
using namespace neuroglow::testing;
using namespace std::chrono_literals;

namespace
{
AcquiredVolume At(long index, SteadyTime arrival, std::string series = "s")
{
  AcquiredVolume v;
  v.index = index;
  v.arrival = arrival;
  v.series = std::move(series);
  v.volume = PatternVolume(4, 4, 3, static_cast<float>(index));
  return v;
}

std::vector<long> Indices(const std::vector<AcquiredVolume>& volumes)
{
  std::vector<long> out;
  for (const auto& v : volumes)
  {
    out.push_back(v.index);
  }
  return out;
}
} // namespace

TEST(AcquisitionOrder, DeliversShuffledArrivalsInAcquisitionOrder)
{
  const SteadyTime t0 = std::chrono::steady_clock::now();
  AcquisitionOrder order(1.0);
  for (const long i : { 3, 1, 2 })
  {
    ASSERT_TRUE(order.Add(At(i, t0)));
  }
  EXPECT_TRUE(order.Ready(t0 + 500ms).empty()); // the first is held: a lower one may come
  ASSERT_TRUE(order.Add(At(0, t0 + 600ms)));
  EXPECT_EQ(Indices(order.Ready(t0 + 1100ms)), (std::vector<long>{ 0, 1, 2, 3 }));
  // Afterwards the next one goes at once, a later one waits for its predecessor.
  ASSERT_TRUE(order.Add(At(5, t0 + 2s)));
  EXPECT_TRUE(order.Ready(t0 + 2s).empty());
  ASSERT_TRUE(order.Add(At(4, t0 + 2100ms)));
  EXPECT_EQ(Indices(order.Ready(t0 + 2100ms)), (std::vector<long>{ 4, 5 }));
}

TEST(AcquisitionOrder, DeclaresAGapAfterTheWaitAndGoesOn)
{
  const SteadyTime t0 = std::chrono::steady_clock::now();
  AcquisitionOrder order(1.0);
  order.Add(At(1, t0));
  ASSERT_EQ(order.Ready(t0 + 1s).size(), 1u);
  order.Add(At(4, t0 + 2s)); // 2 and 3 dropped
  EXPECT_TRUE(order.Ready(t0 + 2500ms).empty());
  const auto ready = order.Ready(t0 + 3s);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].index, 4);
  EXPECT_EQ(ready[0].missingBefore, 2);
  // 3 turns up after all: delivered, flagged late, so that it is still recorded.
  ASSERT_TRUE(order.Add(At(3, t0 + 4s)));
  const auto late = order.Ready(t0 + 4s);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_TRUE(late[0].late);
  EXPECT_EQ(late[0].index, 3);
}

TEST(AcquisitionOrder, RefusesDuplicatesHeldOrDelivered)
{
  const SteadyTime t0 = std::chrono::steady_clock::now();
  AcquisitionOrder order(0.0);
  EXPECT_TRUE(order.Add(At(7, t0)));
  EXPECT_FALSE(order.Add(At(7, t0))); // held
  EXPECT_EQ(order.Ready(t0).size(), 1u);
  EXPECT_FALSE(order.Add(At(7, t0))); // delivered
  EXPECT_TRUE(order.Add(At(8, t0)));
  EXPECT_EQ(Indices(order.Flush()), (std::vector<long>{ 8 }));
}

TEST(AcquisitionOrder, FlushDeliversEverythingHeldWithGapsDeclared)
{
  const SteadyTime t0 = std::chrono::steady_clock::now();
  AcquisitionOrder order(10.0);
  order.Add(At(2, t0));
  order.Add(At(5, t0));
  const auto all = order.Flush();
  EXPECT_EQ(Indices(all), (std::vector<long>{ 2, 5 }));
  EXPECT_EQ(all[1].missingBefore, 2);
}

TEST(SeriesGuard, RefusesAnotherSeriesAndAChangedGrid)
{
  SeriesGuard guard;
  const SteadyTime t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(guard.Refusal(At(0, t0, "a")), "");
  EXPECT_EQ(guard.Refusal(At(1, t0, "a")), "");
  EXPECT_NE(guard.Refusal(At(2, t0, "b")).find("another series"), std::string::npos);
  AcquiredVolume bigger = At(3, t0, "a");
  bigger.volume = PatternVolume(4, 4, 5, 0.0f);
  const std::string reason = guard.Refusal(bigger);
  EXPECT_NE(reason.find("4x4x5"), std::string::npos) << reason;
  EXPECT_NE(reason.find("4x4x3"), std::string::npos) << reason;
}

namespace
{
AcquiredVolume Slice(long acquisition, int k, SteadyTime arrival)
{
  Geometry g;
  g.dims = { 3, 3, 1 };
  g.spacing = { 2.0, 2.0, 3.0 };
  g.origin = { 0.0, 0.0, 3.0 * k };
  AcquiredVolume s;
  s.volume = Volume(g);
  std::fill(s.volume.Data().begin(), s.volume.Data().end(), static_cast<float>(100 * acquisition + k));
  s.index = acquisition;
  s.arrival = arrival;
  return s;
}
} // namespace

TEST(SliceAssembler, BuildsVolumesFromShuffledSlicesWhenTheCountIsKnown)
{
  const SteadyTime t0 = std::chrono::steady_clock::now();
  SliceAssembler assembler(0, 1.0);
  std::vector<std::string> problems;
  for (const int k : { 2, 0, 3 })
  {
    EXPECT_TRUE(assembler.Add(Slice(1, k, t0), 4));
  }
  EXPECT_TRUE(assembler.Complete(t0, problems).empty());
  EXPECT_FALSE(assembler.Add(Slice(1, 2, t0), 4)); // same position twice
  EXPECT_TRUE(assembler.Add(Slice(1, 1, t0), 4));
  const auto volumes = assembler.Complete(t0, problems);
  ASSERT_EQ(volumes.size(), 1u);
  for (int k = 0; k < 4; ++k)
  {
    EXPECT_EQ(volumes[0].volume.At(1, 1, k), 100.0f + k);
  }
  EXPECT_TRUE(problems.empty());
}

TEST(SliceAssembler, LearnsTheSliceCountFromTheFirstVolume)
{
  const SteadyTime t0 = std::chrono::steady_clock::now();
  SliceAssembler assembler(0, 1.0);
  std::vector<std::string> problems;
  for (int k = 0; k < 3; ++k)
  {
    assembler.Add(Slice(1, k, t0), 0);
  }
  assembler.Add(Slice(2, 0, t0 + 500ms), 0);
  EXPECT_TRUE(assembler.Complete(t0 + 600ms, problems).empty()); // the first is not quiet yet
  const auto first = assembler.Complete(t0 + 1100ms, problems);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(assembler.SlicesPerVolume(), 3);
  assembler.Add(Slice(2, 2, t0 + 1200ms), 0);
  assembler.Add(Slice(2, 1, t0 + 1200ms), 0);
  const auto second = assembler.Complete(t0 + 1200ms, problems);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].volume.At(0, 0, 2), 202.0f);
}
