#include "AmbientOcclusionVolume.h"

#include "EmissionClusters.h"
#include "GridCoarsening.h"
#include "InputError.h"
#include "OpticalFields.h"

#include <vtkSMPTools.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace neuroglow
{
namespace
{

void ZeroBox(Volume& v, const IndexBox& box)
{
  for (int k = box.lo[2]; k <= box.hi[2]; ++k)
  {
    for (int j = box.lo[1]; j <= box.hi[1]; ++j)
    {
      float* row = &v.At(box.lo[0], j, k);
      std::fill(row, row + v.GetComponents() * (box.hi[0] - box.lo[0] + 1), 0.0f);
    }
  }
}

/// Zeroes the voxels of the `regions` boxes that lie in none of the `keep` boxes.
void ZeroOutside(Volume& v, const std::vector<IndexBox>& regions, const std::vector<IndexBox>& keep)
{
  const int components = v.GetComponents();
  std::vector<std::pair<int, int>> kept; // x intervals of one row inside `keep`
  for (const IndexBox& region : regions)
  {
    for (int k = region.lo[2]; k <= region.hi[2]; ++k)
    {
      for (int j = region.lo[1]; j <= region.hi[1]; ++j)
      {
        kept.clear();
        for (const IndexBox& b : keep)
        {
          if (j >= b.lo[1] && j <= b.hi[1] && k >= b.lo[2] && k <= b.hi[2])
          {
            kept.emplace_back(b.lo[0], b.hi[0]);
          }
        }
        std::sort(kept.begin(), kept.end());
        int i = region.lo[0]; // the first voxel of the row not yet handled
        for (const auto& [lo, hi] : kept)
        {
          if (lo > i)
          {
            std::fill_n(&v.At(i, j, k), components * (std::min(lo, region.hi[0] + 1) - i), 0.0f);
          }
          i = std::max(i, hi + 1);
        }
        if (i <= region.hi[0])
        {
          std::fill_n(&v.At(i, j, k), components * (region.hi[0] + 1 - i), 0.0f);
        }
      }
    }
  }
}

/// Over `box`: difference := new - current and current := new, where `difference` holds the
/// new emission (zero outside the new emission's box).
void SwapInDifference(Volume& difference, Volume& current, const IndexBox& box)
{
  if (box.Empty())
  {
    return;
  }
  const int width = 3 * (box.hi[0] - box.lo[0] + 1);
  vtkSMPTools::For(box.lo[2], box.hi[2] + 1, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
    {
      for (int j = box.lo[1]; j <= box.hi[1]; ++j)
      {
        float* d = &difference.At(box.lo[0], j, k);
        float* c = &current.At(box.lo[0], j, k);
        for (int x = 0; x < width; ++x)
        {
          const float now = d[x];
          d[x] = now - c[x];
          c[x] = now;
        }
      }
    }
  });
}

long long VoxelsOf(const std::vector<IndexBox>& boxes)
{
  long long n = 0;
  for (const IndexBox& b : boxes)
  {
    n += b.VoxelCount();
  }
  return n;
}

} // namespace

AmbientOcclusionVolume::AmbientOcclusionVolume(const LaoSettings& settings)
  : Settings(settings)
{
  this->Settings.Validate();
}

void AmbientOcclusionVolume::SetAnatomy(const Volume& t1)
{
  if (t1.Empty() || t1.GetComponents() != 1)
  {
    throw InputError("LAO: the anatomy must be a non-empty scalar volume");
  }
  this->Anatomy = t1;
  this->Rays = FibonacciDirections(this->Settings.rays);
  const int factor = this->Settings.emissionGridFactor;
  this->EmissionGrid = factor > 1 ? CoarserGrid(t1.GetGeometry(), factor) : t1.GetGeometry();
  this->Reach = AmbientEmissionReach(this->EmissionGrid, this->Settings, this->Rays);
  this->CurrentEmission = Volume(this->EmissionGrid, 3);
  this->Scratch = Volume(this->EmissionGrid, 3);
  // With a coarser emission grid, AE on the T1 grid is made when asked for.
  this->Glow = factor > 1 ? Volume() : Volume(t1.GetGeometry(), 3);
  this->CoarseGlow = factor > 1 ? Volume(this->EmissionGrid, 3) : Volume();
  this->Sweeper = AmbientEmissionSweeper();
  this->GlowBox = this->FineGlowBox = IndexBox();
  this->EmissionBoxes.clear();
  this->Clusters.clear();
  this->GlowReach.clear();
  this->OpacityTable.clear();
  this->HaveTf = false;
  this->LightValid = this->GlowValid = this->FineGlowValid = false;
}

