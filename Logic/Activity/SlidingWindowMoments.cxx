#include "SlidingWindowMoments.h"

#include <Eigen/LU>
#include <vtkSMPTools.h>

namespace neuroglow
{

SlidingWindowMoments::SlidingWindowMoments(std::size_t voxels, int signals, int regressors)
  : VoxelCount(voxels)
  , P(signals)
  , Q(regressors)
  , Stride(2 * signals + signals * (signals + 1) / 2 + signals * regressors)
{
  this->Clear();
}

void SlidingWindowMoments::Clear()
{
  this->HaveOrigin = false;
  this->Sums.assign(this->VoxelCount * this->Stride, 0.0);
  this->N = this->St = this->Stt = 0.0;
  this->Sz = Eigen::VectorXd::Zero(this->Q);
  this->Stz = Eigen::VectorXd::Zero(this->Q);
  this->Szz = Eigen::MatrixXd::Zero(this->Q, this->Q);
}

void SlidingWindowMoments::Accumulate(double t, const std::vector<float>& y,
  const Eigen::VectorXd& z, double weight, const std::vector<unsigned char>& active)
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

  const int p = this->P, q = this->Q, stride = this->Stride;
  const double* zp = z.data();
  vtkSMPTools::For(0, static_cast<vtkIdType>(this->VoxelCount), [&](vtkIdType begin, vtkIdType end) {
    double yv[16];
    for (vtkIdType v = begin; v < end; ++v)
    {
      if (!active.empty() && !active[v])
      {
        continue;
      }
      for (int a = 0; a < p; ++a)
      {
        yv[a] = y[v * p + a];
      }
      double* s = &this->Sums[static_cast<std::size_t>(v) * stride];
      for (int a = 0; a < p; ++a)
      {
        s[a] += weight * yv[a];
        s[p + a] += weight * tr * yv[a];
      }
      double* syy = s + 2 * p;
      for (int a = 0, idx = 0; a < p; ++a)
      {
        const double wa = weight * yv[a];
        for (int b = a; b < p; ++b, ++idx)
        {
          syy[idx] += wa * yv[b];
        }
      }
      double* syz = syy + p * (p + 1) / 2;
      for (int a = 0; a < p; ++a)
      {
        const double wa = weight * yv[a];
        for (int b = 0; b < q; ++b)
        {
          syz[a * q + b] += wa * zp[b];
        }
      }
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
  return d;
}

SlidingWindowMoments::Matrix SlidingWindowMoments::RegressorCovariance() const
{
  const Detrend d = this->PrepareDetrend();
  return (this->Szz - d.dz.transpose() * d.minv * d.dz) / this->N;
}

void SlidingWindowMoments::VoxelCovariance(
  std::size_t v, const Detrend& detrend, Small& cyy, Small& cyz) const
{
  const int p = this->P, q = this->Q;
  const double* s = &this->Sums[v * this->Stride];
  Small dy(2, p);
  for (int a = 0; a < p; ++a)
  {
    dy(0, a) = s[a];
    dy(1, a) = s[p + a];
  }
  cyy.resize(p, p);
  const double* syy = s + 2 * p;
  for (int a = 0, idx = 0; a < p; ++a)
  {
    for (int b = a; b < p; ++b, ++idx)
    {
      cyy(a, b) = cyy(b, a) = syy[idx];
    }
  }
  const Small mdy = detrend.minv * dy; // 2 x p
  cyy.noalias() -= dy.transpose() * mdy;
  cyy /= this->N;
  const double* syz = syy + p * (p + 1) / 2;
  cyz.resize(p, q);
  for (int a = 0; a < p; ++a)
  {
    for (int b = 0; b < q; ++b)
    {
      cyz(a, b) = syz[a * q + b];
    }
  }
  cyz.noalias() -= mdy.transpose() * detrend.dz;
  cyz /= this->N;
}

} // namespace neuroglow
