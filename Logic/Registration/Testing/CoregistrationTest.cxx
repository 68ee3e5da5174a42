#include "Coregistration.h"
#include "InputError.h"
#include "MotionMeasures.h"
#include "RegistrationTestRuns.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace neuroglow;
using neuroglow::testing::Colin27;
using neuroglow::testing::SimulatedEpiRun;

namespace
{
Eigen::Vector3d EpiCentre(const Geometry& g)
{
  return g.IndexToWorld(Eigen::Vector3d(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)));
}
} // namespace

TEST(Coregistration, RecoversAnEightMillimetreEightDegreeOffsetToTheRealT1)
{
  RigidParameters offset;
  offset.translationMm = { 6.0, -4.0, 3.0 };
  offset.rotationRad = Eigen::Vector3d(5.0, -4.0, 4.0) * M_PI / 180.0;
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 21, offset);
  const Eigen::Vector3d centre = EpiCentre(sim.run.geometry);
  ASSERT_GT(RmsDeviation(sim.fmriToT1, Eigen::Matrix4d::Identity(), centre), 8.0);

  std::vector<double> progress;
  const CoregistrationResult r =
    Coregister(sim.run.volumes.front(), Colin27(), {}, [&progress](double f) { progress.push_back(f); });
  EXPECT_LT(RmsDeviation(r.fmriToT1, sim.fmriToT1, centre), 1.0) << "mm; metric " << r.metric;
  EXPECT_LT(r.metric, 0.0); // Mattes MI is reported negated
  ASSERT_GT(progress.size(), 5u);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
}

TEST(Coregistration, AffineOnRequestStaysCloseToTheRigidTruth)
{
  RigidParameters offset;
  offset.translationMm = { -3.0, 5.0, 0.0 };
  offset.rotationRad = Eigen::Vector3d(0.0, 3.0, -3.0) * M_PI / 180.0;
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 22, offset);
  CoregistrationSettings s;
  s.affine = true;
  const CoregistrationResult r = Coregister(sim.run.volumes.front(), Colin27(), s);
  EXPECT_LT(RmsDeviation(r.fmriToT1, sim.fmriToT1, EpiCentre(sim.run.geometry)), 1.5);
}

TEST(Coregistration, RefusesAnEpiWithoutSignal)
{
  const SimulatedRun sim = SimulatedEpiRun(1, 0.0, 0.0, 23);
  EXPECT_THROW(Coregister(Volume(sim.run.geometry), Colin27()), InputError);
}
