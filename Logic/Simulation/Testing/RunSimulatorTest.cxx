#include "AtlasLabels.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "RunSimulator.h"
#include "SimulatedRunWriter.h"
#include "TestData.h"
#include "TissueContrast.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <fstream>
#include <iterator>

using namespace neuroglow;
using neuroglow::testing::DataFile;
using neuroglow::testing::ScratchDir;

namespace
{
// A spherical head phantom on a 2 mm grid: WM core, GM shell, CSF shell, air outside.
Volume Phantom()
{
  Geometry g;
  g.dims = { 60, 60, 60 };
  g.spacing = { 2, 2, 2 };
  g.origin = { -59, -59, -59 };
  Volume v(g);
  for (int k = 0; k < 60; ++k)
    for (int j = 0; j < 60; ++j)
      for (int i = 0; i < 60; ++i)
      {
        const double r = g.IndexToWorld(Eigen::Vector3d(i, j, k)).norm();
        v.At(i, j, k) = r < 35 ? 150.0f : r < 45 ? 100.0f : r < 50 ? 40.0f : 0.0f;
      }
  return v;
}

// Label 7: a patch of the grey-matter shell on the right (x > 0); label 9: one on the left.
Volume PhantomAtlas(const Volume& phantom)
{
  Volume atlas(phantom.GetGeometry());
  const auto& d = phantom.GetGeometry().dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const Eigen::Vector3d w = phantom.GetGeometry().IndexToWorld(Eigen::Vector3d(i, j, k));
        if (phantom.At(i, j, k) == 100.0f && std::abs(w.y()) < 12 && std::abs(w.z()) < 12)
        {
          atlas.At(i, j, k) = w.x() > 0 ? 7.0f : 9.0f;
        }
      }
  return atlas;
}

SimulationSettings SmallRun()
{
  SimulationSettings s;
  s.volumes = 60;
  s.trS = 2.0;
  s.design = TaskDesign::Periodic({ 20.0, 10.0 });
  s.matrix = { 24, 24, 12 };
  s.voxelMm = { 4.5, 4.5, 4.5 };
  s.cnr = 3.0;
  s.snr = 100.0;
  s.motionMm = 0.0;
  s.motionDeg = 0.0;
  s.driftPerMinute = 0.02;
  s.ar = 0.2;
  return s;
}

// Correlation of each voxel's time course with the expected response, with a linear drift
// removed from both (as any analysis of a drifting run must).
class DetrendedCorrelation
{
public:
  DetrendedCorrelation(const SimulatedRun& run, const SimulationSettings& s)
    : Run(run)
  {
    const int n = static_cast<int>(run.run.volumes.size());
    Eigen::MatrixXd drift(n, 2);
    Eigen::VectorXd x(n);
    for (int v = 0; v < n; ++v)
    {
      const double t = run.acquisition[v] * s.trS;
      drift(v, 0) = 1.0;
      drift(v, 1) = t;
      x[v] = s.design.Response(0, t);
    }
    // Residual-forming matrix of the drift model: r = (I - D (D'D)^-1 D') y.
    this->Residual =
      Eigen::MatrixXd::Identity(n, n) - drift * (drift.transpose() * drift).inverse() * drift.transpose();
    this->Regressor = this->Residual * x;
    this->Regressor.normalize();
  }

  double operator()(std::size_t voxel) const
  {
    const int n = static_cast<int>(this->Run.run.volumes.size());
    Eigen::VectorXd y(n);
    for (int v = 0; v < n; ++v)
    {
      y[v] = this->Run.run.volumes[v].Data()[voxel];
    }
    const Eigen::VectorXd r = this->Residual * y;
    const double norm = r.norm();
    return norm > 0 ? r.dot(this->Regressor) / norm : 0.0;
  }

private:
  const SimulatedRun& Run;
  Eigen::MatrixXd Residual;
  Eigen::VectorXd Regressor;
};

struct Separation
{
  double meanActive = 0.0;    // mean correlation where activation >= 0.5
  double outsideMedian = 0.0; // median |correlation| in tissue without activation
  double outsideP99 = 0.0;    // its 99th percentile
  int active = 0;
};

