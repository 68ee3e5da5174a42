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
//
// Layout: voxels are taken in blocks of `Lanes`, and within a block every quantity is stored
// component-major (all lanes of one sum side by side), so that the per-voxel arithmetic runs
// as loops over lanes that the compiler vectorises. Signals y use the same layout
// (SignalIndex); lanes past the last voxel are zero and stay zero.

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
  static constexpr int Lanes = 8;   // voxels per block
  /// Small matrices on the stack (no allocation per voxel).
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxSize, MaxSize>;

  /// The shared part of the detrending, computed once per map.
  struct Detrend
  {
    Eigen::Matrix2d minv; // [N, sum t; sum t, sum t^2]^-1
    Small dz;             // [sum z; sum t z] (2 x q)
    double n = 0.0;
  };

  SlidingWindowMoments(std::size_t voxels, int signals, int regressors);

  std::size_t Voxels() const { return this->VoxelCount; }
  std::size_t Blocks() const { return this->BlockCount; }
  int Signals() const { return this->P; }
  int Regressors() const { return this->Q; }
  double Count() const { return this->N; }

  /// Where signal a of voxel v goes in a signal vector (of SignalSize() floats).
  std::size_t SignalIndex(std::size_t v, int a) const { return ((v / Lanes) * this->P + a) * Lanes + v % Lanes; }
  std::size_t SignalSize() const { return this->BlockCount * this->P * Lanes; }

  /// Adds (weight +1) or removes (weight -1) one sample at time t (s): `y` the signals
  /// (SignalIndex layout), `z` the regressors at t.
  void Accumulate(double t, const std::vector<float>& y, const Eigen::VectorXd& z, double weight);
  /// Adds one sample and removes another in one pass over the sums (half the memory
  /// traffic of two Accumulate calls).
  void Slide(double tIn, const std::vector<float>& yIn, const Eigen::VectorXd& zIn, double tOut,
    const std::vector<float>& yOut, const Eigen::VectorXd& zOut);
  void Clear();

  /// Shared detrended covariance of the regressors (q x q), sums divided by N.
  Matrix RegressorCovariance() const;
  Detrend PrepareDetrend() const;
  /// Detrended covariances (divided by N) of the voxels of one block, component-major:
  /// `cyy` the packed upper triangle of the p x p matrix (entry (a, b), a <= b, at
  /// PackedIndex(a, b), times Lanes), `cyz` the p x q matrix (entry (a, c) at a q + c).
  void BlockCovariance(std::size_t block, const Detrend& detrend, double* cyy, double* cyz) const;
  /// The same for one voxel, as matrices (tests, references).
  void VoxelCovariance(std::size_t v, const Detrend& detrend, Small& cyy, Small& cyz) const;

  /// Position of (a, b), a <= b, in a packed upper triangle of a p x p matrix.
  static int PackedIndex(int a, int b, int p) { return a * p - a * (a - 1) / 2 + (b - a); }

private:
  std::size_t VoxelCount, BlockCount;
  int P, Q;
  int Stride; // sums per voxel: Sy[p], Sty[p], Syy[p(p+1)/2], Syz[p*q]
  bool HaveOrigin = false;
  double T0 = 0.0;
  std::vector<double> Sums; // per block: Stride x Lanes
  double N = 0.0, St = 0.0, Stt = 0.0;
  Eigen::VectorXd Sz, Stz;
  Eigen::MatrixXd Szz;

  void AddShared(double t, const Eigen::VectorXd& z, double weight);
};

} // namespace neuroglow
