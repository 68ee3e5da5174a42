// The glow's lighting (GlowLighting) and its worker thread: only the work a change needs, the
// same volumes as AmbientOcclusionVolume computes directly, and snapshots that never change
// under their reader.
#include "GlowLightingWorker.h"
#include "OpticalFields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

using namespace neuroglow;

namespace
{
Geometry Grid(int n, double mm)
{
  Geometry g;
  g.dims = { n, n, n };
  g.spacing = { mm, mm, mm };
  g.origin = { -(n - 1) * mm / 2.0, -(n - 1) * mm / 2.0, -(n - 1) * mm / 2.0 };
  return g;
}

/// A ball of tissue (200) in air, 1 mm voxels.
std::shared_ptr<const Volume> Ball(int n = 32)
{
  Volume v(Grid(n, 1.0));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const Eigen::Vector3d x = v.GetGeometry().IndexToWorld(Eigen::Vector3d(i, j, k));
        v.At(i, j, k) = x.norm() < 10.0 ? 200.0f : 0.0f;
      }
  return std::make_shared<const Volume>(std::move(v));
}

/// An activity map of 3 mm voxels, active (1) within `radius` mm of `centre`.
std::shared_ptr<const Volume> Blob(const Eigen::Vector3d& centre, double radius)
{
  Volume v(Grid(10, 3.0));
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i)
      {
        const Eigen::Vector3d x = v.GetGeometry().IndexToWorld(Eigen::Vector3d(i, j, k));
        v.At(i, j, k) = (x - centre).norm() < radius ? 1.0f : 0.0f;
      }
  return std::make_shared<const Volume>(std::move(v));
}

TransferFunction T1Tf(double opacityAt200)
{
  return TransferFunction::ParsePreset(
    R"({"Name": "t1", "RGBPoints": [0, 0.5, 0.5, 0.5, 200, 0.9, 0.9, 0.9], "Points": [0, 0, 0.5, 0, 200, )" +
      std::to_string(opacityAt200) + R"(, 0.5, 0]})",
    "test");
}

TransferFunction Emission(double red)
{
  return TransferFunction::ParsePreset(R"({"Name": "e", "RGBPoints": [0, 0, 0, 0, 1, )" + std::to_string(red) +
      R"(, 0.5, 0], "Points": [0, 0, 0.5, 0, 0.3, 0, 0.5, 0, 1, 0.8, 0.5, 0]})",
    "test");
}

GlowRequest Request(double opacity = 0.5, double red = 1.0)
{
  GlowRequest r;
  r.t1 = T1Tf(opacity);
  r.emission = Emission(red);
  r.haveEmission = true;
  r.lao.rays = 8;
  r.lao.radiusMm = 6.0;
  r.lao.steps = 8;
  return r;
}

double MaxDifference(const Volume& a, const Volume& b)
{
  EXPECT_TRUE(a.GetGeometry().SameGrid(b.GetGeometry()));
  double d = 0.0;
  for (std::size_t n = 0; n < a.Data().size(); ++n)
  {
    d = std::max(d, static_cast<double>(std::abs(a.Data()[n] - b.Data()[n])));
  }
  return d;
}
} // namespace

