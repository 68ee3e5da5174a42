#include "SampledRigidRegistration.h"

#include "HalfResolution.h"
#include "InputError.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace neuroglow
{
namespace
{
constexpr std::size_t MinimumPoints = 64;
// A step is refused only when it raises the metric by more than this factor: a step
// that diverges. Smaller rises are the iteration moving to its fixed point, which is not
// the metric's minimum (see the header) but was measured closer to the truth.
constexpr double DivergenceFactor = 1.5;

Volume Smoothed(const Volume& volume, double sigmaVoxels)
{
  return sigmaVoxels > 0.0 ? GaussianSmoothed(volume, sigmaVoxels) : volume;
}

// Trilinear value of component 0 at a continuous voxel index; false when the index is off
// the voxel centres' box (the registration leaves such a point out, as ITK does).
bool Trilinear(const Volume& v, const Eigen::Vector3d& ijk, double& value)
{
  const auto& d = v.GetGeometry().dims;
  int i0[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    if (!(ijk[a] >= 0.0 && ijk[a] <= d[a] - 1))
    {
      return false;
    }
    i0[a] = std::min(static_cast<int>(ijk[a]), std::max(d[a] - 2, 0));
    f[a] = ijk[a] - i0[a];
  }
  const std::size_t sx = d[0] > 1 ? 1 : 0;
  const std::size_t sy = d[1] > 1 ? static_cast<std::size_t>(d[0]) : 0;
  const std::size_t sz = d[2] > 1 ? static_cast<std::size_t>(d[0]) * d[1] : 0;
  const float* p = v.Data().data() + v.Offset(i0[0], i0[1], i0[2]);
  const double c00 = p[0] + f[0] * (p[sx] - p[0]);
  const double c10 = p[sy] + f[0] * (p[sy + sx] - p[sy]);
  const double c01 = p[sz] + f[0] * (p[sz + sx] - p[sz]);
  const double c11 = p[sz + sy] + f[0] * (p[sz + sy + sx] - p[sz + sy]);
  const double c0 = c00 + f[1] * (c10 - c00);
  const double c1 = c01 + f[1] * (c11 - c01);
  value = c0 + f[2] * (c1 - c0);
  return true;
}

// Offsets of the voxels inside the level's mask (the full-resolution mask at the level
// voxel's position) and away from the grid's edge, where a central difference exists.
std::vector<std::size_t> Candidates(
  const Volume& image, const std::vector<unsigned char>& mask, const std::array<int, 3>& fineDims, int shrink)
{
  const auto& d = image.GetGeometry().dims;
  std::vector<std::size_t> out;
  for (int k = 1; k + 1 < d[2]; ++k)
  {
    for (int j = 1; j + 1 < d[1]; ++j)
    {
      for (int i = 1; i + 1 < d[0]; ++i)
      {
        const std::size_t fine = static_cast<std::size_t>(shrink) *
          (i + static_cast<std::size_t>(fineDims[0]) * (j + static_cast<std::size_t>(fineDims[1]) * k));
        if (mask[fine])
        {
          out.push_back(image.Offset(i, j, k));
        }
      }
    }
  }
  return out;
}

// `count` of the candidates (raster order) spread over them: the list cut into `count`
// strata of equal length and one taken at random from each, so the points cover the
// whole mask evenly whatever its size.
std::vector<std::size_t> Spread(const std::vector<std::size_t>& candidates, std::size_t count, unsigned seed)
{
  if (candidates.size() <= count)
  {
    return candidates;
  }
  std::mt19937 random(seed);
  std::vector<std::size_t> out;
  out.reserve(count);
  const double stride = static_cast<double>(candidates.size()) / static_cast<double>(count);
  std::uniform_real_distribution<double> within(0.0, 1.0);
  for (std::size_t s = 0; s < count; ++s)
  {
    const auto pick = static_cast<std::size_t>((static_cast<double>(s) + within(random)) * stride);
    out.push_back(candidates[std::min(pick, candidates.size() - 1)]);
  }
  return out;
}
} // namespace

SampledRigidRegistration::SampledRigidRegistration(const Volume& reference, const std::vector<unsigned char>& mask,
  const Eigen::Vector3d& centreMm, const SampledRegistrationSettings& settings)
  : Settings(settings)
  , CentreMm(centreMm)
{
  if (settings.levels < 1 || settings.levels > 4 || settings.points < static_cast<int>(MinimumPoints) ||
    settings.iterations < 1 || !(settings.minStepMm > 0.0) || mask.size() != reference.GetGeometry().VoxelCount())
  {
    throw InputError("sampled registration: levels 1-4, at least 64 points, iterations >= 1, min step > 0, "
                     "and a mask on the reference's grid");
  }
  Volume image = Smoothed(reference, settings.smoothingVoxels);
  std::vector<Volume> pyramid;
  for (int l = 0; l < settings.levels; ++l)
  {
    if (l > 0)
    {
      image = HalfResolution(image);
    }
    pyramid.push_back(image);
  }
  for (int l = settings.levels - 1; l >= 0; --l)
  {
    const Volume& raw = l == 0 ? reference : pyramid[l]; // the unsmoothed values, finest level
    Level level = BuildLevel(pyramid[l], raw, mask, reference.GetGeometry().dims, 1 << l, centreMm, settings);
    // A coarse level of a small field of view may have too few points to be stable: the
    // registration then starts at the next finer one. The finest must have them.
    if (level.world.size() >= MinimumPoints)
    {
      this->Levels.push_back(std::move(level));
    }
    else if (l == 0)
    {
      throw InputError("sampled registration: the mask has fewer than 64 points away from the grid's edge");
    }
  }
}

SampledRigidRegistration::Level SampledRigidRegistration::BuildLevel(const Volume& image, const Volume& raw,
  const std::vector<unsigned char>& mask, const std::array<int, 3>& fineDims, int shrink,
  const Eigen::Vector3d& centreMm, const SampledRegistrationSettings& settings)
{
  const Geometry& g = image.GetGeometry();
  // World gradient = (index -> world linear part)^-T * index gradient.
  const Eigen::Matrix3d toWorld = g.IndexToWorld().topLeftCorner<3, 3>();
  const Eigen::Matrix3d gradientToWorld = toWorld.inverse().transpose();
  const std::array<std::size_t, 3> stride{ 1, static_cast<std::size_t>(g.dims[0]),
    static_cast<std::size_t>(g.dims[0]) * static_cast<std::size_t>(g.dims[1]) };
  const std::vector<std::size_t> chosen = Spread(Candidates(image, mask, fineDims, shrink),
    static_cast<std::size_t>(settings.points), settings.seed + static_cast<unsigned>(shrink));
  Level level;
  level.shrink = shrink;
  // Each point at a random place inside its voxel, the reference interpolated there as the
  // moving volume is: with points on the reference's voxel
  // centres only the moving side would be smoothed by the interpolation, which pulls the
  // estimate towards whole-voxel shifts.
  std::mt19937 random(settings.seed * 7919u + static_cast<unsigned>(shrink));
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  for (const std::size_t offset : chosen)
  {
    const Eigen::Vector3d index(static_cast<double>(offset % stride[1]) + jitter(random),
      static_cast<double>((offset / stride[1]) % static_cast<std::size_t>(g.dims[1])) + jitter(random),
      static_cast<double>(offset / stride[2]) + jitter(random));
    double value = 0.0, rawValue = 0.0;
    Eigen::Vector3d indexGradient;
    bool inside = Trilinear(image, index, value) && Trilinear(raw, index, rawValue);
    for (int a = 0; a < 3; ++a)
    {
      // Difference across one voxel centred on the point (it stays inside: the voxel is
      // at least one voxel from the edge and the point within half a voxel of it).
      double plus = 0.0, minus = 0.0;
      inside = inside && Trilinear(image, index + 0.5 * Eigen::Vector3d::Unit(a), plus) &&
        Trilinear(image, index - 0.5 * Eigen::Vector3d::Unit(a), minus);
      indexGradient[a] = plus - minus;
    }
    if (!inside)
    {
      continue;
    }
    const Eigen::Vector3d gradient = gradientToWorld * indexGradient; // per mm
    const Eigen::Vector3d world = g.IndexToWorld(index);
    // d value / d rotation w (small, about the centre): gradient . (w x r) = w . (r x gradient).
    Jacobian jacobian;
    jacobian << (world - centreMm).cross(gradient), gradient;
    level.world.push_back(world);
    level.value.push_back(value);
    level.rawValue.push_back(rawValue);
    level.jacobian.push_back(jacobian);
  }
  return level;
}

SampledRigidRegistration::Evaluation SampledRigidRegistration::Evaluate(const Level& level,
  const std::vector<double>& values, const Volume& image, double gain, const Eigen::Matrix4d& motion,
  std::vector<double>& sampled) const
{
  const Eigen::Matrix4d toIndex = image.GetGeometry().WorldToIndex() * motion;
  const Eigen::Matrix3d a = toIndex.topLeftCorner<3, 3>();
  const Eigen::Vector3d b = toIndex.topRightCorner<3, 1>();
  const std::size_t n = level.world.size();
  sampled.resize(n);
  Evaluation e;
  double sumM = 0.0, sumF = 0.0, sumMM = 0.0, sumMF = 0.0, sumFF = 0.0;
  for (std::size_t p = 0; p < n; ++p)
  {
    double m = 0.0;
    if (!Trilinear(image, a * level.world[p] + b, m))
    {
      sampled[p] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    sampled[p] = m;
    const double f = values[p];
    ++e.valid;
    sumM += m;
    sumF += f;
    sumMM += m * m;
    sumMF += m * f;
    sumFF += f * f;
  }
  if (e.valid < std::max(MinimumPoints, n / 10))
  {
    throw std::runtime_error(
      "only " + std::to_string(e.valid) + " of " + std::to_string(n) + " sample points fall inside the volume");
  }
  // The intensity model moving' = scale * moving + offset: the gain (mean squares) or the
  // least-squares fit (correlation; then the mean residual^2 over the variance is 1 - r^2).
  const double count = static_cast<double>(e.valid);
  double scale = gain, offset = 0.0, normaliser = count;
  if (this->Settings.correlation)
  {
    const double varM = sumMM - sumM * sumM / count, cov = sumMF - sumM * sumF / count;
    scale = varM > 0.0 ? cov / varM : 0.0;
    offset = (sumF - scale * sumM) / count;
    normaliser = std::max(sumFF - sumF * sumF / count, std::numeric_limits<double>::min());
  }
  double sumSquares = 0.0;
  for (std::size_t p = 0; p < n; ++p)
  {
    if (std::isnan(sampled[p]))
    {
      continue;
    }
    const double r = scale * sampled[p] + offset - values[p];
    const Jacobian& j = level.jacobian[p];
    sumSquares += r * r;
    e.gradient += r * j;
    e.hessian.selfadjointView<Eigen::Lower>().rankUpdate(j);
  }
  e.hessian = e.hessian.selfadjointView<Eigen::Lower>();
  e.metric = sumSquares / normaliser;
  return e;
}

// The small rigid update W(x) = c + R(w) (x - c) + t, step = (w rad, t mm).
Eigen::Matrix4d SampledRigidRegistration::Update(const Jacobian& step) const
{
  const Eigen::Vector3d w = step.head<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d r =
    angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  Eigen::Matrix4d update = Eigen::Matrix4d::Identity();
  update.topLeftCorner<3, 3>() = r;
  update.topRightCorner<3, 1>() = this->CentreMm - r * this->CentreMm + step.tail<3>();
  return update;
}

int SampledRigidRegistration::RunLevel(const Level& level, const Volume& image, double gain, Eigen::Matrix4d& motion,
  SampledRegistrationResult& result) const
{
  std::vector<double> sampled;
  Evaluation current = this->Evaluate(level, level.value, image, gain, motion, sampled);
  double damping = 1e-3; // Levenberg-Marquardt, relative to the Hessian's diagonal
  const double r2 = this->Settings.radiusMm * this->Settings.radiusMm;
  result.converged = false;
  int iteration = 0;
  while (iteration < this->Settings.iterations)
  {
    ++iteration;
    Hessian damped = current.hessian;
    damped.diagonal() *= 1.0 + damping;
    const Jacobian step = damped.ldlt().solve(current.gradient);
    if (!step.allFinite())
    {
      throw std::runtime_error("the reference has no gradient at the sample points");
    }
    // RMS displacement of the step over a sphere of the tissue's radius (Jenkinson 1999).
    const double stepMm = std::sqrt(step.tail<3>().squaredNorm() + 0.4 * r2 * step.head<3>().squaredNorm());
    const Eigen::Matrix4d candidate = motion * this->Update(step).inverse();
    const Evaluation next = this->Evaluate(level, level.value, image, gain, candidate, sampled);
    if (next.metric <= DivergenceFactor * current.metric)
    {
      motion = candidate;
      current = next;
      damping = std::max(damping * 0.1, 1e-6);
    }
    else
    {
      damping *= 10.0; // refused: a shorter step
    }
    if (stepMm < this->Settings.minStepMm)
    {
      result.converged = true;
      break;
    }
  }
  result.metric = current.metric;
  result.validPoints = current.valid;
  return iteration;
}

double SampledRigidRegistration::Metric(const Volume& volume, double gain, const Eigen::Matrix4d& motion) const
{
  std::vector<double> sampled;
  const Level& finest = this->Levels.back();
  return this->Evaluate(finest, finest.rawValue, volume, gain, motion, sampled).metric;
}

SampledRegistrationResult SampledRigidRegistration::Register(
  const Volume& volume, double gain, const Eigen::Matrix4d& initial) const
{
  // The moving volume's pyramid, finest first: halves[h] is shrink 2^(h+1).
  const Volume fine = Smoothed(volume, this->Settings.smoothingVoxels);
  std::vector<Volume> halves;
  while ((2 << halves.size()) <= this->Levels.front().shrink)
  {
    halves.push_back(HalfResolution(halves.empty() ? fine : halves.back()));
  }
  SampledRegistrationResult result;
  result.motion = initial;
  for (const Level& level : this->Levels)
  {
    int h = -1;
    for (int shrink = level.shrink; shrink > 1; shrink /= 2)
    {
      ++h;
    }
    const Volume& image = h < 0 ? fine : halves[static_cast<std::size_t>(h)];
    result.iterations += this->RunLevel(level, image, gain, result.motion, result);
  }
  // Reported on the unsmoothed volumes, as the ITK path's metric (the smoothed one varies
  // more with the motion, which the metric-jump flag would mistake for a bad volume).
  result.metric = this->Metric(volume, gain, result.motion);
  return result;
}

} // namespace neuroglow
