#include "ImageGlowLighting.h"

#include "InputError.h"
#include "VolumeImageData.h"

#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>

#include <algorithm>

namespace neuroglow
{

ImageGlowLighting::ImageGlowLighting()
  : Worker(GlowLightingWorker::Start())
{
}

ImageGlowLighting::~ImageGlowLighting()
{
  this->Worker->Stop();
}

void ImageGlowLighting::Update(
  vtkImageData* t1, vtkDataArray* scalars, vtkImageData* activity, const Eigen::Matrix4d& fmriToT1)
{
  if (t1 && scalars)
  {
    // The same voxels on the same grid are the same anatomy, whatever image holds them (a
    // pipeline shallow-copies its images, which gives them a new modification time).
    const Geometry grid = GeometryOf(t1);
    if (scalars != this->T1Seen || scalars->GetMTime() != this->T1Time || !grid.SameGrid(this->T1Grid, 0.0))
    {
      this->T1Time = scalars->GetMTime();
      this->T1Seen = scalars;
      this->T1Grid = grid;
      this->Worker->SetAnatomy(std::make_shared<const Volume>(FromImageData(t1, scalars)));
    }
  }
  const vtkMTimeType activityTime =
    activity ? std::max(activity->GetMTime(), activity->GetPointData()->GetMTime()) : vtkMTimeType(0);
  if (activityTime == this->ActivityTime && fmriToT1 == this->Matrix)
  {
    return;
  }
  // Taken as seen once, good or bad: a bad map is reported once, not on every frame.
  this->ActivityTime = activityTime;
  this->Matrix = fmriToT1;
  // An empty image is no map yet (a pipeline before its first map): no glow, no error.
  const bool present = activity && activity->GetNumberOfPoints() > 0 && activity->GetPointData()->GetScalars();
  if (!present)
  {
    this->Worker->SetActivity(nullptr, fmriToT1, -1);
    return;
  }
  const int components = activity->GetPointData()->GetScalars()->GetNumberOfComponents();
  if (components != 1)
  {
    this->Worker->SetActivity(nullptr, fmriToT1, -1);
    throw InputError(
      "the activity map must have one component (it has " + std::to_string(components) + "); no glow shown");
  }
  this->Worker->SetActivity(std::make_shared<const Volume>(FromImageData(activity)), fmriToT1, ++this->Maps);
}

} // namespace neuroglow
