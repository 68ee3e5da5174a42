// The feedback value against values computed here by hand from its definition.
#include "FeedbackSignal.h"

#include "TestData.h"

#include <gtest/gtest.h>

#include <cmath>

namespace neuroglow
{
namespace
{
constexpr double Tr = 2.0; // s

// Two voxels: 0 is the target, 1 the reference.
RegionOfInterest Voxel(std::size_t v)
{
  return RegionOfInterest{ "voxel " + std::to_string(v), { v } };
}

FeedbackInput Input(long index, const std::vector<float>& voxels, double fd = 0.0)
{
  FeedbackInput in;
  in.index = index;
  in.acquisitionS = index * Tr;
  in.voxels = voxels.data();
  in.fdMm = fd;
  return in;
}

// The signal a block design gives: 100 + 2 x the expected response.
float Bold(const TaskDesign& design, double t)
{
  return static_cast<float>(100.0 + 2.0 * design.ContrastResponse({ 1.0 }, t));
}
} // namespace

TEST(FeedbackSignal, PercentSignalChangeIsAgainstTheLastRestBlock)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false)); // rest first
  FeedbackSignal feedback({}, design, {}, Voxel(0));
  std::vector<double> restSum(1, 0.0);
  double blockSum = 0.0;
  long blockCount = 0;
  bool wasRest = false;
  double lastBaseline = std::nan("");
  for (long a = 0; a < 60; ++a)
  {
    const double t = a * Tr;
    const std::vector<float> v{ Bold(design, t), 0.0f };
    const FeedbackValue value = feedback.Next(Input(a, v));
    // By hand: rest = no task and the response below 0.1; the baseline is the running rest
    // block's mean during rest, the last complete one's after.
    const bool rest = !design.IsTask({ 1.0 }, t) && std::abs(design.ContrastResponse({ 1.0 }, t)) < 0.1;
    EXPECT_EQ(feedback.IsRest(t), rest);
    if (rest)
    {
      if (!wasRest)
      {
        blockSum = 0.0;
        blockCount = 0;
      }
      blockSum += v[0];
      ++blockCount;
      lastBaseline = blockSum / blockCount;
    }
    wasRest = rest;
    ASSERT_TRUE(std::isfinite(lastBaseline)) << a; // the run starts at rest
    EXPECT_NEAR(value.value, 100.0 * (v[0] - lastBaseline) / lastBaseline, 1e-9) << a;
    EXPECT_TRUE(value.flags.empty()) << a;
  }
  // In the middle of a task block the value is about the 2% the signal carries (the baseline
  // holds part of the HRF's undershoot, which makes it a little more).
  const std::vector<float> plateau{ Bold(design, 38.0), 0.0f };
  const double plateauValue = feedback.Next(Input(19, plateau)).value;
  EXPECT_NEAR(plateauValue, 100.0 * (plateau[0] - lastBaseline) / lastBaseline, 1e-9);
  EXPECT_NEAR(plateauValue, 2.0, 0.4);
}

TEST(FeedbackSignal, HoldsAndFlagsHighMotionSpikesAndMissingVolumes)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  FeedbackSettings settings;
  settings.fdLimitMm = 0.5;
  FeedbackSignal feedback(settings, design, {}, Voxel(0));
  for (long a = 0; a < 10; ++a) // rest, 100
  {
    feedback.Next(Input(a, { 100.0f, 0.0f }));
  }
  const FeedbackValue task = feedback.Next(Input(14, { 103.0f, 0.0f }));
  EXPECT_NEAR(task.value, 3.0, 1e-9);
  const FeedbackValue moved = feedback.Next(Input(15, { 150.0f, 0.0f }, 0.8));
  EXPECT_EQ(moved.value, task.value);
  EXPECT_EQ(moved.flags, std::vector<std::string>{ "censored" });
  EXPECT_TRUE(std::isnan(moved.raw));
  FeedbackInput spike = Input(16, { 0.0f, 0.0f });
  std::vector<float> spiked{ 500.0f, 0.0f };
  spike.voxels = spiked.data();
  spike.spike = true;
  EXPECT_EQ(feedback.Next(spike).flags, std::vector<std::string>{ "spike" });
  const FeedbackValue missing = feedback.Missing(17, 34.0);
  EXPECT_EQ(missing.flags, std::vector<std::string>{ "missing" });
  EXPECT_EQ(missing.value, task.value);
  EXPECT_EQ(missing.index, 17);
}

TEST(FeedbackSignal, CensoredRestVolumesStayOutOfTheBaseline)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  FeedbackSettings settings;
  settings.fdLimitMm = 0.5;
  FeedbackSignal feedback(settings, design, {}, Voxel(0));
  feedback.Next(Input(0, { 100.0f, 0.0f }));
  feedback.Next(Input(1, { 300.0f, 0.0f }, 2.0)); // would double the baseline
  EXPECT_NEAR(feedback.Next(Input(2, { 102.0f, 0.0f })).value, 100.0 * (102.0 - 101.0) / 101.0, 1e-9);
}

