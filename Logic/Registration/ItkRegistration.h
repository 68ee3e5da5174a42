#pragma once
// The boundary to ITK's v4 registration framework and its resampler, in plain types only
// (ITK bundles its own Eigen, which must not meet the system Eigen of the rest of NeuroGlow
// in one translation unit; see Core/ItkNifti.h). All ITK templates of registration are
// instantiated in ItkRegistration.cxx and nowhere else.
//
// Images are non-owning views. Their world frame is whatever the caller uses (NeuroGlow
// passes RAS mm): registration does not care which, and a transform found in RAS is the
// RAS transform, so no LPS conversion happens here.

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace neuroglow::itkbridge
{

struct ImageView
{
  std::array<int, 3> dims{ 0, 0, 0 };
  std::array<double, 3> spacing{ 1.0, 1.0, 1.0 };               // mm
  std::array<double, 3> origin{ 0.0, 0.0, 0.0 };                // world mm of voxel (0,0,0)'s centre
  std::array<double, 9> direction{ 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // row-major; columns = axes
  const float* voxels = nullptr;                                // i fastest, then j, k
};

/// 3x4 row-major affine: fixed-image world point -> moving-image world point (mm).
using Affine3x4 = std::array<double, 12>;
constexpr Affine3x4 IdentityAffine{ 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };

enum class MetricKind
{
  MeanSquares,
  Correlation,
  MattesMutualInformation
};

enum class TransformKind
{
  Rigid, // versor rigid: 3 rotations + 3 translations
  Affine // 12 parameters
};

/// One level of the resolution pyramid, coarsest first.
struct PyramidLevel
{
  int shrink = 1;           // both images shrunk by this factor per axis
  double sigmaVoxels = 0.0; // Gaussian smoothing before shrinking, in voxels of that image
  int iterations = 100;     // optimizer iterations at most
};

struct RegistrationRequest
{
  MetricKind metric = MetricKind::MeanSquares;
  TransformKind transform = TransformKind::Rigid;
  std::vector<PyramidLevel> levels{ { 2, 1.0, 30 }, { 1, 0.0, 30 } };
  double samplingFraction = 1.0;                 // of the fixed voxels (inside the mask); < 1: random
  unsigned randomSeed = 1;                       // for random sampling: the same inputs give the same result
  int histogramBins = 32;                        // Mattes MI
  double maxStepMm = 1.0;                        // first step length of the optimizer (regular-step GD)
  double minStepMm = 0.005;                      // converged when the step falls below this
  double relaxation = 0.5;                       // step shrink on a direction change
  double radiusMm = 50.0;                        // rotation (rad) and matrix entries are scaled by this to mm
  std::array<double, 3> centre{ 0.0, 0.0, 0.0 }; // rotation centre, fixed world mm
  Affine3x4 initial = IdentityAffine;
  /// Called after every optimizer iteration: level (0 = coarsest), iteration, metric value.
  std::function<void(int, int, double)> onIteration;
};

struct RegistrationResult
{
  Affine3x4 transform = IdentityAffine; // fixed world -> moving world
  double metric = 0.0;                  // final metric value at the finest level
  int iterations = 0;                   // summed over the levels
  bool converged = false;               // finest level stopped on step size, not on its budget
  std::string stopReason;               // ITK's description of the finest level's stop
};

/// Registers `moving` to `fixed`: finds T minimising the metric of fixed(x) against
/// moving(T x) over the fixed voxels inside `fixedMask` (same grid as fixed; empty: all).
/// Throws std::runtime_error with ITK's message when ITK fails (e.g. too few samples).
RegistrationResult Register(const ImageView& fixed, const std::vector<unsigned char>& fixedMask,
  const ImageView& moving, const RegistrationRequest& request);

/// `image` Gaussian-smoothed (sigma = spacing / 2 per axis, anti-aliasing) and linearly
/// resampled to isotropic `spacingMm` voxels over the same world box.
struct OwnedImage
{
  ImageView view; // points into voxels
  std::vector<float> voxels;
};
OwnedImage SmoothAndResample(const ImageView& image, double spacingMm);

/// Windowed-sinc (Lanczos, radius 3 voxels) resampling: each target voxel at world p takes
/// source(targetToSource p); `outside` where the kernel's centre falls off the source.
std::vector<float> ResampleWindowedSinc(
  const ImageView& source, const ImageView& targetGrid, const Affine3x4& targetToSource, float outside);

} // namespace neuroglow::itkbridge