TEST(GlowLighting, DoesOnlyTheWorkEachChangeNeeds)
{
  GlowLighting lighting;
  lighting.SetAnatomy(Ball());
  lighting.Apply(Request());
  lighting.UpdateAmbientLight();
  lighting.SetActivity(Blob(Eigen::Vector3d::Zero(), 5.0), Eigen::Matrix4d::Identity(), 1);
  lighting.UpdateGlow();
  EXPECT_EQ(lighting.AmbientLightComputations(), 1);

  GlowRequest colour = Request();
  colour.t1 = TransferFunction::ParsePreset(
    R"({"Name": "t1", "RGBPoints": [0, 1, 0, 0, 200, 0, 1, 0], "Points": [0, 0, 0.5, 0, 200, 0.5, 0.5, 0]})", "test");
  GlowLighting::Work work = lighting.Apply(colour);
  EXPECT_FALSE(work.light) << "the T1's colours do not change AL";
  EXPECT_FALSE(work.glow);

  work = lighting.Apply(Request(0.5, 0.4));
  EXPECT_FALSE(work.light) << "an emission change leaves AL";
  EXPECT_TRUE(work.glow) << "but changes cE and AE";
  lighting.UpdateGlow();

  work = lighting.Apply(Request(0.9, 0.4));
  EXPECT_TRUE(work.light) << "an opacity change recomputes AL";
  EXPECT_TRUE(work.glow) << "and AE, which integrates the same extinction";
  lighting.UpdateAmbientLight();
  lighting.UpdateGlow();
  EXPECT_EQ(lighting.AmbientLightComputations(), 2);

  GlowRequest off = Request(0.9, 0.4);
  off.ambientLight = false;
  lighting.Apply(off);
  lighting.UpdateAmbientLight();
  lighting.UpdateGlow();
  EXPECT_EQ(lighting.Result().ambientLight, nullptr) << "LAO off: no AL";
  EXPECT_EQ(lighting.Result().ambientEmission, nullptr) << "nor AE";
  EXPECT_NE(lighting.Result().emission, nullptr) << "the glow itself stays";
  EXPECT_EQ(lighting.AmbientLightComputations(), 2);
}

TEST(GlowLighting, GivesTheVolumesOfTheOcclusionVolumeCroppedWhereTheyAreNotZero)
{
  const auto t1 = Ball();
  const auto map = Blob(Eigen::Vector3d(3.0, 0.0, 0.0), 4.0);
  const GlowRequest request = Request();
  GlowLighting lighting;
  lighting.SetAnatomy(t1);
  lighting.Apply(request);
  lighting.SetActivity(map, Eigen::Matrix4d::Identity(), 4);
  lighting.UpdateGlow();
  lighting.UpdateAmbientLight();
  const GlowLight& light = lighting.Result();

  AmbientOcclusionVolume direct(request.lao);
  direct.SetAnatomy(*t1);
  direct.SetTransferFunction(request.t1);
  EXPECT_EQ(MaxDifference(*light.ambientLight, direct.AmbientLight()), 0.0) << "AL as computed directly";
  ASSERT_TRUE(request.glowOnlyInTissue) << "the product's default";
  direct.SetGlowOnlyInTissue(true);
  direct.SetActivity(*map, Eigen::Matrix4d::Identity(), request.emission);
  const Volume& ae = direct.EmissionGridAmbientEmission();
  Volume ce = ComputeEmission(*map, request.emission, Eigen::Matrix4d::Identity(), t1->GetGeometry());
  KeepEmissionInTissue(direct.Extinction(), IndexBox::Whole(ce.GetGeometry().dims), { 0, 0, 0 }, ce);

  // Both boxes hold the direct volumes where they are, and nothing lies outside them.
  auto compareInBox = [](const Volume& box, const Volume& whole, const char* what) {
    const Eigen::Matrix4d toWhole = whole.GetGeometry().WorldToIndex() * box.GetGeometry().IndexToWorld();
    const Eigen::Vector3i lo = (toWhole * Eigen::Vector4d(0, 0, 0, 1)).head<3>().array().round().cast<int>();
    double inside = 0.0, outside = 0.0;
    const auto& d = whole.GetGeometry().dims;
    const auto& b = box.GetGeometry().dims;
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i)
          for (int c = 0; c < 3; ++c)
          {
            const int bi = i - lo[0], bj = j - lo[1], bk = k - lo[2];
            const bool in = bi >= 0 && bj >= 0 && bk >= 0 && bi < b[0] && bj < b[1] && bk < b[2];
            if (in)
            {
              inside = std::max(inside, static_cast<double>(std::abs(box.At(bi, bj, bk, c) - whole.At(i, j, k, c))));
            }
            else
            {
              outside = std::max(outside, static_cast<double>(std::abs(whole.At(i, j, k, c))));
            }
          }
    EXPECT_EQ(inside, 0.0) << what << " in its box";
    EXPECT_LT(outside, 1e-6) << what << " outside its box";
  };
  ASSERT_NE(light.emission, nullptr);
  ASSERT_NE(light.ambientEmission, nullptr);
  compareInBox(*light.emission, ce, "cE");
  compareInBox(*light.ambientEmission, ae, "AE");
  EXPECT_EQ(light.mapId, 4);
  EXPECT_TRUE(light.activityGrid.SameGrid(map->GetGeometry()));
}

