// ITK's v4 registration, smoothing and resampling behind the plain-type boundary of
// ItkRegistration.h. Nothing of NeuroGlow that includes Eigen may be included here.
#include "ItkRegistration.h"

#include <itkAffineTransform.h>
#include <itkCommand.h>
#include <itkCorrelationImageToImageMetricv4.h>
#include <itkImage.h>
#include <itkImageMaskSpatialObject.h>
#include <itkImageRegistrationMethodv4.h>
#include <itkLinearInterpolateImageFunction.h>
#include <itkMattesMutualInformationImageToImageMetricv4.h>
#include <itkMeanSquaresImageToImageMetricv4.h>
#include <itkRegularStepGradientDescentOptimizerv4.h>
#include <itkResampleImageFilter.h>
#include <itkSmoothingRecursiveGaussianImageFilter.h>
#include <itkVersorRigid3DTransform.h>
#include <itkWindowedSincInterpolateImageFunction.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace neuroglow::itkbridge
{
namespace
{
using Image = itk::Image<float, 3>;
using MaskImage = itk::Image<unsigned char, 3>;
using Optimizer = itk::RegularStepGradientDescentOptimizerv4<double>;

template <typename TImage>
void SetGeometry(TImage* image, const ImageView& v)
{
  typename TImage::RegionType region;
  typename TImage::SizeType size;
  typename TImage::SpacingType spacing;
  typename TImage::PointType origin;
  typename TImage::DirectionType direction;
  for (unsigned a = 0; a < 3; ++a)
  {
    size[a] = static_cast<itk::SizeValueType>(v.dims[a]);
    spacing[a] = v.spacing[a];
    origin[a] = v.origin[a];
    for (unsigned b = 0; b < 3; ++b)
    {
      direction(a, b) = v.direction[3 * a + b];
    }
  }
  region.SetSize(size);
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
}

std::size_t VoxelCount(const ImageView& v)
{
  return static_cast<std::size_t>(v.dims[0]) * static_cast<std::size_t>(v.dims[1]) *
    static_cast<std::size_t>(v.dims[2]);
}

// An ITK image over the caller's buffer (not copied, not owned).
Image::Pointer Wrap(const ImageView& v)
{
  if (v.voxels == nullptr || VoxelCount(v) == 0)
  {
    throw std::runtime_error("empty image given to registration");
  }
  auto image = Image::New();
  SetGeometry(image.GetPointer(), v);
  image->GetPixelContainer()->SetImportPointer(
    const_cast<float*>(v.voxels), static_cast<itk::SizeValueType>(VoxelCount(v)), false);
  return image;
}

ImageView ViewOf(const Image* image)
{
  ImageView v;
  for (unsigned a = 0; a < 3; ++a)
  {
    v.dims[a] = static_cast<int>(image->GetLargestPossibleRegion().GetSize()[a]);
    v.spacing[a] = image->GetSpacing()[a];
    v.origin[a] = image->GetOrigin()[a];
    for (unsigned b = 0; b < 3; ++b)
    {
      v.direction[3 * a + b] = image->GetDirection()(a, b);
    }
  }
  return v;
}

template <typename TTransform>
void SetFromAffine(TTransform* t, const Affine3x4& m, const std::array<double, 3>& centre)
{
  typename TTransform::MatrixType a;
  typename TTransform::InputPointType c;
  typename TTransform::OutputVectorType translation;
  for (unsigned r = 0; r < 3; ++r)
  {
    c[r] = centre[r];
    for (unsigned k = 0; k < 3; ++k)
    {
      a(r, k) = m[4 * r + k];
    }
  }
  // x' = A x + b = A (x - c) + c + t  with  t = A c + b - c.
  for (unsigned r = 0; r < 3; ++r)
  {
    translation[r] = m[4 * r + 3] - centre[r];
    for (unsigned k = 0; k < 3; ++k)
    {
      translation[r] += a(r, k) * centre[k];
    }
  }
  t->SetCenter(c);
  t->SetMatrix(a);
  t->SetTranslation(translation);
}

template <typename TTransform>
Affine3x4 ToAffine(const TTransform* t)
{
  Affine3x4 m{};
  const auto& a = t->GetMatrix();
  const auto& b = t->GetOffset();
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned k = 0; k < 3; ++k)
    {
      m[4 * r + k] = a(r, k);
    }
    m[4 * r + 3] = b[r];
  }
  return m;
}

