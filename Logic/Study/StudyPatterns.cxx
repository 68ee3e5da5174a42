#include "StudyPatterns.h"

#include "InputError.h"
#include "MathConstants.h"
#include "TissueContrast.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace neuroglow
{
namespace
{
// splitmix64: the same draws on every machine (std's distributions are not specified).
struct Draws
{
  std::uint64_t state;
  explicit Draws(std::uint64_t seed)
    : state(seed)
  {
  }
  std::uint64_t Next()
  {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform(double low, double high) { return low + (high - low) * static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  int Below(int n) { return static_cast<int>(Next() % static_cast<std::uint64_t>(n)); }
  Eigen::Vector3d Direction()
  {
    const double z = Uniform(-1.0, 1.0), phi = Uniform(0.0, 2.0 * Pi);
    const double r = std::sqrt(1.0 - z * z);
    return { r * std::cos(phi), r * std::sin(phi), z };
  }
};

// A cluster: an ellipsoid (radii in voxels) whose surface is rippled by three smooth waves of
// the direction u: inside when |(x - c) / r| <= 1 + sum_k a_k cos(w_k . u + phi_k).
struct Cluster
{
  Eigen::Vector3d centre, radii;
  Eigen::Vector3d waves[3];
  double amplitude[3] = { 0.0, 0.0, 0.0 }, phase[3] = { 0.0, 0.0, 0.0 };
};

Cluster Noisy(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, const PatternSettings& s, Draws& d)
{
  Cluster c;
  c.centre = centre;
  for (int a = 0; a < 3; ++a)
  {
    c.centre[a] += d.Uniform(-s.jitterVoxels, s.jitterVoxels);
    c.radii[a] = radii[a] * (1.0 + d.Uniform(-s.shapeNoise, s.shapeNoise));
    c.waves[a] = 2.0 * d.Direction();
    c.amplitude[a] = s.shapeNoise / 3.0 * d.Uniform(-1.0, 1.0);
    c.phase[a] = d.Uniform(0.0, 2.0 * Pi);
  }
  return c;
}

Volume Draw(const Geometry& grid, const Cluster& c)
{
  Volume map(grid);
  const auto& n = grid.dims;
  for (int k = 0; k < n[2]; ++k)
  {
    for (int j = 0; j < n[1]; ++j)
    {
      for (int i = 0; i < n[0]; ++i)
      {
        const Eigen::Vector3d q = (Eigen::Vector3d(i, j, k) - c.centre).cwiseQuotient(c.radii);
        const double r = q.norm();
        if (r > 1.5)
        {
          continue;
        }
        const Eigen::Vector3d u = r > 0.0 ? Eigen::Vector3d(q / r) : Eigen::Vector3d(0.0, 0.0, 1.0);
        double edge = 1.0;
        for (int w = 0; w < 3; ++w)
        {
          edge += c.amplitude[w] * std::cos(c.waves[w].dot(u) + c.phase[w]);
        }
        map.At(i, j, k) = r <= edge ? 1.0f : 0.0f;
      }
    }
  }
  return map;
}

bool GreyAt(const Geometry& grid, const std::vector<char>& grey, const Eigen::Vector3d& ijk, double margin)
{
  const Eigen::Vector3i v = ijk.array().round().cast<int>();
  for (int a = 0; a < 3; ++a)
  {
    if (ijk[a] < margin || ijk[a] > grid.dims[a] - 1 - margin)
    {
      return false;
    }
  }
  return grey[static_cast<std::size_t>(v[0]) +
           static_cast<std::size_t>(grid.dims[0]) * (v[1] + static_cast<std::size_t>(grid.dims[1]) * v[2])] != 0;
}

// The sets and truths of `count` pairs: half in each set; same and different in equal numbers
// overall (an odd half gives its set one more same, the other set one more different).
std::vector<std::pair<int, PairTruth>> Plan(int count, int sets)
{
  std::vector<std::pair<int, PairTruth>> plan;
  for (int n = 0; n < count; ++n)
  {
    const int set = n * sets / count, inSet = n - set * count / sets;
    const int setSize = (set + 1) * count / sets - set * count / sets;
    const int same = (setSize + (set % 2 == 0 ? 1 : 0)) / 2;
    plan.emplace_back(set, inSet < same ? PairTruth::Same : PairTruth::Different);
  }
  return plan;
}
} // namespace

std::vector<StudySet> PaperStudySets()
{
  return { { "A", { 4.0, 4.0, 1.0 } }, { "B", { 10.0, 10.0, 1.5 } } };
}

Geometry StudyFmriGrid(const Volume& brain, const std::array<int, 3>& matrix, const std::array<double, 3>& voxelMm)
{
  const Geometry& g = brain.GetGeometry();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (int k = 0; k < g.dims[2]; ++k)
  {
    for (int j = 0; j < g.dims[1]; ++j)
    {
      for (int i = 0; i < g.dims[0]; ++i)
      {
        if (brain.At(i, j, k) > 0.0f)
        {
          sum += g.IndexToWorld(Eigen::Vector3d(i, j, k));
          count += 1.0;
        }
      }
    }
  }
  if (count == 0.0)
  {
    throw InputError("study: the T1 has no tissue to place the fMRI grid over");
  }
  const Eigen::Vector3d centre = sum / count;
  Geometry grid;
  grid.dims = matrix;
  grid.spacing = voxelMm;
  for (int a = 0; a < 3; ++a)
  {
    grid.origin[static_cast<std::size_t>(a)] =
      centre[a] - 0.5 * (matrix[static_cast<std::size_t>(a)] - 1) * voxelMm[static_cast<std::size_t>(a)];
  }
  return grid;
}

std::vector<char> GreyMatterOnGrid(const Volume& brain, const Geometry& grid)
{
  const TissueClasses classes = ClassifyT1(brain);
  const Eigen::Matrix4d toT1Index = brain.GetGeometry().WorldToIndex() * grid.IndexToWorld();
  std::vector<char> grey(grid.VoxelCount(), 0);
  std::size_t n = 0;
  for (int k = 0; k < grid.dims[2]; ++k)
  {
    for (int j = 0; j < grid.dims[1]; ++j)
    {
      for (int i = 0; i < grid.dims[0]; ++i, ++n)
      {
        const double v = brain.SampleIndex((toT1Index * Eigen::Vector4d(i, j, k, 1.0)).head<3>());
        const double toGrey = std::fabs(v - classes.centres[1]);
        grey[n] = v > classes.backgroundThreshold && toGrey < std::fabs(v - classes.centres[0]) &&
          toGrey < std::fabs(v - classes.centres[2]);
      }
    }
  }
  return grey;
}

std::vector<char> VisibleFromOutside(
  const Volume& brain, const Geometry& grid, const Eigen::Vector3d& towardViewer, double depthMm)
{
  const Eigen::Matrix4d worldToT1Index = brain.GetGeometry().WorldToIndex();
  const auto& n = grid.dims;
  std::vector<char> visible(grid.VoxelCount(), 0);
  for (std::size_t v = 0; v < visible.size(); ++v)
  {
    const Eigen::Vector3d ijk(static_cast<double>(v % n[0]), static_cast<double>((v / n[0]) % n[1]),
      static_cast<double>(v / (static_cast<std::size_t>(n[0]) * n[1])));
    const Eigen::Vector3d start = grid.IndexToWorld(ijk);
    for (double mm = 0.0; mm <= depthMm && !visible[v]; mm += 1.0)
    {
      const Eigen::Vector3d world = start + mm * towardViewer;
      const Eigen::Vector3d t1 = (worldToT1Index * Eigen::Vector4d(world.x(), world.y(), world.z(), 1.0)).head<3>();
      visible[v] = !(brain.NearestIndex(t1) > 0.0f);
    }
  }
  return visible;
}

Eigen::Vector3d MapCentroid(const Volume& map)
{
  const auto& n = map.GetGeometry().dims;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (int k = 0; k < n[2]; ++k)
  {
    for (int j = 0; j < n[1]; ++j)
    {
      for (int i = 0; i < n[0]; ++i)
      {
        const double v = map.At(i, j, k);
        if (v > 0.0)
        {
          sum += v * Eigen::Vector3d(i, j, k);
          weight += v;
        }
      }
    }
  }
  return weight > 0.0 ? Eigen::Vector3d(sum / weight) : Eigen::Vector3d::Constant(std::nan(""));
}

namespace
{
// Per mask, the voxels (index) where it is 1.
std::vector<std::vector<Eigen::Vector3d>> Candidates(const Geometry& grid, const std::vector<std::vector<char>>& where)
{
  std::vector<std::vector<Eigen::Vector3d>> candidates(where.size());
  const std::size_t nx = static_cast<std::size_t>(grid.dims[0]), ny = static_cast<std::size_t>(grid.dims[1]);
  for (std::size_t m = 0; m < where.size(); ++m)
  {
    for (std::size_t v = 0; v < where[m].size(); ++v)
    {
      if (where[m][v])
      {
        candidates[m].emplace_back(
          static_cast<double>(v % nx), static_cast<double>((v / nx) % ny), static_cast<double>(v / (nx * ny)));
      }
    }
  }
  return candidates;
}

struct Placement
{
  Eigen::Vector3d base, shift;
  int view = 0;
};

// A base centre and a signed shift with both centres in one view's mask, `margin` voxels
// inside the grid. "Same" pairs draw a shift too (then unused): their places are chosen alike.
Placement Place(const StudySet& set, double margin, const Geometry& grid, const std::vector<std::vector<char>>& where,
  const std::vector<std::vector<Eigen::Vector3d>>& candidates, Draws& d)
{
  Placement p;
  for (int attempt = 0;; ++attempt)
  {
    p.view = d.Below(static_cast<int>(where.size()));
    const std::vector<Eigen::Vector3d>& places = candidates[static_cast<std::size_t>(p.view)];
    if (attempt == 10000 || places.empty())
    {
      throw InputError("study: the grey matter on the fMRI grid has no room for a cluster and set " + set.name +
        "'s shift (a T1 of a whole head?)");
    }
    p.base = places[static_cast<std::size_t>(d.Below(static_cast<int>(places.size())))];
    for (int a = 0; a < 3; ++a)
    {
      p.shift[a] = (d.Below(2) ? 1.0 : -1.0) * set.shiftVoxels[static_cast<std::size_t>(a)];
    }
    const std::vector<char>& mask = where[static_cast<std::size_t>(p.view)];
    if (GreyAt(grid, mask, p.base, margin) && GreyAt(grid, mask, p.base + p.shift, margin))
    {
      return p;
    }
  }
}

PatternPair MakePair(const std::string& id, const StudySet& set, PairTruth truth, const Geometry& grid,
  const std::vector<std::vector<char>>& where, const std::vector<std::vector<Eigen::Vector3d>>& candidates,
  const PatternSettings& s, Draws& d)
{
  PatternPair p;
  p.pair.id = id;
  p.pair.set = set.name;
  p.pair.truth = truth;
  const Eigen::Vector3d radii(s.radiusVoxels * d.Uniform(0.75, 1.25), s.radiusVoxels * d.Uniform(0.75, 1.25),
    s.radiusVoxels * d.Uniform(0.75, 1.25));
  const double margin = 1.5 * (1.0 + s.shapeNoise) * radii.maxCoeff() + s.jitterVoxels + 1.0;
  Placement place = Place(set, margin, grid, where, candidates, d);
  if (truth == PairTruth::Same)
  {
    place.shift.setZero();
  }
  const Cluster first = Noisy(place.base, radii, s, d), second = Noisy(place.base + place.shift, radii, s, d);
  p.base = place.base;
  p.view = place.view;
  p.planned[0] = first.centre;
  p.planned[1] = second.centre;
  p.first = Draw(grid, first);
  p.second = Draw(grid, second);
  const Eigen::Vector3d c0 = MapCentroid(p.first), c1 = MapCentroid(p.second);
  for (int a = 0; a < 3; ++a)
  {
    p.pair.shiftVoxels[a] = place.shift[a];
    p.pair.centreVoxels[0][a] = c0[a];
    p.pair.centreVoxels[1][a] = c1[a];
  }
  return p;
}
} // namespace

std::vector<PatternPair> MakePatternPairs(
  const Geometry& grid, const std::vector<std::vector<char>>& where, const PatternSettings& s)
{
  if (s.pairs <= 0 || s.pairs % 2 != 0 || s.sets.empty() || where.empty())
  {
    throw InputError(
      "study: --pairs must be a positive even number (half same, half different; got " + std::to_string(s.pairs) + ")");
  }
  Draws d(s.seed);
  std::vector<std::pair<int, PairTruth>> plan = Plan(s.pairs, static_cast<int>(s.sets.size()));
  for (int n = static_cast<int>(plan.size()) - 1; n > 0; --n) // the stimulus list in no order
  {
    std::swap(plan[static_cast<std::size_t>(n)], plan[static_cast<std::size_t>(d.Below(n + 1))]);
  }
  const std::vector<std::vector<Eigen::Vector3d>> candidates = Candidates(grid, where);
  std::vector<PatternPair> pairs;
  for (std::size_t n = 0; n < plan.size(); ++n)
  {
    char id[16];
    std::snprintf(id, sizeof id, "p%03d", static_cast<int>(n + 1));
    pairs.push_back(
      MakePair(id, s.sets[static_cast<std::size_t>(plan[n].first)], plan[n].second, grid, where, candidates, s, d));
  }
  return pairs;
}

} // namespace neuroglow