bool AmbientOcclusionVolume::SetTransferFunction(const TransferFunction& tf, double unitMm)
{
  if (this->Anatomy.Empty())
  {
    throw InputError("LAO: set the anatomy before its transfer function");
  }
  std::vector<double> table = ExtinctionTable(this->Anatomy, tf, unitMm);
  if (this->HaveTf && table == this->OpacityTable)
  {
    return false;
  }
  this->OpacityTable = std::move(table);
  this->Tau = ExtinctionField(this->Anatomy, tf, unitMm);
  if (this->Settings.emissionGridFactor > 1)
  {
    this->CoarseTau = BlockMean(this->Tau, this->EmissionGrid, this->Settings.emissionGridFactor);
  }
  this->Sweeper = AmbientEmissionSweeper(this->EmissionExtinction(), this->Settings, this->Rays);
  this->HaveTf = true;
  this->LightValid = this->GlowValid = this->FineGlowValid = false;
  return true;
}

const Volume& AmbientOcclusionVolume::AmbientLight()
{
  if (!this->HaveTf)
  {
    throw InputError("LAO: no transfer function for the anatomy");
  }
  if (!this->LightValid)
  {
    this->Light = AmbientLightFast(this->Tau, this->Settings, this->Rays, this->Progress);
    this->LightValid = true;
    ++this->LightComputations;
  }
  return this->Light;
}

std::vector<IndexBox> AmbientOcclusionVolume::ReachOf(const std::vector<IndexBox>& clusters) const
{
  std::vector<IndexBox> reach;
  for (const IndexBox& c : clusters)
  {
    reach.push_back(this->Reach.Around(c, this->EmissionGrid.dims));
  }
  return reach;
}

void AmbientOcclusionVolume::RecomputeEmissionLight()
{
  // AE is zero outside the reach it had; clear that, then AE of the current emission.
  Volume& glow = this->EmissionGridGlow();
  for (const IndexBox& box : this->GlowReach)
  {
    ZeroBox(glow, box);
  }
  this->Sweeper.Accumulate(this->EmissionExtinction(), this->CurrentEmission, this->Clusters, 1.0f, glow);
  this->GlowReach = this->ReachOf(this->Clusters);
  this->GlowBox = BoundingBox(this->GlowReach);
  this->GlowValid = true;
  this->FineGlowValid = false;
}

void AmbientOcclusionVolume::EnsureEmissionLight()
{
  if (!this->HaveTf)
  {
    throw InputError("LAO: no transfer function for the anatomy");
  }
  if (!this->GlowValid)
  {
    this->RecomputeEmissionLight();
  }
}

const Volume& AmbientOcclusionVolume::EmissionGridAmbientEmission()
{
  this->EnsureEmissionLight();
  return this->EmissionGridGlow();
}