Separation Separate(const SimulatedRun& run, const SimulationSettings& s)
{
  const DetrendedCorrelation correlation(run, s);
  Separation out;
  std::vector<double> outside;
  const auto& activation = run.activation.Data();
  const auto& first = run.run.volumes.front().Data();
  for (std::size_t i = 0; i < activation.size(); ++i)
  {
    if (activation[i] >= 0.5f)
    {
      out.meanActive += correlation(i);
      ++out.active;
    }
    else if (activation[i] == 0.0f && first[i] > 0.3 * run.meanBrainSignal)
    {
      outside.push_back(std::abs(correlation(i)));
    }
  }
  out.meanActive /= std::max(out.active, 1);
  std::sort(outside.begin(), outside.end());
  if (!outside.empty())
  {
    out.outsideMedian = outside[outside.size() / 2];
    out.outsideP99 = outside[outside.size() * 99 / 100];
  }
  return out;
}

std::string Bytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return { std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>() };
}
} // namespace

TEST(TissueContrast, FindsTheThreeTissueClassesOfAPhantomAndInvertsTheirOrder)
{
  const Volume t1 = Phantom();
  const TissueClasses classes = ClassifyT1(t1);
  EXPECT_NEAR(classes.centres[0], 40.0, 3.0);
  EXPECT_NEAR(classes.centres[1], 100.0, 3.0);
  EXPECT_NEAR(classes.centres[2], 150.0, 3.0);
  EXPECT_LT(classes.backgroundThreshold, 40.0);
  const Volume epi = EpiContrastFromT1(t1, classes);
  const float air = epi.At(0, 0, 0);
  const float wm = epi.At(30, 30, 30);
  const float csf = epi.At(30, 30, 6); // r ~ 47 mm
  const float gm = epi.At(30, 30, 10); // r ~ 39 mm
  EXPECT_EQ(air, 0.0f);
  EXPECT_GT(csf, gm);
  EXPECT_GT(gm, wm);
  EXPECT_GT(wm, 0.0f);
}

TEST(RunSimulator, PutsTheParadigmInTheTruthVoxelsAndNowhereElse)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), { 7 });
  const SimulationSettings s = SmallRun();
  const SimulatedRun run = RunSimulator(t1, mask, s).Run();
  ASSERT_EQ(run.run.volumes.size(), 60u);
  const Separation sep = Separate(run, s);
  EXPECT_GT(sep.active, 10);
  EXPECT_GT(sep.meanActive, 0.6);
  EXPECT_LT(sep.outsideP99, 0.45);
  EXPECT_LT(sep.outsideMedian, 0.15);
  EXPECT_NEAR(run.noiseSigma, run.meanBrainSignal / s.snr, 1e-9);
}

TEST(RunSimulator, WithNoLabelsTheRunIsNullData)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), {});
  const SimulatedRun run = RunSimulator(t1, mask, SmallRun()).Run();
  for (float a : run.activation.Data())
  {
    ASSERT_EQ(a, 0.0f);
  }
}

TEST(RunSimulator, SameSeedGivesTheSameBytesAndAnotherSeedDoesNot)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), { 7 });
  SimulationSettings s = SmallRun();
  s.volumes = 12;
  s.motionMm = 1.0;
  s.motionDeg = 1.0;
  ScratchDir dir;
  WriteSimulatedRun(dir.File("a"), RunSimulator(t1, mask, s).Run(), s);
  WriteSimulatedRun(dir.File("b"), RunSimulator(t1, mask, s).Run(), s);
  s.seed = 2;
  WriteSimulatedRun(dir.File("c"), RunSimulator(t1, mask, s).Run(), s);
  for (const char* f : { "run.nii.gz", "truth/motion.tsv", "truth/activation.nii.gz", "events.tsv", "run.json" })
  {
    EXPECT_EQ(Bytes(dir.File(std::string("a/") + f)), Bytes(dir.File(std::string("b/") + f))) << f;
  }
  EXPECT_NE(Bytes(dir.File("a/run.nii.gz")), Bytes(dir.File("c/run.nii.gz")));
}