TEST(FeedbackSignal, DifferenceCancelsWhatBothRegionsShare)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  FeedbackSettings settings;
  settings.kind = FeedbackKind::Difference;
  FeedbackSignal feedback(settings, design, {}, Voxel(0), Voxel(1));
  for (long a = 0; a < 30; ++a)
  {
    const double t = a * Tr;
    const float global = static_cast<float>(5.0 * std::sin(0.7 * a)); // shared drift, % of 100
    const FeedbackValue v = feedback.Next(Input(a, { Bold(design, t) + global, 100.0f + global }));
    if (a == 19) // task plateau: 2% in the target, the shared part gone to first order
    {
      EXPECT_NEAR(v.value, 2.0, 0.3);
    }
  }
  EXPECT_NE(testing::InputErrorOf([&] { FeedbackSignal(settings, design, {}, Voxel(0)); }).find("reference"),
    std::string::npos);
}

TEST(FeedbackSignal, SmoothsExponentiallyOrByKalmanAndClamps)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  FeedbackSettings ema;
  ema.smoothing = FeedbackSmoothing::Exponential;
  ema.smoothingParameter = 0.25;
  ema.clampHigh = 1.5;
  FeedbackSignal smooth(ema, design, {}, Voxel(0));
  smooth.Next(Input(0, { 100.0f, 0.0f })); // baseline 100, value 0
  const FeedbackValue a = smooth.Next(Input(12, { 104.0f, 0.0f }));
  EXPECT_NEAR(a.value, 0.25 * 4.0, 1e-9);
  const FeedbackValue b = smooth.Next(Input(13, { 104.0f, 0.0f }));
  EXPECT_EQ(b.value, 1.5); // 1 + 0.25 (4 - 1) = 1.75, clamped
  EXPECT_EQ(b.flags, std::vector<std::string>{ "clamped" });
  EXPECT_NEAR(b.raw, 4.0, 1e-9);

  FeedbackSettings kalman;
  kalman.smoothing = FeedbackSmoothing::Kalman;
  kalman.smoothingParameter = 1.0;
  FeedbackSignal filtered(kalman, design, {}, Voxel(0));
  filtered.Next(Input(0, { 100.0f, 0.0f })); // state 0, variance 1
  // predicted variance 1 + 1 = 2, gain 2/3: 0 + 2/3 (4 - 0).
  EXPECT_NEAR(filtered.Next(Input(12, { 104.0f, 0.0f })).value, 8.0 / 3.0, 1e-9);
}

TEST(FeedbackSignal, MapMeanSaysWhenTheMapIsLateOrMissing)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false));
  FeedbackSettings settings;
  settings.kind = FeedbackKind::MapMean;
  FeedbackSignal feedback(settings, design, { 1.0 }, RegionOfInterest{ "pair", { 0, 1 } });
  EXPECT_EQ(feedback.Next(Input(0, { 1.0f, 1.0f })).flags, std::vector<std::string>{ "map_pending" });
  Geometry g;
  g.dims = { 2, 1, 1 };
  Volume map(g);
  map.Data() = { 0.2f, 0.6f };
  FeedbackInput in = Input(5, { 1.0f, 1.0f });
  in.map = &map;
  in.mapIndex = 4;
  const FeedbackValue v = feedback.Next(in);
  EXPECT_NEAR(v.value, 0.4, 1e-6);
  EXPECT_EQ(v.flags, std::vector<std::string>{ "map_late" });
}

} // namespace neuroglow

namespace neuroglow
{

TEST(FeedbackSignal, ANewTargetTakesOverWhenTheNextRestBlockBegins)
{
  const TaskDesign design = TaskDesign::Periodic(BlockParadigm::EqualBlocks(40.0, false)); // rest 0-20 s
  FeedbackSignal feedback({}, design, {}, RegionOfInterest{ "first", { 0 } });
  // Voxel 0 at 100, voxel 1 at 200 (+2% during the task).
  const auto at = [&](long a) {
    const bool task = design.IsTask({ 1.0 }, a * 2.0);
    return std::vector<float>{ task ? 102.0f : 100.0f, task ? 204.0f : 200.0f };
  };
  for (long a = 0; a < 12; ++a)
  {
    std::vector<float> v = at(a);
    FeedbackInput in;
    in.index = a;
    in.acquisitionS = 2.0 * a;
    in.voxels = v.data();
    feedback.Next(in);
    if (a == 11) // in the task block: the next target waits for the next rest block
    {
      feedback.SetNextTarget(RegionOfInterest{ "second", { 1 } });
    }
  }
  EXPECT_EQ(feedback.Target().name, "first");
  for (long a = 12; a < 40; ++a)
  {
    std::vector<float> v = at(a);
    FeedbackInput in;
    in.index = a;
    in.acquisitionS = 2.0 * a;
    in.voxels = v.data();
    const FeedbackValue value = feedback.Next(in);
    // Never a mix: PSC of one voxel against its own baseline, 0 at rest or 2% in the task.
    EXPECT_TRUE(std::abs(value.value) < 1e-9 || std::abs(value.value - 2.0) < 1e-9) << a << " " << value.value;
  }
  EXPECT_EQ(feedback.Target().name, "second");
}

} // namespace neuroglow