const Volume& AmbientOcclusionVolume::AmbientEmission()
{
  this->EnsureEmissionLight();
  const int factor = this->Settings.emissionGridFactor;
  if (factor > 1 && !this->FineGlowValid)
  {
    const auto& dims = this->Anatomy.GetGeometry().dims;
    if (this->Glow.Empty())
    {
      this->Glow = Volume(this->Anatomy.GetGeometry(), 3);
    }
    ZeroBox(this->Glow, this->FineGlowBox);
    // A T1 voxel reads the two coarse voxels around it along each axis: within one coarse
    // voxel of the glow's box.
    IndexBox fine;
    for (int a = 0; a < 3 && !this->GlowBox.Empty(); ++a)
    {
      fine.lo[a] = factor * (this->GlowBox.lo[a] - 1);
      fine.hi[a] = factor * (this->GlowBox.hi[a] + 2);
    }
    this->FineGlowBox = fine.Clipped(dims);
    InterpolateToFiner(this->CoarseGlow, factor, this->FineGlowBox, this->Glow);
    this->FineGlowValid = true;
  }
  return this->Glow;
}

void AmbientOcclusionVolume::SetActivity(
  const Volume& activity, const Eigen::Matrix4d& fmriToT1, const TransferFunction& emissionTf)
{
  if (!this->HaveTf)
  {
    throw InputError("LAO: set the anatomy and its transfer function before the activity");
  }
  const auto start = std::chrono::steady_clock::now();
  if (!this->EmissionTable || !this->EmissionTable->Tabulates(emissionTf))
  {
    this->EmissionTable.emplace(emissionTf);
  }
  // Where the new emission may be non-zero (a box per group of emitting fMRI cells), and where
  // it may differ from the old.
  const std::vector<IndexBox> fresh = EmittingBoxes(activity, *this->EmissionTable, fmriToT1, this->EmissionGrid);
  std::vector<IndexBox> changed = fresh;
  changed.insert(changed.end(), this->EmissionBoxes.begin(), this->EmissionBoxes.end());
  changed = DisjointBoxes(changed);
  // The new emission into Scratch (zero outside `fresh`), then Scratch := new - old and
  // CurrentEmission := new over the changed boxes.
  for (const IndexBox& box : fresh)
  {
    EvaluateEmission(activity, *this->EmissionTable, fmriToT1, box, this->Scratch);
    if (this->GlowOnlyInTissue)
    {
      KeepEmissionInTissue(this->EmissionExtinction(), box, { 0, 0, 0 }, this->Scratch);
    }
  }
  for (const IndexBox& box : changed)
  {
    SwapInDifference(this->Scratch, this->CurrentEmission, box);
  }
  this->EmissionBoxes = fresh;
  this->Clusters = EmittingClusters(this->CurrentEmission, fresh, this->Reach);
  const bool incremental = this->GlowValid;
  if (incremental)
  {
    const std::vector<IndexBox> swept = EmittingClusters(this->Scratch, changed, this->Reach);
    Volume& glow = this->EmissionGridGlow();
    this->Sweeper.Accumulate(this->EmissionExtinction(), this->Scratch, swept, 1.0f, glow);
    // AE of the current emission is zero outside its clusters' reach: clear what the old
    // emission or the difference left beyond it (rounding residue where emission was removed).
    const std::vector<IndexBox> newReach = this->ReachOf(this->Clusters);
    std::vector<IndexBox> touched = this->ReachOf(swept);
    touched.insert(touched.end(), this->GlowReach.begin(), this->GlowReach.end());
    ZeroOutside(glow, touched, newReach);
    this->GlowReach = newReach;
    this->GlowBox = BoundingBox(newReach);
    this->FineGlowValid = false;
    this->LastUpdate.clusters = static_cast<int>(swept.size());
    this->LastUpdate.sweptVoxels = VoxelsOf(this->ReachOf(swept));
  }
  else
  {
    this->RecomputeEmissionLight();
    this->LastUpdate.clusters = static_cast<int>(this->Clusters.size());
    this->LastUpdate.sweptVoxels = VoxelsOf(this->GlowReach);
  }
  for (const IndexBox& box : changed)
  {
    ZeroBox(this->Scratch, box);
  }
  this->LastUpdate.incremental = incremental;
  this->LastUpdate.changed = BoundingBox(changed);
  this->LastUpdate.changedVoxels = VoxelsOf(changed);
  this->LastUpdate.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace neuroglow