// The versor's vector part v is sin(theta/2) * axis: a unit change of it turns points at
// radius R by about 2R mm. Matrix entries move points at radius R by R mm. Scales are the
// squares (ITK divides the gradient by them), so one optimizer step is in mm for all.
template <typename TTransform>
itk::OptimizerParameters<double> PhysicalScales(const TTransform* t, double radiusMm);

template <>
itk::OptimizerParameters<double> PhysicalScales(const itk::VersorRigid3DTransform<double>* t, double r)
{
  itk::OptimizerParameters<double> s(t->GetNumberOfParameters());
  for (unsigned i = 0; i < 3; ++i)
  {
    s[i] = 4.0 * r * r;
    s[3 + i] = 1.0;
  }
  return s;
}

template <>
itk::OptimizerParameters<double> PhysicalScales(const itk::AffineTransform<double, 3>* t, double r)
{
  itk::OptimizerParameters<double> s(t->GetNumberOfParameters());
  for (unsigned i = 0; i < 9; ++i)
  {
    s[i] = r * r;
  }
  for (unsigned i = 9; i < 12; ++i)
  {
    s[i] = 1.0;
  }
  return s;
}

itk::ImageToImageMetricv4<Image, Image>::Pointer MakeMetric(const RegistrationRequest& request)
{
  switch (request.metric)
  {
    case MetricKind::MeanSquares: return itk::MeanSquaresImageToImageMetricv4<Image, Image>::New().GetPointer();
    case MetricKind::Correlation: return itk::CorrelationImageToImageMetricv4<Image, Image>::New().GetPointer();
    case MetricKind::MattesMutualInformation:
    {
      auto mi = itk::MattesMutualInformationImageToImageMetricv4<Image, Image>::New();
      mi->SetNumberOfHistogramBins(static_cast<itk::SizeValueType>(std::max(8, request.histogramBins)));
      return mi.GetPointer();
    }
  }
  throw std::logic_error("unknown metric");
}

// Restricts `metric` to the fixed voxels where `maskVoxels` is non-zero (empty: all). The
// returned image wraps `maskVoxels` and must live as long as the metric is used.
MaskImage::Pointer RestrictToMask(itk::ImageToImageMetricv4<Image, Image>* metric,
  const std::vector<unsigned char>& maskVoxels, const ImageView& fixedView)
{
  if (maskVoxels.empty())
  {
    return nullptr;
  }
  if (maskVoxels.size() != VoxelCount(fixedView))
  {
    throw std::runtime_error("registration mask is not on the fixed image's grid");
  }
  auto maskImage = MaskImage::New();
  SetGeometry(maskImage.GetPointer(), fixedView);
  maskImage->GetPixelContainer()->SetImportPointer(
    const_cast<unsigned char*>(maskVoxels.data()), static_cast<itk::SizeValueType>(maskVoxels.size()), false);
  auto mask = itk::ImageMaskSpatialObject<3>::New();
  mask->SetImage(maskImage);
  mask->Update();
  metric->SetFixedImageMask(mask);
  return maskImage;
}

template <typename TTransform>
Optimizer::Pointer MakeOptimizer(const TTransform* transform, const RegistrationRequest& request)
{
  auto optimizer = Optimizer::New();
  optimizer->SetScales(PhysicalScales(transform, request.radiusMm));
  optimizer->SetLearningRate(request.maxStepMm);
  optimizer->SetMinimumStepLength(request.minStepMm);
  optimizer->SetRelaxationFactor(request.relaxation);
  optimizer->SetGradientMagnitudeTolerance(1e-10);
  optimizer->SetNumberOfIterations(static_cast<itk::SizeValueType>(std::max(1, request.levels.front().iterations)));
  return optimizer;
}