namespace
{
/// cE of the lighting's result at T1 voxel (i, j, k), brightest channel; 0 outside its box.
double EmissionAt(const GlowLight& light, const Volume& t1, int i, int j, int k)
{
  if (!light.emission)
  {
    return 0.0;
  }
  const Volume& e = *light.emission;
  const Eigen::Vector4d at =
    e.GetGeometry().WorldToIndex() * t1.GetGeometry().IndexToWorld() * Eigen::Vector4d(i, j, k, 1.0);
  const Eigen::Vector3i b = at.head<3>().array().round().cast<int>();
  const auto& d = e.GetGeometry().dims;
  if ((b.array() < 0).any() || b[0] >= d[0] || b[1] >= d[1] || b[2] >= d[2])
  {
    return 0.0;
  }
  return std::max({ e.At(b[0], b[1], b[2], 0), e.At(b[0], b[1], b[2], 1), e.At(b[0], b[1], b[2], 2) });
}

/// The largest cE on voxels with and without tissue (T1 value 0: the transfer function's
/// opacity is 0 there).
std::pair<double, double> EmissionInAndOutOfTissue(const GlowLight& light, const Volume& t1)
{
  double in = 0.0, out = 0.0;
  const auto& d = t1.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        double& side = t1.At(i, j, k) > 0.0f ? in : out;
        side = std::max(side, EmissionAt(light, t1, i, j, k));
      }
  return { in, out };
}

double Sum(const Volume& v)
{
  double s = 0.0;
  for (float x : v.Data())
  {
    s += x;
  }
  return s;
}
} // namespace

TEST(GlowLighting, GlowsOnlyWhereTheT1ShowsTissue)
{
  // An activation across the ball's surface (radius 10 mm): half of it in air.
  const auto t1 = Ball();
  const auto map = Blob(Eigen::Vector3d(9.0, 0.0, 0.0), 5.0);
  for (const bool lao : { true, false })
  {
    GlowRequest request = Request();
    request.ambientLight = lao;
    GlowLighting lighting;
    lighting.SetAnatomy(t1);
    lighting.Apply(request);
    lighting.SetActivity(map, Eigen::Matrix4d::Identity(), 1);
    lighting.UpdateAmbientLight();
    lighting.UpdateGlow();
    const auto [in, out] = EmissionInAndOutOfTissue(lighting.Result(), *t1);
    EXPECT_GT(in, 0.1) << "LAO " << lao << ": the activation glows in the tissue";
    EXPECT_EQ(out, 0.0) << "LAO " << lao << ": and not in the air beside it";
    const double aeGated = lighting.Result().ambientEmission ? Sum(*lighting.Result().ambientEmission) : 0.0;

    request.glowOnlyInTissue = false;
    EXPECT_TRUE(lighting.Apply(request).glow) << "the switch relights the glow";
    lighting.UpdateGlow();
    EXPECT_GT(EmissionInAndOutOfTissue(lighting.Result(), *t1).second, 0.1) << "off: it glows in the air too";
    if (lao)
    {
      ASSERT_NE(lighting.Result().ambientEmission, nullptr);
      EXPECT_GT(Sum(*lighting.Result().ambientEmission), aeGated * 1.01) << "and the air's glow lights the tissue";
    }

    // Without LAO the lighting itself watches the T1's opacity: none at 200 leaves no tissue.
    request.glowOnlyInTissue = true;
    lighting.Apply(request);
    lighting.UpdateGlow();
    GlowRequest transparent = request;
    transparent.t1 = T1Tf(0.0);
    EXPECT_TRUE(lighting.Apply(transparent).glow) << "LAO " << lao << ": an opacity change relights the glow";
    lighting.UpdateAmbientLight();
    lighting.UpdateGlow();
    EXPECT_EQ(EmissionInAndOutOfTissue(lighting.Result(), *t1).first, 0.0) << "LAO " << lao << ": no tissue, no glow";
  }
}