TEST(RunSimulator, HeadMotionStaysWithinItsBoundsAndStartsAtIdentity)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), { 7 });
  SimulationSettings s = SmallRun();
  s.volumes = 30;
  s.motionMm = 2.0;
  s.motionDeg = 1.0;
  const RunSimulator simulator(t1, mask, s);
  const SimulatedRun run = simulator.Run();
  ASSERT_EQ(run.motion.size(), run.run.volumes.size());
  EXPECT_TRUE(run.motion.front().isApprox(Eigen::Matrix4d::Identity()));
  const Geometry& g = simulator.EpiGrid();
  const Eigen::Vector3d centre =
    g.IndexToWorld(Eigen::Vector3d(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)));
  double peak = 0.0;
  for (const auto& m : run.motion)
  {
    // Rotation is about the grid centre, so the centre moves by the translation alone.
    const double shift = ((m * centre.homogeneous()).head<3>() - centre).norm();
    EXPECT_LE(shift, 2.0 + 1e-9);
    peak = std::max(peak, shift);
    const Eigen::AngleAxisd rotation(Eigen::Matrix3d(m.topLeftCorner<3, 3>()));
    EXPECT_LE(rotation.angle(), std::sqrt(3.0) * 1.0 * M_PI / 180.0 + 1e-9);
  }
  EXPECT_NEAR(peak, 2.0, 1e-6);
}

TEST(RunSimulator, DroppedVolumesAreLeftOutAndListed)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), { 7 });
  SimulationSettings s = SmallRun();
  s.volumes = 20;
  s.dropped = 3;
  s.spikes = 2;
  const SimulatedRun run = RunSimulator(t1, mask, s).Run();
  ASSERT_EQ(run.droppedAcquisitions.size(), 3u);
  ASSERT_EQ(run.run.volumes.size(), 17u);
  ASSERT_EQ(run.acquisition.size(), 17u);
  EXPECT_EQ(run.motion.size(), 17u);
  for (int a : run.droppedAcquisitions)
  {
    EXPECT_EQ(std::count(run.acquisition.begin(), run.acquisition.end(), a), 0);
  }
  EXPECT_EQ(run.acquisition.front(), 0);
  EXPECT_TRUE(std::is_sorted(run.acquisition.begin(), run.acquisition.end()));
  EXPECT_EQ(run.spikes.size(), 2u);

  ScratchDir dir;
  WriteSimulatedRun(dir.Get().string(), run, s);
  std::ifstream dropped(dir.File("truth/dropped.txt"));
  std::vector<int> listed{ std::istream_iterator<int>(dropped), std::istream_iterator<int>() };
  EXPECT_EQ(listed, run.droppedAcquisitions);
  EXPECT_EQ(ReadNifti(dir.File("run.nii.gz")).series.volumes.size(), 17u);
}

TEST(RunSimulator, FmriOffsetMovesTheAnatomyInTheEpiByItsInverse)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), { 7 });
  SimulationSettings s = SmallRun();
  s.volumes = 2;
  const SimulatedRun plain = RunSimulator(t1, mask, s).Run();
  s.fmriOffset.translationMm = Eigen::Vector3d(9.0, 0.0, 0.0);
  const SimulatedRun shifted = RunSimulator(t1, mask, s).Run();
  EXPECT_LT((shifted.fmriToT1.topRightCorner<3, 1>() - Eigen::Vector3d(9, 0, 0)).norm(), 1e-9);
  auto centroidX = [](const Volume& a) {
    double sum = 0.0, weight = 0.0;
    const auto& d = a.GetGeometry().dims;
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i)
        {
          sum += a.At(i, j, k) * a.GetGeometry().IndexToWorld(Eigen::Vector3d(i, j, k)).x();
          weight += a.At(i, j, k);
        }
    return sum / weight;
  };
  // Tissue at fMRI point p sits at T1 point p + 9 mm: in the EPI it appears 9 mm lower in x.
  EXPECT_NEAR(centroidX(shifted.activation) - centroidX(plain.activation), -9.0, 0.5);
}

