#include "InputError.h"
#include "MotionCorrector.h"
#include "MotionMeasures.h"
#include "RegistrationTestRuns.h"
#include "TransformVolume.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <ostream>

using namespace neuroglow;
using neuroglow::testing::SimulatedEpiRun;

namespace neuroglow
{
// The method's name in GoogleTest's output (ctest's list) rather than its bytes.
void PrintTo(MotionMethod method, std::ostream* out)
{
  *out << (method == MotionMethod::Sampled ? "fast" : "itk");
}
} // namespace neuroglow

namespace
{
// Every behaviour below holds for both methods: the sampled Gauss-Newton (the default) and
// the ITK reference.
class MotionCorrectorMethods : public ::testing::TestWithParam<MotionMethod>
{
protected:
  static MotionCorrectionSettings Settings()
  {
    MotionCorrectionSettings s;
    s.method = GetParam();
    return s;
  }
};

std::string MethodName(const ::testing::TestParamInfo<MotionMethod>& info)
{
  return info.param == MotionMethod::Sampled ? "Sampled" : "Itk";
}
} // namespace

TEST_P(MotionCorrectorMethods, RecoversSimulatedHeadMotionWithinATenthOfAMillimetre)
{
  // SNR 100, motion up to 1.5 mm / 1.5 deg: the accuracy target of the registration benchmark.
  const SimulatedRun sim = SimulatedEpiRun(24, 1.5, 1.5, 7);
  MotionCorrector corrector(sim.run.volumes.front(), Settings());
  std::vector<double> errors;
  for (std::size_t t = 0; t < sim.run.volumes.size(); ++t)
  {
    const MotionEstimate& e = corrector.Correct(sim.run.volumes[t]);
    errors.push_back(RmsDeviation(e.motion, sim.motion[t], corrector.Centre()));
    // The only flag allowed is a large FD where the head really moved that much.
    const double truthFd = t == 0 ? 0.0
                                  : FramewiseDisplacement(ParametersFromMatrix(sim.motion[t - 1], corrector.Centre()),
                                      ParametersFromMatrix(sim.motion[t], corrector.Centre()));
    EXPECT_EQ(e.flags & ~(MotionNotConverged | MotionLargeDisplacement), MotionOk) << "volume " << t << ": " << e.note;
    if (e.flags & MotionLargeDisplacement)
    {
      EXPECT_GT(truthFd, 0.8) << "volume " << t << " flagged, but the head moved " << truthFd << " mm";
    }
    if (truthFd > 1.1)
    {
      EXPECT_TRUE(e.flags & MotionLargeDisplacement) << "volume " << t << " moved " << truthFd << " mm";
    }
  }
  // The truth itself moves by more than a millimetre somewhere in the run.
  double truthPeak = 0.0;
  for (const auto& m : sim.motion)
    truthPeak = std::max(truthPeak, RmsDeviation(m, Eigen::Matrix4d::Identity(), corrector.Centre()));
  EXPECT_GT(truthPeak, 1.0);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_LT(sorted[sorted.size() / 2], 0.1) << "median RMS error, mm";
  EXPECT_LT(sorted.back(), 0.2) << "worst RMS error, mm";
}

TEST_P(MotionCorrectorMethods, IdenticalVolumesGiveTheIdentity)
{
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 3);
  MotionCorrector corrector(sim.run.volumes.front(), Settings());
  EXPECT_TRUE(corrector.Correct(sim.run.volumes.front()).motion.isIdentity(0.0)) << "the reference itself";
  // Not bit-identical (so it goes through the registration), the same image all the same.
  Volume copy = sim.run.volumes.front();
  copy.At(32, 32, 11) += 1e-3f;
  for (int repeat = 0; repeat < 3; ++repeat)
  {
    const MotionEstimate& e = corrector.Correct(copy);
    EXPECT_GT(e.iterations, 0);
    // Within the accuracy target: regular-step gradient descent takes steps of a set length
    // whatever the gradient, so it ends within a few hundredths of a mm of the optimum.
    EXPECT_LT(RmsDeviation(e.motion, Eigen::Matrix4d::Identity(), corrector.Centre()), 0.1);
    EXPECT_EQ(e.flags & ~MotionNotConverged, MotionOk) << e.note;
    EXPECT_LT(e.fdMm, 0.2);
  }
}

