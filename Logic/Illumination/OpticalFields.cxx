#include "OpticalFields.h"

#include "InputError.h"

#include <vtkSMPTools.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace neuroglow
{
namespace
{

/// A transfer-function property tabulated at nodes lo, lo + step, ..., linear in between,
/// clamped at both ends (as VTK's functions clamp).
struct Table
{
  double lo = 0.0, step = 1.0;
  std::vector<double> values;

  double IndexOf(double x) const
  {
    const double t = (x - this->lo) / this->step;
    return std::clamp(t, 0.0, static_cast<double>(this->values.size() - 1));
  }
  double operator()(double x) const
  {
    const double t = this->IndexOf(x);
    const std::size_t i = std::min(static_cast<std::size_t>(t), this->values.size() - 1);
    const std::size_t j = std::min(i + 1, this->values.size() - 1);
    const double f = t - i;
    return this->values[i] * (1.0 - f) + this->values[j] * f;
  }
};

Table TabulateExtinction(const Volume& t1, const TransferFunction& tf, double unitMm)
{
  if (t1.Empty() || t1.GetComponents() != 1)
  {
    throw InputError("LAO: the anatomy must be a non-empty scalar volume");
  }
  const auto& v = t1.Data();
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  bool integers = true;
  for (const float x : v)
  {
    if (!std::isfinite(x))
    {
      throw InputError("LAO: the anatomy holds a non-finite voxel value");
    }
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    integers = integers && x == std::floor(x);
  }
  const double unit = unitMm > 0.0 ? unitMm : tf.GetUnitDistanceMm();
  const double scale = tf.GetUnitDistanceMm() / unit; // Extinction() is per the TF's own unit
  Table t;
  t.lo = lo;
  const double span = static_cast<double>(hi) - lo;
  const int nodes = (integers && span < 65536.0) ? static_cast<int>(span) + 1 : 8192;
  t.step = nodes > 1 ? span / (nodes - 1) : 1.0;
  t.values.resize(nodes);
  for (int n = 0; n < nodes; ++n)
  {
    t.values[n] = tf.Extinction(t.lo + n * t.step) * scale;
  }
  return t;
}

/// Emission colour * opacity of the emission TF at nodes over its range.
struct EmissionTable
{
  Table r, g, b, alpha;
  std::vector<int> emittingPrefix; // emittingPrefix[n] = nodes < n with opacity > 0

  /// True when some value in [x0, x1] has non-zero opacity.
  bool EmitsWithin(double x0, double x1) const
  {
    const double t0 = this->alpha.IndexOf(x0), t1 = this->alpha.IndexOf(x1);
    const auto first = static_cast<std::size_t>(std::floor(t0));
    const auto last = std::min(static_cast<std::size_t>(std::ceil(t1)), this->alpha.values.size() - 1);
    return this->emittingPrefix[last + 1] - this->emittingPrefix[first] > 0;
  }
};

EmissionTable TabulateEmission(const TransferFunction& tf)
{
  const auto range = tf.Range();
  const int nodes = 4096;
  EmissionTable e;
  for (Table* t : { &e.r, &e.g, &e.b, &e.alpha })
  {
    t->lo = range[0];
    t->step = range[1] > range[0] ? (range[1] - range[0]) / (nodes - 1) : 1.0;
    t->values.resize(nodes);
  }
  e.emittingPrefix.assign(nodes + 1, 0);
  for (int n = 0; n < nodes; ++n)
  {
    const double x = e.alpha.lo + n * e.alpha.step;
    const double a = tf.Opacity(x);
    const auto c = tf.Color(x);
    e.alpha.values[n] = a;
    e.r.values[n] = c[0] * a;
    e.g.values[n] = c[1] * a;
    e.b.values[n] = c[2] * a;
    e.emittingPrefix[n + 1] = e.emittingPrefix[n] + (a > 0.0 ? 1 : 0);
  }
  return e;
}

/// Matrix from T1 voxel index to fMRI voxel index.
Eigen::Matrix4d T1IndexToFmriIndex(const Geometry& fmri, const Eigen::Matrix4d& fmriToT1, const Geometry& t1)
{
  return fmri.WorldToIndex() * fmriToT1.inverse() * t1.IndexToWorld();
}

} // namespace

std::vector<double> ExtinctionTable(const Volume& t1, const TransferFunction& tf, double unitMm)
{
  Table t = TabulateExtinction(t1, tf, unitMm);
  t.values.push_back(t.lo);
  t.values.push_back(t.step);
  return t.values;
}

Volume ExtinctionField(const Volume& t1, const TransferFunction& tf, double unitMm)
{
  const Table table = TabulateExtinction(t1, tf, unitMm);
  Volume tau(t1.GetGeometry());
  const float* in = t1.Data().data();
  float* out = tau.Data().data();
  vtkSMPTools::For(0, static_cast<vtkIdType>(t1.Data().size()), [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType v = begin; v < end; ++v)
    {
      out[v] = static_cast<float>(table(in[v]));
    }
  });
  return tau;
}

