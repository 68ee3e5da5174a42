#pragma once
// The glow's lighting for VTK images, as a ParaView pipeline or a script gives them (a T1 and
// an activity map on its own grid), when no live session lights them: the same
// GlowLightingWorker the session uses, on its own thread, fed with copies of the images when
// their modification times move. The view asks for the newest lighting at each render and
// says what it draws with through the lighting's feedback (vtkNeuroGlowVolumeMapper).

#include "GlowLightingWorker.h"

#include <vtkType.h>

#include <Eigen/Core>

#include <memory>

class vtkDataArray;
class vtkImageData;

namespace neuroglow
{

class ImageGlowLighting
{
public:
  ImageGlowLighting();
  ~ImageGlowLighting();
  ImageGlowLighting(const ImageGlowLighting&) = delete;
  ImageGlowLighting& operator=(const ImageGlowLighting&) = delete;

  /// Hands the worker what changed: the T1 (`scalars`: the array drawn), the activity map
  /// (null or empty: none) and its fMRI world -> T1 world matrix (RAS mm). Throws InputError
  /// on an unusable image (not one scalar component).
  void Update(vtkImageData* t1, vtkDataArray* scalars, vtkImageData* activity, const Eigen::Matrix4d& fmriToT1);
  /// The newest lighting (never null).
  std::shared_ptr<const GlowLight> Current() const { return this->Worker->Current(); }
  bool Idle() const { return this->Worker->Idle(); }
  bool WaitUntilIdle(double seconds) const { return this->Worker->WaitUntilIdle(seconds); }

private:
  std::shared_ptr<GlowLightingWorker> Worker;
  vtkMTimeType T1Time = 0, ActivityTime = 0;
  const void* T1Seen = nullptr; // the array last converted, and its grid
  Geometry T1Grid;
  Eigen::Matrix4d Matrix = Eigen::Matrix4d::Identity();
  long Maps = 0; // ids of the maps handed over
};

} // namespace neuroglow