TEST_P(MotionCorrectorMethods, FlagsZeroAndNanVolumesInsteadOfRegisteringThem)
{
  const SimulatedRun sim = SimulatedEpiRun(3, 0.3, 0.3, 5);
  MotionCorrector corrector(sim.run.volumes[0], Settings());
  corrector.Correct(sim.run.volumes[0]);
  const Eigen::Matrix4d before = corrector.Correct(sim.run.volumes[1]).motion;

  const Volume zeros(sim.run.geometry);
  const MotionEstimate zero = corrector.Correct(zeros);
  EXPECT_TRUE(zero.flags & MotionNotRegistered) << MotionFlagNames(zero.flags);
  EXPECT_NE(zero.note.find("same value"), std::string::npos) << zero.note;
  EXPECT_TRUE(zero.motion.isApprox(before)) << "the previous estimate is carried over";

  Volume withNan = sim.run.volumes[2];
  withNan.At(30, 30, 10) = NAN;
  const MotionEstimate nan = corrector.Correct(withNan);
  EXPECT_TRUE(nan.flags & MotionNotRegistered);
  EXPECT_NE(nan.note.find("NaN"), std::string::npos) << nan.note;
  EXPECT_TRUE(nan.motion.isApprox(before));

  // The run goes on: the next good volume registers to the truth.
  const MotionEstimate next = corrector.Correct(sim.run.volumes[2]);
  EXPECT_EQ(next.flags & ~MotionNotConverged, MotionOk) << next.note;
  EXPECT_LT(RmsDeviation(next.motion, sim.motion[2], corrector.Centre()), 0.2);
  EXPECT_EQ(corrector.Estimates().size(), 5u);
}

TEST_P(MotionCorrectorMethods, FlagsATwentyMillimetreJump)
{
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 9);
  const Volume& reference = sim.run.volumes.front();
  MotionCorrector corrector(reference, Settings());
  corrector.Correct(reference);
  Eigen::Matrix4d jump = Eigen::Matrix4d::Identity();
  jump(0, 3) = 20.0; // the head moved 20 mm to the right: volume(p) = reference(p - 20 x)
  const Volume moved = Realign(reference, jump.inverse());
  const MotionEstimate& e = corrector.Correct(moved);
  EXPECT_TRUE(e.flags & MotionLargeDisplacement) << MotionFlagNames(e.flags) << " FD " << e.fdMm;
  EXPECT_NE(e.note.find("FD"), std::string::npos);
  EXPECT_EQ(MotionFlagNames(e.flags).find("large-displacement") != std::string::npos, true);
}

TEST_P(MotionCorrectorMethods, FlagsASpikeAsAMetricJump)
{
  const SimulatedRun sim = SimulatedEpiRun(6, 0.5, 0.5, 13);
  MotionCorrector corrector(sim.run.volumes.front(), Settings());
  for (int t = 0; t < 5; ++t)
    EXPECT_FALSE(corrector.Correct(sim.run.volumes[t]).flags & MotionMetricJump);
  Volume spiked = sim.run.volumes[5];
  for (int k = 8; k < 14; ++k) // six slices three times too bright
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i)
        spiked.At(i, j, k) *= 3.0f;
  const MotionEstimate& e = corrector.Correct(spiked);
  EXPECT_TRUE(e.flags & MotionMetricJump) << MotionFlagNames(e.flags) << " " << e.note;
}

