// Brain extraction benchmark: wall time and Dice against ch2bet of ExtractBrain on the Colin27
// T1 (with its scalp) and on three copies moved by known affines (rotation, shift, scale) and
// multiplied by smooth intensity biases, each against the equally moved ch2bet mask. The
// template's own carried mask (no refinement) is the same-run peer: what the registration
// alone gives. Two copies warped non-linearly (3 and 5 mm) stand for another subject's anatomy. Prints one JSON object
// per case and a summary line. Usage: NeuroGlowBrainExtractionBenchmark DATA_DIR [band_mm dark_fraction bright_fraction
// working_mm]
#include "BrainExtraction.h"
#include "TransformVolume.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

using namespace neuroglow;

namespace
{
struct MovedCase
{
  const char* name;
  Eigen::Vector3d axis;
  double degrees;
  Eigen::Vector3d shiftMm;
  double scale;
  double biasX, biasZ; // the multiplicative bias's slope along x and z over +-90 mm
};

// Moved head's world -> original world, about a point near the brain's centre (RAS mm).
Eigen::Matrix4d MovedToOriginal(const MovedCase& c)
{
  const Eigen::Vector3d centre(0.0, -18.0, 18.0);
  const Eigen::Affine3d a = Eigen::Translation3d(centre) *
    Eigen::AngleAxisd(c.degrees * M_PI / 180.0, c.axis.normalized()) * Eigen::Scaling(1.0 / c.scale) *
    Eigen::Translation3d(-centre - c.shiftMm);
  return a.matrix();
}

Volume MovedBiased(const Volume& head, const MovedCase& c)
{
  Volume moved = TransformVolume(head, head.GetGeometry(), MovedToOriginal(c));
  const Geometry& g = moved.GetGeometry();
  for (int k = 0; k < g.dims[2]; ++k)
  {
    for (int j = 0; j < g.dims[1]; ++j)
    {
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const Eigen::Vector3d x = g.IndexToWorld(Eigen::Vector3d(i, j, k)) / 90.0;
        const double bias = 1.0 + c.biasX * std::clamp(x.x(), -1.0, 1.0) + c.biasZ * std::clamp(x.z(), -1.0, 1.0);
        moved.At(i, j, k) *= static_cast<float>(bias);
      }
    }
  }
  return moved;
}

// The head and its brain mask under a smooth non-linear warp (sinusoids of `amplitudeMm` and
// 70 mm wavelength: anatomy an affine cannot match, as another subject's would be).
std::pair<Volume, VoxelMask> Warped(const BrainTemplate& t, double amplitudeMm)
{
  const Geometry& g = t.head.GetGeometry();
  Volume warped(g);
  VoxelMask truth(g.VoxelCount(), 0);
  const Eigen::Matrix4d toIndex = g.WorldToIndex();
  const double k = 2.0 * M_PI / 70.0;
  for (int kk = 0; kk < g.dims[2]; ++kk)
  {
    for (int j = 0; j < g.dims[1]; ++j)
    {
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const Eigen::Vector3d p = g.IndexToWorld(Eigen::Vector3d(i, j, kk));
        const Eigen::Vector3d q =
          p + amplitudeMm * Eigen::Vector3d(std::sin(k * p.y()), std::sin(k * p.z() + 1.0), std::sin(k * p.x() + 2.0));
        const Eigen::Vector3d at = (toIndex * q.homogeneous()).head<3>();
        warped.At(i, j, kk) = t.head.SampleIndex(at);
        truth[warped.Offset(i, j, kk)] = t.brain.SampleIndex(at) >= 0.5f ? 1 : 0;
      }
    }
  }
  return { std::move(warped), std::move(truth) };
}