// The resolution pyramid's shrink factors and smoothing (in voxels), and the metric's sampling.
template <typename TMethod>
void SetPyramidAndSampling(TMethod* method, const RegistrationRequest& request)
{
  const auto levels = static_cast<unsigned>(request.levels.size());
  typename TMethod::ShrinkFactorsArrayType shrink(levels);
  typename TMethod::SmoothingSigmasArrayType sigmas(levels);
  for (unsigned l = 0; l < levels; ++l)
  {
    shrink[l] = static_cast<itk::SizeValueType>(std::max(1, request.levels[l].shrink));
    sigmas[l] = std::max(0.0, request.levels[l].sigmaVoxels);
  }
  method->SetNumberOfLevels(levels);
  method->SetShrinkFactorsPerLevel(shrink);
  method->SetSmoothingSigmasPerLevel(sigmas);
  method->SmoothingSigmasAreSpecifiedInPhysicalUnitsOff();
  if (request.samplingFraction < 1.0)
  {
    method->SetMetricSamplingStrategy(TMethod::MetricSamplingStrategyEnum::RANDOM);
    method->SetMetricSamplingPercentage(std::max(1e-3, request.samplingFraction));
    method->MetricSamplingReinitializeSeed(static_cast<int>(request.randomSeed));
  }
}

// Calls `callback` on each `event` of `subject`; the callback must outlive those events.
void Observe(itk::Object* subject, const itk::EventObject& event, std::function<void()>* callback)
{
  auto command = itk::CStyleCommand::New();
  command->SetClientData(callback);
  command->SetCallback(
    [](itk::Object*, const itk::EventObject&, void* data) { (*static_cast<std::function<void()>*>(data))(); });
  subject->AddObserver(event, command);
}

template <typename TTransform>
RegistrationResult ResultOf(const TTransform* transform, const Optimizer* optimizer, int earlierLevelsIterations)
{
  RegistrationResult result;
  result.transform = ToAffine(transform);
  result.metric = optimizer->GetValue();
  result.iterations = earlierLevelsIterations + static_cast<int>(optimizer->GetCurrentIteration());
  result.converged =
    optimizer->GetStopCondition() != itk::StopConditionObjectToObjectOptimizerEnum::MAXIMUM_NUMBER_OF_ITERATIONS;
  result.stopReason = optimizer->GetStopConditionDescription();
  return result;
}

template <typename TTransform>
RegistrationResult RunRegistration(const ImageView& fixedView, const std::vector<unsigned char>& maskVoxels,
  const ImageView& movingView, const RegistrationRequest& request)
{
  using Method = itk::ImageRegistrationMethodv4<Image, Image, TTransform>;
  const Image::Pointer fixed = Wrap(fixedView);
  const Image::Pointer moving = Wrap(movingView);

  auto metric = MakeMetric(request);
  // All three metrics differentiate through the moving image only: no fixed-image gradient.
  metric->SetUseFixedImageGradientFilter(false);
  const MaskImage::Pointer maskImage = RestrictToMask(metric.GetPointer(), maskVoxels, fixedView);

  auto transform = TTransform::New();
  SetFromAffine(transform.GetPointer(), request.initial, request.centre);
  const Optimizer::Pointer optimizer = MakeOptimizer(transform.GetPointer(), request);

  auto method = Method::New();
  method->SetFixedImage(fixed);
  method->SetMovingImage(moving);
  method->SetMetric(metric);
  method->SetOptimizer(optimizer);
  method->SetInitialTransform(transform);
  method->InPlaceOn();
  SetPyramidAndSampling(method.GetPointer(), request);

  // Per-level iteration budgets, and the iteration count summed over the levels.
  int iterations = 0;
  std::function<void()> levelStart = [&]() {
    const unsigned level = method->GetCurrentLevel();
    if (level > 0)
    {
      iterations += static_cast<int>(optimizer->GetCurrentIteration());
    }
    optimizer->SetNumberOfIterations(static_cast<itk::SizeValueType>(std::max(1, request.levels[level].iterations)));
    // Finer levels start from where the coarser one ended: a shorter first step.
    optimizer->SetLearningRate(request.maxStepMm * request.levels[level].shrink / request.levels.front().shrink);
  };
  Observe(method.GetPointer(), itk::MultiResolutionIterationEvent(), &levelStart);
  std::function<void()> iterationDone = [&]() {
    if (request.onIteration)
    {
      request.onIteration(static_cast<int>(method->GetCurrentLevel()),
        static_cast<int>(optimizer->GetCurrentIteration()), optimizer->GetValue());
    }
  };
  Observe(optimizer.GetPointer(), itk::IterationEvent(), &iterationDone);

  try
  {
    method->Update();
  }
  catch (const itk::ExceptionObject& e)
  {
    throw std::runtime_error(e.GetDescription());
  }
  return ResultOf(transform.GetPointer(), optimizer.GetPointer(), iterations);
}

