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

#include <memory>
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

/// The mapper's switches a picture is drawn with (RenderGlowViews: `neuroglow render`'s defaults).
struct GlowPictureLook
{
  bool ambientOcclusion = true;       // LAO's AL (the T1 lit by its own occlusion)
  bool ambientEmission = true;        // LAO's AE (the T1 lit by the glow)
  bool visibilityEnhancement = false; // the glow seen through the tissue in front of it
};

/// Many maps in one T1, one lighting of the T1 for all (a user study's stimuli): the T1's
/// AL is computed once, with the first picture; each map then costs its cE and AE and the
/// frames. The request's `glow` is ignored: each Render names its own.
class GlowPictureSeries
{
public:
  /// Throws InputError when there is no display.
  GlowPictureSeries(const GlowPictureRequest& request, const GlowPictureLook& look = {});
  ~GlowPictureSeries();
  GlowPictureSeries(const GlowPictureSeries&) = delete;
  GlowPictureSeries& operator=(const GlowPictureSeries&) = delete;

  /// One RGB picture per angle of `glow` (levels on the fMRI grid; null: the T1 alone, only
  /// before any map). Throws InputError when the renderer fails.
  std::vector<MosaicImage> Render(
    const Volume* glow, const Eigen::Matrix4d& fmriToT1, const std::vector<GlowViewAngle>& angles);

private:
  struct Scene;
  std::unique_ptr<Scene> S;
};

} // namespace neuroglow