void Run(const char* name, const Volume& t1, const VoxelMask& truth, const BrainTemplate& t,
  const BrainExtractionSettings& s, const Eigen::Matrix4d& trueT1ToTemplate, double& worstDice, double& slowestS)
{
  const BrainExtractionResult r = ExtractBrain(t1, t, s);
  const double dice = Dice(r.mask, truth);
  const double carried = Dice(CarriedBrainMask(t, t1.GetGeometry(), r.t1ToTemplate), truth);
  // How far the found T1 -> template affine moves brain points from the true one (mm, max over a box).
  double errorMm = 0.0;
  for (double x : { -60.0, 60.0 })
    for (double y : { -90.0, 50.0 })
      for (double z : { -30.0, 70.0 })
      {
        const Eigen::Vector4d p(x, y, z, 1.0);
        errorMm = std::max(errorMm, ((r.t1ToTemplate - trueT1ToTemplate) * p).head<3>().norm());
      }
  std::printf("{\"case\": \"%s\", \"dice\": %.4f, \"dice_registration_only\": %.4f, \"seconds\": %.2f, "
              "\"voxels\": %zu, \"truth_voxels\": %zu, \"affine_error_mm\": %.2f, \"iterations\": %d}\n",
    name, dice, carried, r.ms / 1000.0, r.voxels, CountInside(truth), errorMm, r.iterations);
  std::fflush(stdout);
  worstDice = std::min(worstDice, dice);
  slowestS = std::max(slowestS, r.ms / 1000.0);
}
} // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: %s DATA_DIR [band_mm dark_fraction bright_fraction working_mm]\n", argv[0]);
    return 2;
  }
  BrainExtractionSettings s;
  if (argc >= 6)
  {
    s.edgeBandMm = std::atof(argv[2]);
    s.darkFraction = std::atof(argv[3]);
    s.brightFraction = std::atof(argv[4]);
    s.workingMm = std::atof(argv[5]);
  }
  const BrainTemplate t = ReadBrainTemplate(argv[1]);
  std::printf("{\"settings\": {\"band_mm\": %.2f, \"dark_fraction\": %.2f, \"bright_fraction\": %.2f, "
              "\"working_mm\": %.1f}, \"hardware_threads\": %u}\n",
    s.edgeBandMm, s.darkFraction, s.brightFraction, s.workingMm, std::thread::hardware_concurrency());
  double worst = 1.0, slowest = 0.0;
  Run("ch2", t.head, CarriedBrainMask(t, t.head.GetGeometry(), Eigen::Matrix4d::Identity()), t, s,
    Eigen::Matrix4d::Identity(), worst, slowest);
  const MovedCase cases[] = {
    { "moved_10deg_10mm_x1.08_bias20", Eigen::Vector3d(0.3, 1, 0.2), 10.0, Eigen::Vector3d(10, -6, 4), 1.08, 0.2, 0.0 },
    { "moved_12deg_8mm_x0.92_bias15z", Eigen::Vector3d(1, 0.2, 0), -12.0, Eigen::Vector3d(-8, 5, -3), 0.92, 0.0, 0.15 },
    { "moved_8deg_12mm_x1.05_bias25xz", Eigen::Vector3d(0, 0.3, 1), 8.0, Eigen::Vector3d(4, 9, 7), 1.05, -0.15, 0.2 },
  };
  for (const MovedCase& c : cases)
  {
    const Eigen::Matrix4d moved = MovedToOriginal(c);
    const Volume subject = MovedBiased(t.head, c);
    Run(c.name, subject, CarriedBrainMask(t, subject.GetGeometry(), moved), t, s, moved, worst, slowest);
  }
  for (double amplitude : { 3.0, 5.0 })
  {
    const auto [subject, truth] = Warped(t, amplitude);
    const std::string name = "warped_" + std::to_string(static_cast<int>(amplitude)) + "mm";
    // No single affine is true here: the error column compares with the identity.
    Run(name.c_str(), subject, truth, t, s, Eigen::Matrix4d::Identity(), worst, slowest);
  }
  std::printf("{\"summary\": {\"worst_dice\": %.4f, \"slowest_s\": %.2f, \"target_dice\": 0.9}}\n", worst, slowest);
  return worst >= 0.9 ? 0 : 1;
}
