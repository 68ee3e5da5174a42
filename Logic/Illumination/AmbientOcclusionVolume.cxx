#include "AmbientOcclusionVolume.h"

#include "GridCoarsening.h"
#include "InputError.h"
#include "OpticalFields.h"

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
  this->CurrentEmission = Volume(this->EmissionGrid, 3);
  this->Scratch = Volume(this->EmissionGrid, 3);
  this->Glow = Volume(t1.GetGeometry(), 3);
  this->CoarseGlow = factor > 1 ? Volume(this->EmissionGrid, 3) : Volume();
  this->EmissionBox = IndexBox();
  this->OpacityTable.clear();
  this->HaveTf = false;
  this->LightValid = this->GlowValid = false;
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
  this->HaveTf = true;
  this->LightValid = this->GlowValid = false;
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

void AmbientOcclusionVolume::RecomputeEmissionLight()
{
  Volume& glow = this->EmissionGridGlow();
  std::fill(glow.Data().begin(), glow.Data().end(), 0.0f);
  AccumulateAmbientEmission(this->EmissionExtinction(), this->CurrentEmission, this->EmissionBox, this->Settings,
    this->Rays, 1.0f, glow);
  if (this->Settings.emissionGridFactor > 1)
  {
    InterpolateToFiner(glow, this->Settings.emissionGridFactor, IndexBox::Whole(this->Glow.GetGeometry().dims), this->Glow);
  }
  this->GlowValid = true;
}

const Volume& AmbientOcclusionVolume::EmissionGridAmbientEmission()
{
  this->AmbientEmission();
  return this->EmissionGridGlow();
}

const Volume& AmbientOcclusionVolume::AmbientEmission()
{
  if (!this->HaveTf)
  {
    throw InputError("LAO: no transfer function for the anatomy");
  }
  if (!this->GlowValid)
  {
    this->RecomputeEmissionLight();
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
  const IndexBox fresh = EmittingBox(activity, emissionTf, fmriToT1, this->EmissionGrid);
  const IndexBox changed = fresh.United(this->EmissionBox);
  // The new emission into Scratch (zero outside `fresh`), then Scratch := new - old and
  // CurrentEmission := new over the changed box.
  EvaluateEmission(activity, emissionTf, fmriToT1, fresh, this->Scratch);
  const bool incremental = this->GlowValid;
  if (!changed.Empty())
  {
    for (int k = changed.lo[2]; k <= changed.hi[2]; ++k)
    {
      for (int j = changed.lo[1]; j <= changed.hi[1]; ++j)
      {
        for (int i = changed.lo[0]; i <= changed.hi[0]; ++i)
        {
          for (int c = 0; c < 3; ++c)
          {
            const float now = fresh.Contains(i, j, k) ? this->Scratch.At(i, j, k, c) : 0.0f;
            float& current = this->CurrentEmission.At(i, j, k, c);
            this->Scratch.At(i, j, k, c) = now - current;
            current = now;
          }
        }
      }
    }
  }
  this->EmissionBox = fresh;
  if (incremental)
  {
    AccumulateAmbientEmission(this->EmissionExtinction(), this->Scratch, changed, this->Settings, this->Rays, 1.0f,
      this->EmissionGridGlow());
    const int factor = this->Settings.emissionGridFactor;
    if (factor > 1 && !changed.Empty())
    {
      // Where AE may have changed: within R (plus interpolation margins) of the changed box.
      const auto& sp = this->EmissionGrid.spacing;
      const int reach = static_cast<int>(std::ceil(this->Settings.radiusMm / std::min({ sp[0], sp[1], sp[2] }))) + 6;
      IndexBox fine;
      for (int a = 0; a < 3; ++a)
      {
        fine.lo[a] = (changed.lo[a] - reach) * factor;
        fine.hi[a] = (changed.hi[a] + reach + 1) * factor + factor;
      }
      InterpolateToFiner(this->CoarseGlow, factor, fine.Clipped(this->Glow.GetGeometry().dims), this->Glow);
    }
  }
  else
  {
    this->RecomputeEmissionLight();
  }
  if (!changed.Empty())
  {
    ZeroBox(this->Scratch, changed);
  }
  this->LastUpdate.incremental = incremental;
  this->LastUpdate.changed = changed;
  this->LastUpdate.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace neuroglow
