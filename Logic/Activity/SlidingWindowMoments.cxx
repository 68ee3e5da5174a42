#include "SlidingWindowMoments.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <vtkSMPTools.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace neuroglow
{
namespace
{
constexpr int L = SlidingWindowMoments::Lanes;

// One sample's contribution to a block's sums, weighted: sums += w * f(y, t, z). With
// `Two`, a second sample's in the same pass (the one leaving the window).
struct Sample
{
  const float* y; // the block's signals, p x Lanes
  const double* z;
  double t, w;
};

template <bool Two>
void UpdateBlock(double* s, int p, int q, const Sample& a, const Sample& b)
{
  constexpr int M = SlidingWindowMoments::MaxSize;
  double ya[M][L], yb[M][L];
  for (int i = 0; i < p; ++i)
  {
    for (int l = 0; l < L; ++l)
    {
      ya[i][l] = a.w * a.y[i * L + l];
      yb[i][l] = Two ? b.w * b.y[i * L + l] : 0.0;
    }
  }
  for (int i = 0; i < p; ++i)
  {
    double* sy = s + i * L;
    double* sty = s + (p + i) * L;
    for (int l = 0; l < L; ++l)
    {
      sy[l] += Two ? ya[i][l] + yb[i][l] : ya[i][l];
      sty[l] += Two ? a.t * ya[i][l] + b.t * yb[i][l] : a.t * ya[i][l];
    }
  }
  double* syy = s + 2 * p * L;
  for (int i = 0; i < p; ++i)
  {
    for (int j = i; j < p; ++j, syy += L)
    {
      const float* yai = a.y + j * L;
      const float* ybi = Two ? b.y + j * L : nullptr;
      for (int l = 0; l < L; ++l)
      {
        syy[l] += Two ? ya[i][l] * yai[l] + yb[i][l] * ybi[l] : ya[i][l] * yai[l];
      }
    }
  }
  double* syz = syy;
  for (int i = 0; i < p; ++i)
  {
    for (int c = 0; c < q; ++c, syz += L)
    {
      for (int l = 0; l < L; ++l)
      {
        syz[l] += Two ? ya[i][l] * a.z[c] + yb[i][l] * b.z[c] : ya[i][l] * a.z[c];
      }
    }
  }
}
} // namespace

SlidingWindowMoments::SlidingWindowMoments(std::size_t voxels, int signals, int regressors, int nuisance)
  : VoxelCount(voxels)
  , BlockCount((voxels + Lanes - 1) / Lanes)
  , P(signals)
  , Q(regressors)
  , K(nuisance)
  , Stride(2 * signals + signals * (signals + 1) / 2 + signals * (regressors + nuisance))
{
  if (signals < 1 || regressors < 1 || nuisance < 0 || signals > MaxSize || regressors + nuisance > MaxSize)
  {
    throw std::invalid_argument(
      "SlidingWindowMoments: 1 to " + std::to_string(MaxSize) + " signals, and regressors with the nuisance");
  }
  this->Clear();
}

void SlidingWindowMoments::Clear()
{
  this->HaveOrigin = false;
  this->Sums.assign(this->BlockCount * this->Stride * Lanes, 0.0);
  this->N = this->St = this->Stt = 0.0;
  this->Sz = Eigen::VectorXd::Zero(this->Q + this->K);
  this->Stz = Eigen::VectorXd::Zero(this->Q + this->K);
  this->Szz = Eigen::MatrixXd::Zero(this->Q + this->K, this->Q + this->K);
}

void SlidingWindowMoments::AddShared(double t, const Eigen::VectorXd& z, double weight)
{
  if (!this->HaveOrigin)
  {
    this->HaveOrigin = true;
    this->T0 = t;
  }
  const double tr = t - this->T0;
  this->N += weight;
  this->St += weight * tr;
  this->Stt += weight * tr * tr;
  this->Sz += weight * z;
  this->Stz += weight * tr * z;
  this->Szz += weight * z * z.transpose();
}

void SlidingWindowMoments::Accumulate(double t, const std::vector<float>& y, const Eigen::VectorXd& z, double weight)
{
  this->AddShared(t, z, weight);
  const Sample in{ nullptr, z.data(), t - this->T0, weight };
  vtkSMPTools::For(0, static_cast<vtkIdType>(this->BlockCount), [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType b = begin; b < end; ++b)
    {
      Sample a = in;
      a.y = &y[static_cast<std::size_t>(b) * this->P * Lanes];
      UpdateBlock<false>(
        &this->Sums[static_cast<std::size_t>(b) * this->Stride * Lanes], this->P, this->Q + this->K, a, a);
    }
  });
}