itk::AffineTransform<double, 3>::Pointer MakeAffine(const Affine3x4& m)
{
  auto t = itk::AffineTransform<double, 3>::New();
  SetFromAffine(t.GetPointer(), m, { 0.0, 0.0, 0.0 });
  return t;
}

std::vector<float> CopyVoxels(const Image* image)
{
  const auto* first = image->GetBufferPointer();
  return std::vector<float>(first, first + image->GetPixelContainer()->Size());
}
} // namespace

RegistrationResult Register(const ImageView& fixed, const std::vector<unsigned char>& fixedMask,
  const ImageView& moving, const RegistrationRequest& request)
{
  if (request.levels.empty())
  {
    throw std::runtime_error("registration needs at least one pyramid level");
  }
  if (request.transform == TransformKind::Affine)
  {
    return RunRegistration<itk::AffineTransform<double, 3>>(fixed, fixedMask, moving, request);
  }
  return RunRegistration<itk::VersorRigid3DTransform<double>>(fixed, fixedMask, moving, request);
}

OwnedImage SmoothAndResample(const ImageView& view, double spacingMm)
{
  const Image::Pointer image = Wrap(view);
  auto smooth = itk::SmoothingRecursiveGaussianImageFilter<Image, Image>::New();
  smooth->SetInput(image);
  smooth->SetSigma(0.5 * spacingMm);

  auto resample = itk::ResampleImageFilter<Image, Image>::New();
  resample->SetInput(smooth->GetOutput());
  Image::SizeType size;
  Image::SpacingType spacing;
  for (unsigned a = 0; a < 3; ++a)
  {
    const double extent = (view.dims[a] - 1) * view.spacing[a];
    size[a] = static_cast<itk::SizeValueType>(std::floor(extent / spacingMm)) + 1;
    spacing[a] = spacingMm;
  }
  resample->SetSize(size);
  resample->SetOutputSpacing(spacing);
  resample->SetOutputOrigin(image->GetOrigin());
  resample->SetOutputDirection(image->GetDirection());
  resample->SetInterpolator(itk::LinearInterpolateImageFunction<Image, double>::New());
  resample->SetDefaultPixelValue(0.0f);
  try
  {
    resample->Update();
  }
  catch (const itk::ExceptionObject& e)
  {
    throw std::runtime_error(e.GetDescription());
  }
  OwnedImage out;
  out.voxels = CopyVoxels(resample->GetOutput());
  out.view = ViewOf(resample->GetOutput());
  out.view.voxels = out.voxels.data();
  return out;
}

std::vector<float> ResampleWindowedSinc(
  const ImageView& source, const ImageView& targetGrid, const Affine3x4& targetToSource, float outside)
{
  using Sinc = itk::WindowedSincInterpolateImageFunction<Image, 3, itk::Function::LanczosWindowFunction<3>>;
  const Image::Pointer image = Wrap(source);
  auto target = Image::New();
  SetGeometry(target.GetPointer(), targetGrid);

  auto resample = itk::ResampleImageFilter<Image, Image>::New();
  resample->SetInput(image);
  resample->SetOutputParametersFromImage(target);
  resample->SetTransform(MakeAffine(targetToSource));
  resample->SetInterpolator(Sinc::New());
  resample->SetDefaultPixelValue(outside);
  try
  {
    resample->Update();
  }
  catch (const itk::ExceptionObject& e)
  {
    throw std::runtime_error(e.GetDescription());
  }
  return CopyVoxels(resample->GetOutput());
}

} // namespace neuroglow::itkbridge