TEST(GlowLightingWorker, LightsTheNewestMapAndItsSnapshotsNeverChange)
{
  auto worker = GlowLightingWorker::Start(Request());
  worker->SetAnatomy(Ball());
  ASSERT_TRUE(worker->WaitUntilIdle(60.0));
  const auto before = worker->Current();
  ASSERT_NE(before->ambientLight, nullptr);
  EXPECT_EQ(before->mapId, -1);
  for (long id = 1; id <= 5; ++id)
  {
    worker->SetActivity(Blob(Eigen::Vector3d(id - 3.0, 0.0, 0.0), 4.0), Eigen::Matrix4d::Identity(), id);
  }
  ASSERT_TRUE(worker->WaitUntilIdle(60.0));
  const auto after = worker->Current();
  EXPECT_EQ(after->mapId, 5) << "the newest map is lit";
  EXPECT_NE(after->emission, nullptr);
  EXPECT_EQ(before->mapId, -1) << "a snapshot taken before is as it was";
  EXPECT_EQ(before->emission, nullptr);
  EXPECT_EQ(after->ambientLight, before->ambientLight) << "AL is shared, not recomputed, for a new map";
  EXPECT_GT(after->glowVersion, before->glowVersion);
  EXPECT_EQ(after->lightVersion, before->lightVersion);
  EXPECT_EQ(after->feedback.lock(), worker) << "views answer the worker";
}

TEST(GlowLightingWorker, LightsForTheNewestRequestAndStopsWithWorkUnderWay)
{
  auto worker = GlowLightingWorker::Start();
  worker->SetAnatomy(Ball(48));
  worker->Request(Request(0.3));
  worker->Request(Request(0.8)); // while the first may be under way
  ASSERT_TRUE(worker->WaitUntilIdle(60.0));
  GlowLighting direct;
  direct.SetAnatomy(Ball(48));
  direct.Apply(Request(0.8));
  direct.UpdateAmbientLight();
  EXPECT_EQ(MaxDifference(*worker->Current()->ambientLight, *direct.Result().ambientLight), 0.0)
    << "AL of the newest request";
  worker->Request(Request(0.5)); // AL under way when stopped
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto start = std::chrono::steady_clock::now();
  worker->Stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(GlowLightingWorker, ReportsAnUnusableMapOnceAndKeepsItsLighting)
{
  auto worker = GlowLightingWorker::Start(Request());
  std::vector<std::string> problems;
  std::mutex mutex;
  GlowLightingWorker::Observer told;
  told.problem = [&](const std::string& p) {
    std::lock_guard<std::mutex> lock(mutex);
    problems.push_back(p);
  };
  worker->SetObserver(told);
  worker->SetAnatomy(Ball());
  worker->SetActivity(Blob(Eigen::Vector3d::Zero(), 4.0), Eigen::Matrix4d::Identity(), 1);
  ASSERT_TRUE(worker->WaitUntilIdle(60.0));
  worker->SetActivity(std::make_shared<const Volume>(Volume(Grid(4, 3.0), 3)), Eigen::Matrix4d::Identity(), 2);
  ASSERT_TRUE(worker->WaitUntilIdle(60.0));
  worker->SetObserver({});
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("scalar"), std::string::npos) << problems[0];
  EXPECT_EQ(worker->Current()->mapId, 1) << "the last good lighting stays";
}
