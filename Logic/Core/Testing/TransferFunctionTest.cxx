#include "InputError.h"
#include "TransferFunction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using neuroglow::InputError;
using neuroglow::TransferFunction;

TEST(TransferFunction, InterpolatesRgbAndOpacityPointsLinearly)
{
  const TransferFunction tf = TransferFunction::ParsePreset(R"([{
    "Name": "t", "ColorSpace": "RGB",
    "RGBPoints": [0, 0, 0, 0,  100, 1, 0.5, 0],
    "Points": [0, 0, 0.5, 0,  100, 0.8, 0.5, 0]}])",
    "inline");
  EXPECT_EQ(tf.GetName(), "t");
  const auto c = tf.Color(25.0);
  EXPECT_NEAR(c[0], 0.25, 1e-6);
  EXPECT_NEAR(c[1], 0.125, 1e-6);
  EXPECT_NEAR(c[2], 0.0, 1e-6);
  EXPECT_NEAR(tf.Opacity(50.0), 0.4, 1e-6);
  EXPECT_NEAR(tf.Opacity(-10.0), 0.0, 1e-6); // clamped to the first point
  const auto range = tf.Range();
  EXPECT_DOUBLE_EQ(range[0], 0.0);
  EXPECT_DOUBLE_EQ(range[1], 100.0);
}

TEST(TransferFunction, ExtinctionIsMinusLogTransmissionPerUnitDistance)
{
  const TransferFunction tf = TransferFunction::ParsePreset(R"({
    "RGBPoints": [0, 1, 1, 1,  1, 1, 1, 1],
    "Points": [0, 0.5, 0.5, 0,  1, 0.5, 0.5, 0],
    "ScalarOpacityUnitDistance": 2.0})",
    "inline");
  EXPECT_DOUBLE_EQ(tf.GetUnitDistanceMm(), 2.0);
  EXPECT_NEAR(tf.Extinction(0.5), std::log(2.0) / 2.0, 1e-9);
  // Through one unit distance the transmission is exactly 1 - alpha.
  EXPECT_NEAR(std::exp(-tf.Extinction(0.5) * 2.0), 0.5, 1e-9);
}

TEST(TransferFunction, FullOpacityGivesAFiniteExtinction)
{
  const TransferFunction tf =
    TransferFunction::ParsePreset(R"({"RGBPoints": [0, 1, 1, 1], "Points": [0, 1, 0.5, 0]})", "inline");
  EXPECT_TRUE(std::isfinite(tf.Extinction(0.0)));
  EXPECT_GT(tf.Extinction(0.0), 10.0);
}

TEST(TransferFunction, RefusesMalformedPresetsNamingTheProblem)
{
  const std::pair<const char*, const char*> cases[] = {
    { "not json", "not valid JSON" },
    { "[]", "no preset" },
    { R"({"Points": [0, 1, 0.5, 0]})", "no \"RGBPoints\"" },
    { R"({"RGBPoints": [0, 1, 1]})", "not a multiple of 4" },
    { R"({"RGBPoints": [5, 1, 1, 1, 0, 1, 1, 1]})", "not increasing" },
    { R"({"RGBPoints": [0, 2, 1, 1]})", "[0, 1]" },
    { R"({"RGBPoints": [0, 1, 1, 1], "Points": [0, 1.5, 0.5, 0]})", "[0, 1]" },
    { R"({"RGBPoints": "red"})", "must be an array" },
    { R"({"RGBPoints": [0, 1, 1, 1], "ScalarOpacityUnitDistance": -1})", "positive" },
  };
  for (const auto& [json, expected] : cases)
  {
    try
    {
      TransferFunction::ParsePreset(json, "case.json");
      ADD_FAILURE() << "accepted: " << json;
    }
    catch (const InputError& e)
    {
      const std::string message = e.what();
      EXPECT_NE(message.find(expected), std::string::npos) << json << " -> " << message;
      EXPECT_EQ(message.rfind("case.json", 0), 0u) << message;
    }
  }
}

TEST(TransferFunction, ShippedPresetsLoadAndMakeBackgroundClear)
{
  const std::filesystem::path presets = std::filesystem::path(NEUROGLOW_SOURCE_DIR) / "Resources" / "Presets";
  const TransferFunction t1 = TransferFunction::ReadPreset((presets / "T1Brain.json").string());
  EXPECT_EQ(t1.Opacity(0.0), 0.0);   // air
  EXPECT_GT(t1.Opacity(150.0), 0.3); // white matter
  const TransferFunction glow = TransferFunction::ReadPreset((presets / "EmissionRamp.json").string());
  EXPECT_EQ(glow.Color(0.1)[0], 0.0); // no light below threshold
  EXPECT_GT(glow.Color(0.9)[0], 0.9); // bright when strongly active
}
