#include "OpticalFields.h"

#include "InputError.h"

#include <vtkSMPTools.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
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

using NodeTable = Table;

} // namespace

/// Emission colour * opacity of the emission TF at nodes over its range.
struct EmissionTransfer::Table
{
  NodeTable r, g, b, alpha;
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

namespace
{
using EmissionTable = EmissionTransfer::Table;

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

namespace
{

/// Per fMRI cell (between 8 neighbouring voxel centres; one along an axis of one voxel)
/// whether it may emit: the transfer function has opacity somewhere between the smallest
/// and largest of its finite corners (interpolation reaches all of them).
struct EmittingCells
{
  std::array<int, 3> count{ 0, 0, 0 };
  std::vector<char> emits;
  IndexBox box; // of the emitting cells

  EmittingCells(const Volume& activity, const EmissionTable& table)
  {
    const auto& d = activity.GetGeometry().dims;
    for (int a = 0; a < 3; ++a)
    {
      this->count[a] = std::max(d[a] - 1, 1);
    }
    // The smallest and largest finite corner of every cell, axis by axis (pairs along x,
    // then along y, then along z); a non-finite voxel counts as +inf / -inf.
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> lo(activity.Data().size()), hi(lo.size());
    for (std::size_t v = 0; v < lo.size(); ++v)
    {
      const float x = activity.Data()[v];
      lo[v] = std::isfinite(x) ? x : inf;
      hi[v] = std::isfinite(x) ? x : -inf;
    }
    std::array<int, 3> n = d; // the extent of lo / hi: shrinks to `count` axis by axis
    const std::size_t strides[3] = { 1, static_cast<std::size_t>(d[0]), static_cast<std::size_t>(d[0]) * d[1] };
    for (int a = 0; a < 3; ++a)
    {
      // Pair i with min(i + 1, d - 1) along axis a, in place (the pair's first is overwritten last).
      for (int k = 0; k < (a == 2 ? this->count[2] : n[2]); ++k)
        for (int j = 0; j < (a == 1 ? this->count[1] : n[1]); ++j)
          for (int i = 0; i < (a == 0 ? this->count[0] : n[0]); ++i)
          {
            const std::size_t at = i * strides[0] + j * strides[1] + k * strides[2];
            const int index[3] = { i, j, k };
            const std::size_t next = index[a] + 1 < d[a] ? at + strides[a] : at;
            lo[at] = std::min(lo[at], lo[next]);
            hi[at] = std::max(hi[at], hi[next]);
          }
      n[a] = this->count[a];
    }
    this->emits.assign(static_cast<std::size_t>(this->count[0]) * this->count[1] * this->count[2], 0);
    this->box.lo = { d[0], d[1], d[2] };
    for (int k = 0; k < this->count[2]; ++k)
      for (int j = 0; j < this->count[1]; ++j)
        for (int i = 0; i < this->count[0]; ++i)
        {
          const std::size_t at = i * strides[0] + j * strides[1] + k * strides[2];
          if (lo[at] <= hi[at] && table.EmitsWithin(lo[at], hi[at]))
          {
            this->emits[this->Index(i, j, k)] = 1;
            this->box.lo = { std::min(this->box.lo[0], i), std::min(this->box.lo[1], j), std::min(this->box.lo[2], k) };
            this->box.hi = { std::max(this->box.hi[0], i), std::max(this->box.hi[1], j), std::max(this->box.hi[2], k) };
          }
        }
  }
  std::size_t Index(int i, int j, int k) const
  {
    return (static_cast<std::size_t>(k) * this->count[1] + j) * this->count[0] + i;
  }
  /// Whether the cell holding fMRI index position p (inside the grid) may emit; the cell is
  /// the one Volume::SampleIndex interpolates in.
  bool At(const Eigen::Vector3d& p) const
  {
    int c[3];
    for (int a = 0; a < 3; ++a)
    {
      c[a] = std::min(static_cast<int>(p[a]), this->count[a] - 1);
    }
    return this->emits[this->Index(c[0], c[1], c[2])] != 0;
  }
};

void CheckActivity(const Volume& activity)
{
  if (activity.Empty() || activity.GetComponents() != 1)
  {
    throw InputError("emission: the activity map must be a non-empty scalar volume");
  }
}

} // namespace

EmissionTransfer::EmissionTransfer(const TransferFunction& tf)
  : Values(std::make_shared<const Table>(TabulateEmission(tf)))
  , Color(tf.GetColorFunction())
  , Opacity(tf.GetOpacityFunction())
  , ColorTime(tf.GetColorFunction() ? tf.GetColorFunction()->GetMTime() : 0)
  , OpacityTime(tf.GetOpacityFunction() ? tf.GetOpacityFunction()->GetMTime() : 0)
{
}

bool EmissionTransfer::Tabulates(const TransferFunction& tf) const
{
  return tf.GetColorFunction() == this->Color.Get() && tf.GetOpacityFunction() == this->Opacity.Get() &&
    (!this->Color || this->Color->GetMTime() == this->ColorTime) &&
    (!this->Opacity || this->Opacity->GetMTime() == this->OpacityTime);
}

IndexBox EmittingBox(
  const Volume& activity, const TransferFunction& emissionTf, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid)
{
  CheckActivity(activity);
  return EmittingBox(activity, EmissionTransfer(emissionTf), fmriToT1, t1Grid);
}

namespace
{

/// The T1 voxels the fMRI cells `cells` (a box of cell indices) may reach by interpolation.
IndexBox CellsToT1(const IndexBox& cells, const Eigen::Matrix4d& toT1, const Geometry& t1Grid)
{
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int c = 0; c < 8; ++c) // the cells' corners, in T1 index space
  {
    const Eigen::Vector4d corner((c & 1) ? cells.hi[0] + 1 : cells.lo[0],
      ((c >> 1) & 1) ? cells.hi[1] + 1 : cells.lo[1], ((c >> 2) & 1) ? cells.hi[2] + 1 : cells.lo[2], 1.0);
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

/// The connected groups of emitting cells (neighbours by a face, an edge or a corner), as
/// boxes of cell indices.
std::vector<IndexBox> CellGroups(const EmittingCells& cells)
{
  std::vector<IndexBox> groups;
  std::vector<char> seen(cells.emits.size(), 0);
  std::vector<std::array<int, 3>> stack;
  const auto& n = cells.count;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
      {
        if (!cells.emits[cells.Index(i, j, k)] || seen[cells.Index(i, j, k)])
        {
          continue;
        }
        IndexBox group{ { i, j, k }, { i, j, k } };
        seen[cells.Index(i, j, k)] = 1;
        stack.push_back({ i, j, k });
        while (!stack.empty())
        {
          const auto c = stack.back();
          stack.pop_back();
          group = group.United({ c, c });
          for (int d = 0; d < 27; ++d)
          {
            const std::array<int, 3> q{ c[0] + d % 3 - 1, c[1] + (d / 3) % 3 - 1, c[2] + d / 9 - 1 };
            if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= n[0] || q[1] >= n[1] || q[2] >= n[2])
            {
              continue;
            }
            const std::size_t at = cells.Index(q[0], q[1], q[2]);
            if (cells.emits[at] && !seen[at])
            {
              seen[at] = 1;
              stack.push_back(q);
            }
          }
        }
        groups.push_back(group);
      }
  return groups;
}

} // namespace

IndexBox EmittingBox(
  const Volume& activity, const EmissionTransfer& emission, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid)
{
  CheckActivity(activity);
  const IndexBox cells = EmittingCells(activity, emission.Tabulated()).box;
  if (cells.Empty())
  {
    return {};
  }
  const Eigen::Matrix4d toT1 = T1IndexToFmriIndex(activity.GetGeometry(), fmriToT1, t1Grid).inverse();
  return CellsToT1(cells, toT1, t1Grid);
}

std::vector<IndexBox> EmittingBoxes(
  const Volume& activity, const EmissionTransfer& emission, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid)
{
  CheckActivity(activity);
  const Eigen::Matrix4d toT1 = T1IndexToFmriIndex(activity.GetGeometry(), fmriToT1, t1Grid).inverse();
  std::vector<IndexBox> boxes;
  for (const IndexBox& group : CellGroups(EmittingCells(activity, emission.Tabulated())))
  {
    boxes.push_back(CellsToT1(group, toT1, t1Grid));
  }
  return DisjointBoxes(boxes);
}

void EvaluateEmission(const Volume& activity, const TransferFunction& emissionTf, const Eigen::Matrix4d& fmriToT1,
  const IndexBox& box, Volume& rgb)
{
  if (box.Empty())
  {
    if (rgb.GetComponents() != 3)
    {
      throw InputError("emission: the output must have 3 components (RGB)");
    }
    return;
  }
  EvaluateEmission(activity, EmissionTransfer(emissionTf), fmriToT1, box, rgb);
}

void EvaluateEmission(const Volume& activity, const EmissionTransfer& emission, const Eigen::Matrix4d& fmriToT1,
  const IndexBox& box, Volume& rgb)
{
  if (rgb.GetComponents() != 3)
  {
    throw InputError("emission: the output must have 3 components (RGB)");
  }
  if (box.Empty())
  {
    return;
  }
  CheckActivity(activity);
  const EmissionTable& table = emission.Tabulated();
  const EmittingCells cells(activity, table);
  const Eigen::Matrix4d toFmri = T1IndexToFmriIndex(activity.GetGeometry(), fmriToT1, rgb.GetGeometry());
  const auto& d = activity.GetGeometry().dims;
  const float outside = std::numeric_limits<float>::quiet_NaN();
  vtkSMPTools::For(box.lo[2], box.hi[2] + 1, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
    {
      for (int j = box.lo[1]; j <= box.hi[1]; ++j)
      {
        for (int i = box.lo[0]; i <= box.hi[0]; ++i)
        {
          const Eigen::Vector3d p = (toFmri * Eigen::Vector4d(i, j, k, 1.0)).head<3>();
          // Outside the fMRI grid (SampleIndex's test) or in a cell that cannot emit: dark.
          const bool inside =
            p[0] >= 0.0 && p[1] >= 0.0 && p[2] >= 0.0 && p[0] <= d[0] - 1 && p[1] <= d[1] - 1 && p[2] <= d[2] - 1;
          const float e = inside && cells.At(p) ? activity.SampleIndex(p, 0, outside) : outside;
          const bool glows = std::isfinite(e);
          rgb.At(i, j, k, 0) = glows ? static_cast<float>(table.r(e)) : 0.0f;
          rgb.At(i, j, k, 1) = glows ? static_cast<float>(table.g(e)) : 0.0f;
          rgb.At(i, j, k, 2) = glows ? static_cast<float>(table.b(e)) : 0.0f;
        }
      }
    }
  });
}

Volume ComputeEmission(
  const Volume& activity, const TransferFunction& emissionTf, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid)
{
  Volume rgb(t1Grid, 3);
  EvaluateEmission(activity, emissionTf, fmriToT1, EmittingBox(activity, emissionTf, fmriToT1, t1Grid), rgb);
  return rgb;
}

void KeepEmissionInTissue(const Volume& tau, const IndexBox& box, const std::array<int, 3>& rgbAt, Volume& rgb)
{
  if (rgb.GetComponents() != 3 || tau.GetComponents() != 1)
  {
    throw InputError("emission: tissue gating needs an RGB emission and a scalar extinction");
  }
  const auto& d = tau.GetGeometry().dims;
  const IndexBox clipped = box.Clipped(d);
  for (int k = clipped.lo[2]; k <= clipped.hi[2]; ++k)
  {
    for (int j = clipped.lo[1]; j <= clipped.hi[1]; ++j)
    {
      for (int i = clipped.lo[0]; i <= clipped.hi[0]; ++i)
      {
        if (tau.At(i, j, k) <= 0.0f)
        {
          float* c = &rgb.At(i - rgbAt[0], j - rgbAt[1], k - rgbAt[2]);
          c[0] = c[1] = c[2] = 0.0f;
        }
      }
    }
  }
}

} // namespace neuroglow
