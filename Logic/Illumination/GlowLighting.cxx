#include "GlowLighting.h"

#include "InputError.h"
#include "OpticalFields.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace neuroglow
{
namespace
{

// cE of the map on the T1 voxels that may glow, as a volume on that box of the T1 grid;
// with `tissue` (the T1's extinction), only where the T1 shows tissue.
std::shared_ptr<const Volume> EmissionOnBox(const Volume& map, const TransferFunction& tf,
  const Eigen::Matrix4d& fmriToT1, const Geometry& t1, const Volume* tissue)
{
  const IndexBox box = EmittingBox(map, tf, fmriToT1, t1);
  if (box.Empty())
  {
    return nullptr;
  }
  Volume rgb(SubGrid(t1, box), 3);
  EvaluateEmission(map, tf, fmriToT1, IndexBox::Whole(rgb.GetGeometry().dims), rgb);
  if (tissue)
  {
    KeepEmissionInTissue(*tissue, box, box.lo, rgb);
  }
  return std::make_shared<const Volume>(std::move(rgb));
}
} // namespace

bool SameLaoSettings(const LaoSettings& a, const LaoSettings& b)
{
  return a.rays == b.rays && a.radiusMm == b.radiusMm && a.offsetMm == b.offsetMm && a.steps == b.steps &&
    a.sweepStepMm == b.sweepStepMm && a.emissionGridFactor == b.emissionGridFactor;
}

bool SameEmission(const TransferFunction& a, const TransferFunction& b)
{
  const auto ra = a.Range(), rb = b.Range();
  const double lo = std::min(ra[0], rb[0]), hi = std::max(ra[1], rb[1]);
  constexpr int Samples = 1024;
  for (int s = 0; s <= Samples; ++s)
  {
    const double x = lo + (hi - lo) * s / Samples;
    const double oa = a.Opacity(x), ob = b.Opacity(x);
    const auto ca = a.Color(x), cb = b.Color(x);
    for (int c = 0; c < 3; ++c)
    {
      if (std::abs(ca[c] * oa - cb[c] * ob) > 1e-6)
      {
        return false;
      }
    }
  }
  return a.GetUnitDistanceMm() == b.GetUnitDistanceMm();
}

Geometry SubGrid(const Geometry& grid, const IndexBox& box)
{
  Geometry sub = grid;
  const Eigen::Vector3d corner = grid.IndexToWorld(Eigen::Vector3d(box.lo[0], box.lo[1], box.lo[2]));
  for (int a = 0; a < 3; ++a)
  {
    sub.dims[a] = box.hi[a] - box.lo[a] + 1;
    sub.origin[a] = corner[a];
  }
  return sub;
}

Volume Crop(const Volume& volume, const IndexBox& box)
{
  const Geometry sub = SubGrid(volume.GetGeometry(), box);
  const int n = volume.GetComponents();
  Volume out(sub, n);
  for (int k = 0; k < sub.dims[2]; ++k)
  {
    for (int j = 0; j < sub.dims[1]; ++j)
    {
      const float* from = volume.Data().data() + volume.Offset(box.lo[0], box.lo[1] + j, box.lo[2] + k);
      std::copy(from, from + static_cast<std::size_t>(n) * sub.dims[0], &out.At(0, j, k));
    }
  }
  return out;
}

GlowLighting::GlowLighting() = default;

bool GlowLighting::Ready() const
{
  return this->Anatomy && this->Wanted && this->Occlusion;
}

void GlowLighting::ResetOcclusion()
{
  this->Occlusion.reset();
  if (!this->Anatomy || !this->Wanted || !this->Wanted->ambientLight)
  {
    return;
  }
  this->Occlusion = std::make_unique<AmbientOcclusionVolume>(this->Wanted->lao);
  this->Occlusion->SetAnatomy(*this->Anatomy);
  this->Occlusion->SetTransferFunction(this->Wanted->t1);
}

GlowLighting::Work GlowLighting::SetAnatomy(std::shared_ptr<const Volume> t1)
{
  if (!t1 || t1->Empty() || t1->GetComponents() != 1)
  {
    throw InputError("lighting: the T1 must be a non-empty scalar volume");
  }
  this->Anatomy = std::move(t1);
  this->TissueTau = Volume(); // of the old anatomy
  this->ResetOcclusion();
  this->Current.ambientLight.reset();
  ++this->Current.lightVersion;
  this->Pending = { true, true, {} };
  return this->Pending;
}

GlowLighting::Work GlowLighting::Apply(const GlowRequest& request)
{
  request.lao.Validate();
  Work work;
  const bool first = !this->Wanted;
  const GlowRequest before = first ? request : *this->Wanted;
  this->Wanted = request;
  if (first || !SameLaoSettings(before.lao, request.lao) || before.ambientLight != request.ambientLight)
  {
    this->ResetOcclusion(); // a new ray set, grid or a switch: AL and AE from scratch
    work = { true, true, first ? "" : "LAO settings" };
  }
  else if (this->Occlusion && this->Occlusion->SetTransferFunction(request.t1))
  {
    work = { true, true, "T1 opacity" }; // AE integrates the new extinction too (from scratch)
  }
  // Without LAO the tissue the glow is kept to has no other owner: its opacity is checked here.
  const bool tissueChanged =
    request.glowOnlyInTissue && !this->Occlusion && this->Anatomy && this->UpdateOwnTissue(request.t1);
  if (first || before.haveEmission != request.haveEmission || before.ambientEmission != request.ambientEmission ||
    before.glowOnlyInTissue != request.glowOnlyInTissue || tissueChanged ||
    (request.haveEmission && !SameEmission(before.emission, request.emission)))
  {
    work.glow = true;
    const char* what = tissueChanged ? "T1 opacity" : "emission";
    work.why += first ? "" : (work.why.empty() ? what : std::string(" and ") + what);
  }
  this->Pending.light = this->Pending.light || work.light;
  this->Pending.glow = this->Pending.glow || work.glow;
  return work;
}

GlowLighting::Work GlowLighting::SetActivity(
  std::shared_ptr<const Volume> map, const Eigen::Matrix4d& fmriToT1, long mapId)
{
  if (map && (map->Empty() || map->GetComponents() != 1))
  {
    throw InputError("lighting: the activity map must be a non-empty scalar volume");
  }
  this->Map = std::move(map);
  this->MapToT1 = fmriToT1;
  this->MapId = mapId;
  this->Pending.glow = true;
  return { false, true, {} };
}

void GlowLighting::UpdateAmbientLight(const LaoProgress& progress)
{
  if (!this->Pending.light)
  {
    return;
  }
  if (!this->Ready())
  {
    // Nothing to light with (no anatomy or request yet, or LAO off): no AL, nothing pending.
    if (this->Current.ambientLight)
    {
      this->Current.ambientLight.reset();
      ++this->Current.lightVersion;
    }
    this->Pending.light = !this->Anatomy || !this->Wanted;
    return;
  }
  this->Occlusion->SetProgress(progress);
  try
  {
    const Volume& light = this->Occlusion->AmbientLight();
    this->Occlusion->SetProgress({});
    this->Current.ambientLight = std::make_shared<const Volume>(light);
  }
  catch (...)
  {
    this->Occlusion->SetProgress({});
    throw;
  }
  ++this->Current.lightVersion;
  this->Current.ambientLightComputations = ++this->LightComputations;
  this->Pending.light = false;
}

bool GlowLighting::UpdateOwnTissue(const TransferFunction& t1)
{
  std::vector<double> table = ExtinctionTable(*this->Anatomy, t1);
  if (!this->TissueTau.Empty() && table == this->TissueTable)
  {
    return false;
  }
  this->TissueTau = ExtinctionField(*this->Anatomy, t1);
  this->TissueTable = std::move(table);
  return true;
}

const Volume& GlowLighting::TissueExtinction()
{
  if (this->Occlusion)
  {
    return this->Occlusion->Extinction();
  }
  if (this->TissueTau.Empty()) // Apply keeps it up to date; SetAnatomy drops it
  {
    this->UpdateOwnTissue(this->Wanted->t1);
  }
  return this->TissueTau;
}

void GlowLighting::ClearGlow()
{
  this->Current.emission.reset();
  this->Current.ambientEmission.reset();
}

void GlowLighting::UpdateGlow()
{
  if (!this->Pending.glow)
  {
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  this->ClearGlow();
  const bool glows = this->Anatomy && this->Wanted && this->Wanted->haveEmission && this->Map;
  if (glows)
  {
    const GlowRequest& w = *this->Wanted;
    this->Current.emission = EmissionOnBox(*this->Map, w.emission, this->MapToT1, this->Anatomy->GetGeometry(),
      w.glowOnlyInTissue ? &this->TissueExtinction() : nullptr);
    this->Current.activityGrid = this->Map->GetGeometry();
    this->Current.fmriToT1 = this->MapToT1;
    if (this->Occlusion && w.ambientEmission)
    {
      // AE follows the emission field by its difference to the last one AE was given (any
      // change of map, matrix or emission TF); an opacity change makes it start afresh.
      this->Occlusion->SetGlowOnlyInTissue(w.glowOnlyInTissue);
      this->Occlusion->SetActivity(*this->Map, this->MapToT1, w.emission);
      // Uploaded over the box outside which AE is exactly zero (the emitting clusters' reach).
      const Volume& ae = this->Occlusion->EmissionGridAmbientEmission();
      const IndexBox reach = this->Occlusion->AmbientEmissionBox();
      if (!reach.Empty())
      {
        this->Current.ambientEmission = std::make_shared<const Volume>(Crop(ae, reach));
      }
    }
  }
  this->Current.mapId = this->MapId;
  ++this->Current.glowVersion;
  this->Pending.glow = false;
  this->GlowMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

} // namespace neuroglow
