#include "SlidingWindowMoments.h"

#include <Eigen/LU>
#include <vtkSMPTools.h>

#include <stdexcept>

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

SlidingWindowMoments::SlidingWindowMoments(std::size_t voxels, int signals, int regressors)
  : VoxelCount(voxels)
  , BlockCount((voxels + Lanes - 1) / Lanes)
  , P(signals)
  , Q(regressors)
  , Stride(2 * signals + signals * (signals + 1) / 2 + signals * regressors)
{
  if (signals < 1 || regressors < 1 || signals > MaxSize || regressors > MaxSize)
  {
    throw std::invalid_argument("SlidingWindowMoments: 1 to 8 signals and regressors");
  }
  this->Clear();
}

void SlidingWindowMoments::Clear()
{
  this->HaveOrigin = false;
  this->Sums.assign(this->BlockCount * this->Stride * Lanes, 0.0);
  this->N = this->St = this->Stt = 0.0;
  this->Sz = Eigen::VectorXd::Zero(this->Q);
  this->Stz = Eigen::VectorXd::Zero(this->Q);
  this->Szz = Eigen::MatrixXd::Zero(this->Q, this->Q);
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
      UpdateBlock<false>(&this->Sums[static_cast<std::size_t>(b) * this->Stride * Lanes], this->P, this->Q, a, a);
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
      UpdateBlock<true>(&this->Sums[static_cast<std::size_t>(b) * this->Stride * Lanes], this->P, this->Q, a, c);
    }
  });
}

SlidingWindowMoments::Detrend SlidingWindowMoments::PrepareDetrend() const
{
  Detrend d;
  Eigen::Matrix2d m;
  m << this->N, this->St, this->St, this->Stt;
  d.minv = m.inverse();
  d.dz.resize(2, this->Q);
  d.dz.row(0) = this->Sz.transpose();
  d.dz.row(1) = this->Stz.transpose();
  d.n = this->N;
  return d;
}

SlidingWindowMoments::Matrix SlidingWindowMoments::RegressorCovariance() const
{
  const Detrend d = this->PrepareDetrend();
  return (this->Szz - d.dz.transpose() * d.minv * d.dz) / this->N;
}

void SlidingWindowMoments::BlockCovariance(std::size_t block, const Detrend& detrend, double* cyy, double* cyz) const
{
  // Detrended: C = (S_yy - [Sy St_y] Minv [Sy St_y]') / N, and likewise against z.
  const int p = this->P, q = this->Q;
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
        cyz[idx * L + l] = (syz[idx * L + l] - u[a][l] * sz - v[a][l] * stz) * inverseN;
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