void SlidingWindowMoments::Slide(double tIn, const std::vector<float>& yIn, const Eigen::VectorXd& zIn, double tOut,
  const std::vector<float>& yOut, const Eigen::VectorXd& zOut)
{
  this->AddShared(tIn, zIn, +1.0);
  this->AddShared(tOut, zOut, -1.0);
  const Sample in{ nullptr, zIn.data(), tIn - this->T0, +1.0 };
  const Sample out{ nullptr, zOut.data(), tOut - this->T0, -1.0 };
  vtkSMPTools::For(0, static_cast<vtkIdType>(this->BlockCount), [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType b = begin; b < end; ++b)
    {
      const std::size_t offset = static_cast<std::size_t>(b) * this->P * Lanes;
      Sample a = in, c = out;
      a.y = &yIn[offset];
      c.y = &yOut[offset];
      UpdateBlock<true>(
        &this->Sums[static_cast<std::size_t>(b) * this->Stride * Lanes], this->P, this->Q + this->K, a, c);
    }
  });
}

SlidingWindowMoments::Detrend SlidingWindowMoments::PrepareDetrend() const
{
  Detrend d;
  Eigen::Matrix2d m;
  m << this->N, this->St, this->St, this->Stt;
  d.minv = m.inverse();
  d.dz.resize(2, this->Q + this->K);
  d.dz.row(0) = this->Sz.transpose();
  d.dz.row(1) = this->Stz.transpose();
  d.n = this->N;
  if (this->K == 0)
  {
    return d;
  }
  // W from the eigenvectors of the nuisance's correlation matrix (scale-free: translations
  // in mm and rotations in radians differ by 1e3), dropping directions below 1e-8 of the
  // largest and columns without variance.
  const Matrix all = this->DetrendedRegressorCovariance(d);
  const Matrix cnn = all.bottomRightCorner(this->K, this->K);
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(this->K);
  for (int j = 0; j < this->K; ++j)
  {
    scale[j] = cnn(j, j) > 0.0 ? 1.0 / std::sqrt(cnn(j, j)) : 0.0;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(scale.asDiagonal() * cnn * scale.asDiagonal());
  const Eigen::VectorXd& lambda = eigen.eigenvalues();
  const double top = lambda.maxCoeff();
  std::vector<int> kept;
  for (int m = 0; m < this->K; ++m)
  {
    if (top > 0.0 && lambda[m] > 1e-8 * top)
    {
      kept.push_back(m);
    }
  }
  d.rank = static_cast<int>(kept.size());
  d.whiten.setZero(this->K, d.rank);
  for (int r = 0; r < d.rank; ++r)
  {
    d.whiten.col(r) = scale.asDiagonal() * eigen.eigenvectors().col(kept[r]) / std::sqrt(lambda[kept[r]]);
  }
  d.task = d.whiten.transpose() * all.bottomLeftCorner(this->K, this->Q);
  return d;
}

SlidingWindowMoments::Matrix SlidingWindowMoments::DetrendedRegressorCovariance(const Detrend& d) const
{
  return (this->Szz - d.dz.transpose() * d.minv * d.dz) / this->N;
}

SlidingWindowMoments::Matrix SlidingWindowMoments::RegressorCovariance() const
{
  const Detrend d = this->PrepareDetrend();
  const Matrix all = this->DetrendedRegressorCovariance(d);
  if (d.rank == 0)
  {
    return all.topLeftCorner(this->Q, this->Q);
  }
  return all.topLeftCorner(this->Q, this->Q) - d.task.transpose() * d.task;
}

void SlidingWindowMoments::PartialOutNuisance(const Detrend& d, const double* yzAll, double* cyy, double* cyz) const
{
  // yhat = C_yN W per signal (p x rank); C_yy -= yhat yhat', C_yz -= yhat (W' C_Nz).
  const int p = this->P, q = this->Q, all = this->Q + this->K;
  double yhat[MaxSize][MaxSize][L];
  for (int a = 0; a < p; ++a)
  {
    for (int r = 0; r < d.rank; ++r)
    {
      double* out = yhat[a][r];
      std::fill(out, out + L, 0.0);
      for (int j = 0; j < this->K; ++j)
      {
        const double w = d.whiten(j, r);
        const double* yn = yzAll + (a * all + q + j) * L;
        for (int l = 0; l < L; ++l)
        {
          out[l] += yn[l] * w;
        }
      }
    }
  }
  for (int a = 0, idx = 0; a < p; ++a)
  {
    for (int b = a; b < p; ++b, ++idx)
    {
      for (int r = 0; r < d.rank; ++r)
      {
        for (int l = 0; l < L; ++l)
        {
          cyy[idx * L + l] -= yhat[a][r][l] * yhat[b][r][l];
        }
      }
    }
  }
  for (int a = 0; a < p; ++a)
  {
    for (int c = 0; c < q; ++c)
    {
      double* out = cyz + (a * q + c) * L;
      std::copy(yzAll + (a * all + c) * L, yzAll + (a * all + c + 1) * L, out);
      for (int r = 0; r < d.rank; ++r)
      {
        const double g = d.task(r, c);
        for (int l = 0; l < L; ++l)
        {
          out[l] -= yhat[a][r][l] * g;
        }
      }
    }
  }
}

void SlidingWindowMoments::BlockCovariance(std::size_t block, const Detrend& detrend, double* cyy, double* cyz) const
{
  if (this->K == 0)
  {
    this->DetrendedBlock(block, detrend, cyy, cyz);
  }
  else
  {
    this->NuisanceBlock(block, detrend, cyy, cyz);
  }
}

void SlidingWindowMoments::NuisanceBlock(std::size_t block, const Detrend& detrend, double* cyy, double* cyz) const
{
  double yzAll[MaxSize * MaxSize * L]; // the regressors' and the nuisance's columns
  this->DetrendedBlock(block, detrend, cyy, yzAll);
  this->PartialOutNuisance(detrend, yzAll, cyy, cyz);
}

void SlidingWindowMoments::DetrendedBlock(std::size_t block, const Detrend& detrend, double* cyy, double* yz) const
{
  // Detrended: C = (S_yy - [Sy St_y] Minv [Sy St_y]') / N, and likewise against all of z.
  const int p = this->P, q = this->Q + this->K;
  const double* s = &this->Sums[block * this->Stride * Lanes];
  const double m00 = detrend.minv(0, 0), m01 = detrend.minv(0, 1), m11 = detrend.minv(1, 1);
  const double inverseN = 1.0 / detrend.n;
  double u[MaxSize][L], v[MaxSize][L]; // Minv [Sy; St_y] per signal
  for (int a = 0; a < p; ++a)
  {
    for (int l = 0; l < L; ++l)
    {
      const double sy = s[a * L + l], sty = s[(p + a) * L + l];
      u[a][l] = m00 * sy + m01 * sty;
      v[a][l] = m01 * sy + m11 * sty;
    }
  }
  const double* syy = s + 2 * p * L;
  for (int a = 0, idx = 0; a < p; ++a)
  {
    for (int b = a; b < p; ++b, ++idx)
    {
      const double* sy = s + b * L;
      const double* sty = s + (p + b) * L;
      for (int l = 0; l < L; ++l)
      {
        cyy[idx * L + l] = (syy[idx * L + l] - u[a][l] * sy[l] - v[a][l] * sty[l]) * inverseN;
      }
    }
  }
  const double* syz = syy + p * (p + 1) / 2 * L;
  for (int a = 0; a < p; ++a)
  {
    for (int c = 0; c < q; ++c)
    {
      const double sz = detrend.dz(0, c), stz = detrend.dz(1, c);
      const int idx = a * q + c;
      for (int l = 0; l < L; ++l)
      {
        yz[idx * L + l] = (syz[idx * L + l] - u[a][l] * sz - v[a][l] * stz) * inverseN;
      }
    }
  }
}

void SlidingWindowMoments::VoxelCovariance(std::size_t v, const Detrend& detrend, Small& cyy, Small& cyz) const
{
  const int p = this->P, q = this->Q;
  double yy[MaxSize * (MaxSize + 1) / 2 * L], yz[MaxSize * MaxSize * L];
  this->BlockCovariance(v / Lanes, detrend, yy, yz);
  const std::size_t l = v % Lanes;
  cyy.resize(p, p);
  for (int a = 0; a < p; ++a)
  {
    for (int b = a; b < p; ++b)
    {
      cyy(a, b) = cyy(b, a) = yy[PackedIndex(a, b, p) * L + l];
    }
  }
  cyz.resize(p, q);
  for (int a = 0; a < p; ++a)
  {
    for (int c = 0; c < q; ++c)
    {
      cyz(a, c) = yz[(a * q + c) * L + l];
    }
  }
}

} // namespace neuroglow
