#pragma once
// The two optical fields LAO integrates, on the T1 grid:
//  - extinction tau (per mm) of the T1 through its transfer function (classified per voxel,
//    then sampled trilinearly by the integrators);
//  - emission cE (RGB per mm) of the activity map through the emission transfer function:
//    cE = colour(e) * opacity(e), e the activity sampled (trilinearly, in world space through
//    the fMRI->T1 matrix) at each T1 voxel centre. Below the emission TF's threshold
//    (opacity 0) nothing glows.

#include "IndexBox.h"
#include "TransferFunction.h"
#include "Volume.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace neuroglow
{

/// tau = -ln(1 - alpha(v)) / unit for every voxel value v. `unitMm` <= 0 takes the transfer
/// function's own ScalarOpacityUnitDistance. The opacity function is tabulated once over the
/// data range (at every integer for integer-valued data up to 65536 levels, otherwise 8192
/// points, linear in between), so a value is classified as the TF's own evaluation would.
Volume ExtinctionField(const Volume& t1, const TransferFunction& tf, double unitMm = 0.0);

/// The tabulated extinction that ExtinctionField uses (for change detection: AL depends on
/// the opacity only, not on the colours).
std::vector<double> ExtinctionTable(const Volume& t1, const TransferFunction& tf, double unitMm = 0.0);

/// The emission transfer function tabulated for repeated evaluation: colour x opacity at 4096
/// nodes over its range (linear between), and where its opacity is non-zero. The functions
/// below tabulate it on each call otherwise (some ms of VTK evaluations), so a live session
/// keeps one for as long as the transfer function does not change.
class EmissionTransfer
{
public:
  explicit EmissionTransfer(const TransferFunction& tf);
  /// Whether this tabulates `tf` as it is now: the same VTK functions, unmodified since.
  bool Tabulates(const TransferFunction& tf) const;

  struct Table;
  const Table& Tabulated() const { return *this->Values; }

private:
  std::shared_ptr<const Table> Values;
  vtkSmartPointer<vtkColorTransferFunction> Color; // kept, so the identity test cannot be fooled
  vtkSmartPointer<vtkPiecewiseFunction> Opacity;
  vtkMTimeType ColorTime = 0, OpacityTime = 0;
};

/// The T1 voxels that may emit: the bounding box of the emitting fMRI voxels (opacity > 0,
/// widened by one fMRI voxel for interpolation) mapped to the T1 grid; empty if nothing glows.
/// `fmriToT1` maps fMRI world to T1 world (RAS mm).
IndexBox EmittingBox(
  const Volume& activity, const TransferFunction& emissionTf, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid);
IndexBox EmittingBox(
  const Volume& activity, const EmissionTransfer& emission, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid);
/// The same per connected group of emitting fMRI cells (neighbours by a face, an edge or a
/// corner): each group's box, those that overlap merged, so the boxes are disjoint and hold
/// all the emission; two activations far apart are two boxes, not the box around both.
std::vector<IndexBox> EmittingBoxes(
  const Volume& activity, const EmissionTransfer& emission, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid);

/// Writes cE of `activity` into the 3-component `rgb` (T1 grid) for the voxels of `box`;
/// voxels outside the box are left as they are. A voxel inside an fMRI cell that cannot emit
/// (no value between its 8 corners has opacity) is zero without being sampled.
void EvaluateEmission(const Volume& activity, const TransferFunction& emissionTf, const Eigen::Matrix4d& fmriToT1,
  const IndexBox& box, Volume& rgb);
void EvaluateEmission(const Volume& activity, const EmissionTransfer& emission, const Eigen::Matrix4d& fmriToT1,
  const IndexBox& box, Volume& rgb);

/// Zeroes cE wherever the T1 shows no tissue: its extinction `tau` (ExtinctionField) is 0,
/// i.e. the T1's transfer function gives no opacity there. This is the paper's guarantee
/// that activity is shown only where the transfer function shows tissue. `box` is in tau's
/// grid; `rgb` (3 components) covers the box of tau's grid whose first voxel is `rgbAt`
/// ({0, 0, 0} when rgb is on tau's whole grid).
void KeepEmissionInTissue(const Volume& tau, const IndexBox& box, const std::array<int, 3>& rgbAt, Volume& rgb);

/// cE on the whole T1 grid (zero outside the emitting box).
Volume ComputeEmission(
  const Volume& activity, const TransferFunction& emissionTf, const Eigen::Matrix4d& fmriToT1, const Geometry& t1Grid);

} // namespace neuroglow
