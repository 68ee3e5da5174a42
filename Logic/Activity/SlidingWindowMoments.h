#pragma once
// Running sums over a sliding window, per voxel, from which covariances with a linear drift
// (1, t) removed are formed exactly: adding the newest sample and removing the one that
// leaves the window costs O(voxels), independent of the window length.
//
// Per voxel, p signals y (e.g. the 5 spatially filtered time series); shared by all voxels,
// q regressors z(t) (e.g. the CCA's temporal basis and the expected response) followed by k
// nuisance regressors (e.g. the 6 realignment parameters), which are partialled out of both
// sides after the drift: C_yy|N = C_yy - C_yN C_NN^+ C_Ny, C_yz|N likewise, with the
// pseudo-inverse, so a constant or collinear nuisance column (no motion yet) costs nothing
// and is not counted. Kept: sums of y, t*y, y*y', y*z'; shared: N, sums of t, t^2, z, t*z,
// z*z'. Time is taken relative to the first sample. Pass y relative to a per-voxel baseline (SlidingWindowActivity
// passes the difference to the first volume): that leaves the detrended covariances unchanged and keeps the sums small
// (less cancellation).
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
  /// Signals, and regressors with the nuisance, per voxel, at most: the CCA's 5 columns or a
  /// GLM of 4 conditions with derivatives, plus 6 motion parameters and their derivatives.
  static constexpr int MaxSize = 20;
  static constexpr int Lanes = 8; // voxels per block
  /// Small matrices on the stack (no allocation per voxel).
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxSize, MaxSize>;

  /// The shared part of the detrending, computed once per map.
  struct Detrend
  {
    Eigen::Matrix2d minv; // [N, sum t; sum t, sum t^2]^-1
    Small dz;             // [sum z; sum t z] (2 x (q + k))
    double n = 0.0;
    /// The nuisance's detrended covariance C_NN = W^-T W^-1 on its range: `whiten` (k x rank)
    /// is W, so C_yN C_NN^+ C_Ny = (C_yN W)(C_yN W)'; `task` (rank x q) is W' C_N,z.
    int rank = 0; // independent nuisance columns: what they cost in degrees of freedom
    Small whiten, task;
  };

  /// `nuisance` regressors follow the `regressors` in every z passed in; covariances and
  /// Regressors() are of the first `regressors` only, with the nuisance partialled out.
  SlidingWindowMoments(std::size_t voxels, int signals, int regressors, int nuisance = 0);

  std::size_t Voxels() const { return this->VoxelCount; }
  std::size_t Blocks() const { return this->BlockCount; }
  int Signals() const { return this->P; }
  int Regressors() const { return this->Q; }
  int Nuisance() const { return this->K; }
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

  /// Shared detrended covariance of the regressors (q x q), sums divided by N, the nuisance
  /// partialled out.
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
  int P, Q, K; // signals, regressors, nuisance regressors
  int Stride;  // sums per voxel: Sy[p], Sty[p], Syy[p(p+1)/2], Syz[p*(q+k)]
  bool HaveOrigin = false;
  double T0 = 0.0;
  std::vector<double> Sums; // per block: Stride x Lanes
  double N = 0.0, St = 0.0, Stt = 0.0;
  Eigen::VectorXd Sz, Stz;
  Eigen::MatrixXd Szz;

  void AddShared(double t, const Eigen::VectorXd& z, double weight);
  /// All regressors' detrended covariance ((q + k) x (q + k)), divided by N.
  Matrix DetrendedRegressorCovariance(const Detrend& d) const;
  void PartialOutNuisance(const Detrend& d, const double* yzAll, double* cyy, double* cyz) const;
  /// BlockCovariance's parts: the drift removed from every column of z into `yz` (p x (q + k)),
  /// and with a nuisance, that then partialled out. Apart so that the nuisance's scratch
  /// (25 KB on the stack) is not in the frame of every block without one (the GLM's update
  /// measured 20% slower on a whole-brain grid with it there).
  void DetrendedBlock(std::size_t block, const Detrend& detrend, double* cyy, double* yz) const;
  [[gnu::noinline]] void NuisanceBlock(std::size_t block, const Detrend& detrend, double* cyy, double* cyz) const;
};

} // namespace neuroglow
