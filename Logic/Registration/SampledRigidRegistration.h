#pragma once
// Rigid registration of one volume after another to a fixed reference, at a cost that does
// not grow with the grid: Gauss-Newton in the inverse-compositional form (Baker & Matthews
// 2004) on a fixed set of sample points chosen once from the reference's mask.
//
// The reference is fixed for the whole run, so everything on its side is computed once:
// its pyramid, the sample points of each level spread over the mask (each at a random place
// inside its voxel), their values, their world gradients and the 6 Jacobian columns of a
// small rigid update (rotation about the centre, radians; translation, mm), and so the
// Gauss-Newton Hessian. Per volume the moving volume is smoothed and halved once (O(grid),
// a few ms on a whole-brain grid); per iteration it is only sampled (trilinear) at the
// transformed points, so an iteration costs O(points), whatever the grid.
//
// Cost (mean squares): mean over the points of (gain * moving(T x) - reference(x))^2, the
// moving volume gain-levelled as the ITK path does. Correlation: the gain and an offset are
// fitted at every iteration instead, and the metric is 1 - r^2 (ITK's correlation metric
// plus one). Both volumes are smoothed by a Gaussian of 0.7 voxel at the finest level: with
// the raw 3.75 mm voxels the trilinear interpolation's position-dependent blur moved the
// metric's minimum 0.2 mm from the simulator's truth. The iteration ends at its fixed point
// (the reference-gradient-weighted residual is zero), not at the metric's minimum; the two
// differ where the volumes differ by more than a motion, and the fixed point was measured
// nearer the truth (as ITK's smoothed moving gradient is); so a step is refused only when it
// raises the metric by half (divergence), and then the damping grows. The reported metric is
// that of the unsmoothed volumes.

#include "Volume.h"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <vector>

namespace neuroglow
{

struct SampledRegistrationSettings
{
  int levels = 2;               // pyramid levels: shrink 2^(levels-1) .. 1
  int points = 6000;            // sample points per level (all the level's mask when it has fewer)
  int iterations = 25;          // Gauss-Newton steps per level, at most
  double smoothingVoxels = 0.7; // Gaussian sigma applied to both volumes before the finest level
  double minStepMm = 0.003;     // converged when a step moves the tissue (RMS) by less
  double radiusMm = 50.0;       // RMS radius of the tissue about the centre, for the step size
  bool correlation = false;     // fit gain and offset per iteration (1 - r^2) instead of mean squares
  unsigned seed = 1;            // placement of the points inside their strata
};

struct SampledRegistrationResult
{
  Eigen::Matrix4d motion = Eigen::Matrix4d::Identity(); // reference world -> volume world
  double metric = 0.0;                                  // finest level, at `motion`: mean squares, or 1 - r^2
  int iterations = 0;                                   // summed over the levels
  bool converged = false;                               // the finest level stopped on step size, not on its budget
  std::size_t validPoints = 0;                          // finest-level points that fell inside the volume
};

class SampledRigidRegistration
{
public:
  /// `mask` is on the reference's grid (1 inside). Rotations are about `centreMm` (world).
  /// A coarse level with fewer than 64 mask points is left out (a small field of view);
  /// throws InputError when the finest has fewer.
  SampledRigidRegistration(const Volume& reference, const std::vector<unsigned char>& mask,
    const Eigen::Vector3d& centreMm, const SampledRegistrationSettings& settings);

  /// Finds the motion (reference world -> `volume` world) from `initial`. `gain` scales the
  /// volume's intensities (mean squares only). `volume` must be on the reference's grid.
  /// Throws std::runtime_error when fewer than a tenth of the points fall inside the volume.
  SampledRegistrationResult Register(const Volume& volume, double gain, const Eigen::Matrix4d& initial) const;

  /// The metric of `volume` at `motion` over the finest level's points, unsmoothed (as
  /// Register reports it).
  double Metric(const Volume& volume, double gain, const Eigen::Matrix4d& motion) const;

  /// Sample points of a level (0 = coarsest): what one iteration costs.
  std::size_t PointCount(int level) const { return this->Levels.at(level).world.size(); }
  /// The levels in use (see the constructor).
  int LevelCount() const { return static_cast<int>(this->Levels.size()); }

  using Jacobian = Eigen::Matrix<double, 6, 1>; // d value / d (rotation rad, translation mm)
  using Hessian = Eigen::Matrix<double, 6, 6>;

private:
  struct Level
  {
    int shrink = 1;
    std::vector<Eigen::Vector3d> world; // reference world mm of each point
    std::vector<double> value;          // the (smoothed) reference's value there
    std::vector<double> rawValue;       // the unsmoothed reference's, for the reported metric
    std::vector<Jacobian> jacobian;
  };
  struct Evaluation
  {
    double metric = 0.0;
    std::size_t valid = 0;
    Hessian hessian = Hessian::Zero();
    Jacobian gradient = Jacobian::Zero(); // half the cost's gradient (times the point count)
  };

  static Level BuildLevel(const Volume& image, const Volume& raw, const std::vector<unsigned char>& mask,
    const std::array<int, 3>& fineDims, int shrink, const Eigen::Vector3d& centreMm,
    const SampledRegistrationSettings& settings);
  Evaluation Evaluate(const Level& level, const std::vector<double>& values, const Volume& image, double gain,
    const Eigen::Matrix4d& motion, std::vector<double>& sampled) const;
  int RunLevel(const Level& level, const Volume& image, double gain, Eigen::Matrix4d& motion,
    SampledRegistrationResult& result) const;
  Eigen::Matrix4d Update(const Jacobian& step) const;

  SampledRegistrationSettings Settings;
  Eigen::Vector3d CentreMm;
  std::vector<Level> Levels; // coarsest first
};

} // namespace neuroglow
