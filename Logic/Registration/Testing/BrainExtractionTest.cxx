#include "BrainExtraction.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "TestData.h"
#include "TransformVolume.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

using namespace neuroglow;
using neuroglow::testing::DataFile;

namespace
{
// A known affine of about 10 degrees, 10 mm and 8% scale: world of the moved head -> world of
// the original (about the template's brain centre, RAS mm).
Eigen::Matrix4d MovedToOriginal(const Eigen::Vector3d& axis, double degrees, const Eigen::Vector3d& shiftMm,
  double scale, const Eigen::Vector3d& centre)
{
  Eigen::Affine3d a = Eigen::Translation3d(centre) * Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()) *
    Eigen::Scaling(1.0 / scale) * Eigen::Translation3d(-centre - shiftMm);
  return a.matrix();
}

// The Colin27 head moved by `movedToOriginal` and multiplied by a smooth bias field (1 +
// bias along x over the head's half width), on the original grid.
Volume MovedBiasedHead(const Volume& head, const Eigen::Matrix4d& movedToOriginal, double bias)
{
  Volume moved = TransformVolume(head, head.GetGeometry(), movedToOriginal);
  const Geometry& g = moved.GetGeometry();
  for (int k = 0; k < g.dims[2]; ++k)
  {
    for (int j = 0; j < g.dims[1]; ++j)
    {
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const double x = g.IndexToWorld(Eigen::Vector3d(i, j, k)).x();
        moved.At(i, j, k) *= static_cast<float>(1.0 + bias * std::clamp(x / 90.0, -1.0, 1.0));
      }
    }
  }
  return moved;
}

const BrainTemplate& Colin27Template()
{
  static const BrainTemplate t = ReadBrainTemplate(std::filesystem::path(DataFile("ch2.nii.gz")).parent_path());
  return t;
}

// A synthetic head on a 2 mm grid: an ellipsoid brain (grey 80 around white 110), a dark
// skull (15) and a bright scalp (170) around it, air 0; `worldToHead` places it.
struct Phantom
{
  Volume head;
  VoxelMask brain;
};
Phantom SyntheticHead(const Eigen::Matrix4d& worldToHead)
{
  Geometry g;
  g.dims = { 70, 80, 70 };
  g.spacing = { 2.0, 2.0, 2.0 };
  g.origin = { -69.0, -79.0, -69.0 };
  Phantom p{ Volume(g), VoxelMask(g.VoxelCount(), 0) };
  for (int k = 0; k < g.dims[2]; ++k)
  {
    for (int j = 0; j < g.dims[1]; ++j)
    {
      for (int i = 0; i < g.dims[0]; ++i)
      {
        const Eigen::Vector3d x = (worldToHead * g.IndexToWorld(Eigen::Vector3d(i, j, k)).homogeneous()).head<3>();
        const double r = std::sqrt(std::pow(x.x() / 55.0, 2) + std::pow(x.y() / 65.0, 2) + std::pow(x.z() / 50.0, 2));
        const double mm = (r - 1.0) * 55.0; // roughly mm outside the brain's surface
        float value = 0.0f;
        if (mm <= 0.0)
        {
          value = mm > -4.0 ? 80.0f : 110.0f;
          p.brain[p.head.Offset(i, j, k)] = 1;
        }
        else if (mm <= 3.0)
        {
          value = 25.0f; // CSF
        }
        else if (mm <= 9.0)
        {
          value = 15.0f; // bone
        }
        else if (mm <= 14.0)
        {
          value = 170.0f; // scalp
        }
        p.head.At(i, j, k) = value;
      }
    }
  }
  return p;
}
} // namespace