TEST(RunSimulator, RefusesSettingsOutsideTheirRange)
{
  const Volume t1 = Phantom();
  const Volume mask = LabelMask(PhantomAtlas(t1), { 7 });
  auto refuses = [&](auto change) {
    SimulationSettings s = SmallRun();
    change(s);
    EXPECT_THROW(RunSimulator(t1, mask, s), InputError);
  };
  refuses([](SimulationSettings& s) { s.trS = 0.0; });
  refuses([](SimulationSettings& s) { s.volumes = 0; });
  refuses([](SimulationSettings& s) { s.matrix[1] = 0; });
  refuses([](SimulationSettings& s) { s.snr = -1.0; });
  refuses([](SimulationSettings& s) { s.ar = 1.0; });
  refuses([](SimulationSettings& s) { s.dropped = s.volumes; });
  refuses([](SimulationSettings& s) { s.voxelMm[0] = std::nan(""); });
}

TEST(AtlasLabels, ResolvesNumbersAndSidecarNamesAndRefusesUnknownOnes)
{
  ScratchDir dir;
  const Volume atlas = PhantomAtlas(Phantom());
  WriteNifti(dir.File("atlas.nii.gz"), atlas);
  std::ofstream(dir.File("atlas.nii.txt")) << "7 Right_Patch 1001\n9 Left_Patch 1002\n";
  const std::vector<int> present = LabelsPresent(atlas);
  EXPECT_EQ(present, (std::vector<int>{ 7, 9 }));
  const std::string path = dir.File("atlas.nii.gz");
  EXPECT_EQ(ResolveLabels("9,7", path, present), (std::vector<int>{ 7, 9 }));
  EXPECT_EQ(ResolveLabels("right_patch, 9", path, present), (std::vector<int>{ 7, 9 }));
  EXPECT_TRUE(ResolveLabels("", path, present).empty());
  try
  {
    ResolveLabels("Precentral_L", path, present);
    ADD_FAILURE() << "an unknown name was accepted";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("unknown label 'Precentral_L'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ResolveLabels("8", path, present), InputError);
}

TEST(RunSimulatorRealData, Colin27MotorRunCarriesTheParadigmInPrecentralGyrusOnly)
{
  const std::string t1Path = DataFile("ch2.nii.gz");
  const std::string atlasPath = DataFile("aal.nii.gz");
  NEUROGLOW_REQUIRE_DATA(t1Path);
  NEUROGLOW_REQUIRE_DATA(atlasPath);
  NEUROGLOW_REQUIRE_DATA(DataFile("aal.nii.txt"));
  const Volume t1 = ReadNiftiVolume(t1Path);
  const Volume atlas = ReadNiftiVolume(atlasPath);
  const std::vector<int> labels = ResolveLabels("Precentral_L,Precentral_R", atlasPath, LabelsPresent(atlas));
  EXPECT_EQ(labels, (std::vector<int>{ 1, 2 }));
  SimulationSettings s; // the CLI defaults: 64x64x22 at 3.75 mm, 120 volumes, CNR 1, SNR 100
  s.motionMm = 0.0;     // raw voxel time courses; with motion they need motion correction first
  s.motionDeg = 0.0;
  const SimulatedRun run = RunSimulator(t1, LabelMask(atlas, labels), s).Run();
  const Separation sep = Separate(run, s);
  EXPECT_GT(sep.active, 100);
  EXPECT_GT(sep.meanActive, 0.3);
  // Outside, only noise: for 120 volumes of AR(0.3) noise against a smooth regressor the
  // null correlation has a standard deviation of about 0.12 (median |r| ~ 0.08, 99th
  // percentile ~ 0.31).
  EXPECT_LT(sep.outsideMedian, 0.12);
  EXPECT_LT(sep.outsideP99, 0.4);
  EXPECT_GT(sep.meanActive, 3.0 * sep.outsideMedian);
}