IndexBox EmittingBox(const Volume& activity, const TransferFunction& emissionTf,
  const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid)
{
  if (activity.Empty() || activity.GetComponents() != 1)
  {
    throw InputError("emission: the activity map must be a non-empty scalar volume");
  }
  const EmissionTable table = TabulateEmission(emissionTf);
  const auto& d = activity.GetGeometry().dims;
  // A cell between 8 neighbouring fMRI voxel centres may emit if the TF has opacity anywhere
  // between the smallest and largest of its 8 values (interpolation reaches all of them).
  IndexBox cells;
  cells.lo = { d[0], d[1], d[2] };
  cells.hi = { -1, -1, -1 };
  for (int k = 0; k < std::max(d[2] - 1, 1); ++k)
  {
    for (int j = 0; j < std::max(d[1] - 1, 1); ++j)
    {
      for (int i = 0; i < std::max(d[0] - 1, 1); ++i)
      {
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (int c = 0; c < 8; ++c)
        {
          const float x = activity.At(std::min(i + (c & 1), d[0] - 1), std::min(j + ((c >> 1) & 1), d[1] - 1),
            std::min(k + ((c >> 2) & 1), d[2] - 1));
          if (std::isfinite(x))
          {
            lo = std::min(lo, x);
            hi = std::max(hi, x);
          }
        }
        if (lo <= hi && table.EmitsWithin(lo, hi))
        {
          cells.lo = { std::min(cells.lo[0], i), std::min(cells.lo[1], j), std::min(cells.lo[2], k) };
          cells.hi = { std::max(cells.hi[0], i), std::max(cells.hi[1], j), std::max(cells.hi[2], k) };
        }
      }
    }
  }
  if (cells.Empty())
  {
    return {};
  }
  // The cells' corners, in T1 index space.
  const Eigen::Matrix4d toT1 = T1IndexToFmriIndex(activity.GetGeometry(), fmriToT1, t1Grid).inverse();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int c = 0; c < 8; ++c)
  {
    const Eigen::Vector4d corner((c & 1) ? cells.hi[0] + 1 : cells.lo[0], ((c >> 1) & 1) ? cells.hi[1] + 1 : cells.lo[1],
      ((c >> 2) & 1) ? cells.hi[2] + 1 : cells.lo[2], 1.0);
    const Eigen::Vector3d p = (toT1 * corner).head<3>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  IndexBox box;
  for (int a = 0; a < 3; ++a)
  {
    box.lo[a] = static_cast<int>(std::floor(std::max(lo[a], -1.0)));
    box.hi[a] = static_cast<int>(std::ceil(std::min(hi[a], t1Grid.dims[a] + 1.0)));
  }
  return box.Clipped(t1Grid.dims);
}

void EvaluateEmission(const Volume& activity, const TransferFunction& emissionTf,
  const Eigen::Matrix4d& fmriToT1, const IndexBox& box, Volume& rgb)
{
  if (rgb.GetComponents() != 3)
  {
    throw InputError("emission: the output must have 3 components (RGB)");
  }
  if (box.Empty())
  {
    return;
  }
  const EmissionTable table = TabulateEmission(emissionTf);
  const Eigen::Matrix4d toFmri = T1IndexToFmriIndex(activity.GetGeometry(), fmriToT1, rgb.GetGeometry());
  const float outside = std::numeric_limits<float>::quiet_NaN();
  vtkSMPTools::For(box.lo[2], box.hi[2] + 1, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
    {
      for (int j = box.lo[1]; j <= box.hi[1]; ++j)
      {
        for (int i = box.lo[0]; i <= box.hi[0]; ++i)
        {
          const Eigen::Vector3d p = (toFmri * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
          const float e = activity.SampleIndex(p, 0, outside);
          const bool glows = std::isfinite(e);
          rgb.At(i, j, k, 0) = glows ? static_cast<float>(table.r(e)) : 0.0f;
          rgb.At(i, j, k, 1) = glows ? static_cast<float>(table.g(e)) : 0.0f;
          rgb.At(i, j, k, 2) = glows ? static_cast<float>(table.b(e)) : 0.0f;
        }
      }
    }
  });
}

Volume ComputeEmission(const Volume& activity, const TransferFunction& emissionTf,
  const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid)
{
  Volume rgb(t1Grid, 3);
  EvaluateEmission(activity, emissionTf, fmriToT1, EmittingBox(activity, emissionTf, fmriToT1, t1Grid), rgb);
  return rgb;
}

} // namespace neuroglow