TEST(BrainExtraction, FindsAMovedAndScaledSyntheticBrainInsideItsSkullAndScalp)
{
  const Phantom tmpl = SyntheticHead(Eigen::Matrix4d::Identity());
  BrainTemplate t{ tmpl.head, MaskVolume(tmpl.head.GetGeometry(), tmpl.brain) };
  const Eigen::Matrix4d moved =
    MovedToOriginal(Eigen::Vector3d(1, 1, 0), 10.0, Eigen::Vector3d(8, -6, 5), 1.08, Eigen::Vector3d::Zero());
  const Phantom subject = SyntheticHead(moved);
  ASSERT_LT(Dice(subject.brain, tmpl.brain), 0.85); // the move is far from nothing

  std::vector<double> progress;
  const BrainExtractionResult r = ExtractBrain(subject.head, t, {}, [&](double f) { progress.push_back(f); });
  // The refinement finds the edge on the T1's intensities, beyond what the registration gives.
  const double registered = Dice(CarriedBrainMask(t, subject.head.GetGeometry(), r.t1ToTemplate), subject.brain);
  EXPECT_GT(Dice(r.mask, subject.brain), std::max(0.97, registered));
  // The T1 -> template affine is the move: a brain point lands where it came from (the shells
  // of constant intensity leave the coarse MI a little slack: within two voxels).
  const Eigen::Vector3d probe(30.0, 20.0, -15.0);
  EXPECT_LT(((r.t1ToTemplate - moved) * probe.homogeneous()).norm(), 4.0);
  EXPECT_GT(registered, 0.9);
  ASSERT_FALSE(progress.empty());
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
}

TEST(BrainExtraction, Colin27WithItsScalpGivesItsOwnBrainMask)
{
  const BrainTemplate& t = Colin27Template();
  const BrainExtractionResult r = ExtractBrain(t.head, t);
  const VoxelMask truth = CarriedBrainMask(t, t.head.GetGeometry(), Eigen::Matrix4d::Identity());
  const double dice = Dice(r.mask, truth);
  EXPECT_GT(dice, 0.9);
  std::printf("Colin27: Dice %.4f against ch2bet, %zu voxels, %.0f ms\n", dice, r.voxels, r.ms);
}

TEST(BrainExtraction, Colin27MovedScaledAndBiasedGivesTheEquallyMovedBrainMask)
{
  const BrainTemplate& t = Colin27Template();
  const Eigen::Vector3d centre(0.0, -18.0, 18.0); // near the brain's centre in Colin27's world
  const Eigen::Matrix4d moved =
    MovedToOriginal(Eigen::Vector3d(0.3, 1, 0.2), 10.0, Eigen::Vector3d(10, -6, 4), 1.08, centre);
  const Volume subject = MovedBiasedHead(t.head, moved, 0.2);
  const VoxelMask truth = CarriedBrainMask(t, subject.GetGeometry(), moved);
  const VoxelMask unmoved = CarriedBrainMask(t, subject.GetGeometry(), Eigen::Matrix4d::Identity());
  ASSERT_LT(Dice(truth, unmoved), 0.85); // the template's own mask would not do

  const BrainExtractionResult r = ExtractBrain(subject, t);
  const double dice = Dice(r.mask, truth);
  EXPECT_GT(dice, 0.9);
  std::printf("moved Colin27: Dice %.4f against the moved ch2bet, %.0f ms\n", dice, r.ms);
}

TEST(BrainExtraction, BrainOnlyKeepsTheT1InsideTheMaskAndZeroesTheRest)
{
  Geometry g;
  g.dims = { 3, 1, 1 };
  Volume t1(g);
  t1.Data() = { 5.0f, 6.0f, 7.0f };
  const Volume brain = BrainOnly(t1, { 0, 1, 0 });
  EXPECT_EQ(brain.Data(), (std::vector<float>{ 0.0f, 6.0f, 0.0f }));
  EXPECT_EQ(MaskVolume(g, { 1, 0, 1 }).Data(), (std::vector<float>{ 1.0f, 0.0f, 1.0f }));
}

TEST(BrainExtraction, AMissingTemplateIsOneClearLine)
{
  const std::string message =
    neuroglow::testing::InputErrorOf([] { ReadBrainTemplate("/nonexistent-template-folder"); });
  EXPECT_NE(message.find("/nonexistent-template-folder/ch2.nii.gz"), std::string::npos) << message;
  EXPECT_NE(message.find("--brain-template"), std::string::npos) << message;
}

TEST(BrainExtraction, RefusesAConstantT1)
{
  Geometry g;
  g.dims = { 20, 20, 20 };
  Volume flat(g);
  std::fill(flat.Data().begin(), flat.Data().end(), 3.0f);
  const Phantom tmpl = SyntheticHead(Eigen::Matrix4d::Identity());
  const BrainTemplate t{ tmpl.head, MaskVolume(tmpl.head.GetGeometry(), tmpl.brain) };
  EXPECT_THROW(ExtractBrain(flat, t), InputError);
}
