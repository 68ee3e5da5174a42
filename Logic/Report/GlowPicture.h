#pragma once
// The final map glowing in the T1, drawn offscreen by the product's own renderer (the glow
// mapper lit by a GlowLightingWorker, with `neuroglow render`'s defaults: LAO on, AE on,
// Phong shading of the T1, a fixed ray step of the T1's smallest spacing), from several
// camera angles. LAO is view-independent, so the lighting is computed once for all views.
// Needs an OpenGL context: an X display (Xvfb and Mesa's llvmpipe here); without one it says
// so instead of letting VTK abort the process.

#include "SliceMosaic.h"
#include "Volume.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace neuroglow
{

struct GlowViewAngle
{
  std::string name;
  double azimuthDeg = 0.0, elevationDeg = 0.0; // from looking down from superior with anterior up
  double rollDeg = 0.0;                        // then about the line of sight (superior up from the side: 90)
};

struct GlowPictureRequest
{
  const Volume* t1 = nullptr;
  const Volume* glow = nullptr; // glow levels on the fMRI grid (GradedGlow), or null: the T1 alone
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  std::string t1TransferFunction, emissionTransferFunction; // ParaView presets
  int width = 480, height = 400;                            // pixels
};

/// Throws InputError when there is no X display to open an OpenGL context on.
void RequireDisplayForOpenGL();

/// One RGB picture per angle. Throws InputError when there is no display or the renderer fails.
std::vector<MosaicImage> RenderGlowViews(const GlowPictureRequest& request, const std::vector<GlowViewAngle>& angles);

} // namespace neuroglow