TEST_P(MotionCorrectorMethods, RefusesAVolumeOfAnotherSizeAndGoesOn)
{
  const SimulatedRun sim = SimulatedEpiRun(2, 0.1, 0.1, 4);
  MotionCorrector corrector(sim.run.volumes.front(), Settings());
  corrector.Correct(sim.run.volumes[0]);
  Geometry other = sim.run.geometry;
  other.dims[2] = 20;
  try
  {
    corrector.Correct(Volume(other));
    FAIL() << "a 64x64x20 volume was registered to a 64x64x22 reference";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("64x64x20"), std::string::npos) << e.what();
  }
  EXPECT_EQ(corrector.Estimates().size(), 1u);
  const MotionEstimate& next = corrector.Correct(sim.run.volumes[1]);
  EXPECT_EQ(next.flags & ~MotionNotConverged, MotionOk) << next.note;
  EXPECT_LT(RmsDeviation(next.motion, sim.motion[1], corrector.Centre()), 0.2);
}

TEST_P(MotionCorrectorMethods, RefusesAReferenceWithoutSignal)
{
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 2);
  EXPECT_THROW(MotionCorrector(Volume(sim.run.geometry), Settings()), InputError);
}

INSTANTIATE_TEST_SUITE_P(
  BothMethods, MotionCorrectorMethods, ::testing::Values(MotionMethod::Sampled, MotionMethod::Itk), MethodName);

TEST(MotionCorrector, SampledMethodAgreesWithTheItkReferenceAndTheTruth)
{
  const SimulatedRun sim = SimulatedEpiRun(12, 1.5, 1.5, 21);
  MotionCorrectionSettings itkSettings;
  itkSettings.method = MotionMethod::Itk;
  MotionCorrector fast(sim.run.volumes.front());
  MotionCorrector itk(sim.run.volumes.front(), itkSettings);
  std::vector<double> fastErrors, itkErrors;
  for (std::size_t t = 1; t < sim.run.volumes.size(); ++t)
  {
    const MotionEstimate& a = fast.Correct(sim.run.volumes[t]);
    const MotionEstimate& b = itk.Correct(sim.run.volumes[t]);
    EXPECT_LT(RmsDeviation(a.motion, b.motion, fast.Centre()), 0.25) << "volume " << t;
    EXPECT_EQ(a.flags & ~MotionLargeDisplacement, MotionOk) << "volume " << t << ": " << a.note;
    fastErrors.push_back(RmsDeviation(a.motion, sim.motion[t], fast.Centre()));
    itkErrors.push_back(RmsDeviation(b.motion, sim.motion[t], fast.Centre()));
  }
  std::sort(fastErrors.begin(), fastErrors.end());
  std::sort(itkErrors.begin(), itkErrors.end());
  const double fastMedian = fastErrors[fastErrors.size() / 2], itkMedian = itkErrors[itkErrors.size() / 2];
  EXPECT_LT(fastMedian, 0.1) << "median RMS error, mm";
  EXPECT_LT(fastMedian, itkMedian + 0.02) << "no worse than the reference (" << itkMedian << " mm)";
  // Same metric (mean squares of the unsmoothed, gain-levelled volumes), same scale.
  EXPECT_NEAR(fast.Estimates().back().metric, itk.Estimates().back().metric, 0.3 * itk.Estimates().back().metric);
}

TEST(MotionCorrector, TheSampledMethodUsesAFixedNumberOfPoints)
{
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 3);
  MotionCorrectionSettings s;
  s.points = 1500;
  const MotionCorrector corrector(sim.run.volumes.front(), s);
  ASSERT_GT(corrector.Mask().count, 10u * 1500u);
  EXPECT_EQ(corrector.PointCounts(), (std::vector<std::size_t>{ 1500, 1500 })) << "coarse, fine";
  s.method = MotionMethod::Itk;
  EXPECT_TRUE(MotionCorrector(sim.run.volumes.front(), s).PointCounts().empty());
}

TEST(MotionCorrector, ParsesTheMethodNames)
{
  EXPECT_EQ(ParseMotionMethod("fast"), MotionMethod::Sampled);
  EXPECT_EQ(ParseMotionMethod("itk"), MotionMethod::Itk);
  EXPECT_THROW(ParseMotionMethod("elastix"), InputError);
}
