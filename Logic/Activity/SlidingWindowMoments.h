#pragma once
// Running sums over a sliding window, per voxel, from which covariances with a linear drift
// (1, t) removed are formed exactly: adding the newest sample and removing the one that
// leaves the window costs O(voxels), independent of the window length.
//
// Per voxel, p signals y (e.g. the 5 spatially filtered time series); shared by all voxels,
// q regressors z(t) (e.g. the CCA's temporal basis and the expected response). Kept: sums of
// y, t*y, y*y', y*z'; shared: N, sums of t, t^2, z, t*z, z*z'. Time is taken relative to the
// first sample. Pass y relative to a per-voxel baseline (SlidingWindowActivity passes the
// difference to the first volume): that leaves the detrended covariances unchanged and
// keeps the sums small (less cancellation).

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace neuroglow
{

class SlidingWindowMoments
{
public:
  using Matrix = Eigen::MatrixXd;
  static constexpr int MaxSize = 8; // signals and regressors per voxel, at most
  /// Small matrices on the stack (no allocation per voxel in the hot loop).
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxSize, MaxSize>;

  /// The shared part of the detrending, computed once per map.
  struct Detrend
  {
    Eigen::Matrix2d minv;
    Small dz; // [sum z; sum t z] (2 x q)
  };

  SlidingWindowMoments(std::size_t voxels, int signals, int regressors);

  /// Adds (weight +1) or removes (weight -1) one sample at time t (s). `y` holds
  /// voxels x signals values (voxel-major), `z` the regressors at t. Voxels whose `active`
  /// entry is 0 are skipped (pass an empty vector for all).
  void Accumulate(double t, const std::vector<float>& y, const Eigen::VectorXd& z, double weight,
    const std::vector<unsigned char>& active);
  void Clear();

  double Count() const { return this->N; }
  std::size_t Voxels() const { return this->VoxelCount; }
  int Signals() const { return this->P; }
  int Regressors() const { return this->Q; }

  /// Shared detrended covariance of the regressors (q x q), sums divided by N.
  Matrix RegressorCovariance() const;
  Detrend PrepareDetrend() const;
  /// Detrended covariances of voxel v: cyy (p x p) and cyz (p x q), divided by N.
  void VoxelCovariance(std::size_t v, const Detrend& detrend, Small& cyy, Small& cyz) const;

private:
  std::size_t VoxelCount;
  int P, Q;
  int Stride; // doubles per voxel
  bool HaveOrigin = false;
  double T0 = 0.0;
  std::vector<double> Sums;    // per voxel: Sy[p], Sty[p], Syy[p(p+1)/2], Syz[p*q]
  double N = 0.0, St = 0.0, Stt = 0.0;
  Eigen::VectorXd Sz, Stz;
  Eigen::MatrixXd Szz;
};

} // namespace neuroglow
