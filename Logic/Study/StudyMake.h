#pragma once
// `neuroglow study make`: a user study's stimuli from a T1, drawn by the product's own
// renderers. Per pair, both patterns (StudyPatterns.h) as NIfTI maps under DIR/patterns/, and
// per condition one image of each: "slices", the session's slice mosaic (30 axial slices in
// 6 columns by 5 rows, the pattern in red: a map of one level is the mosaic's red end), and
// "dvr", the report's glow picture from the side of the pair's hemisphere ("side": the
// patient's left or right, drawn per pair, its clusters placed where that view or the top one
// shows them) and from above ("top") side by side, one lighting of the T1 for every pattern.
// Variants of "dvr" switch one of the glow's parts: "dvr-lao-off" (no AL, no AE),
// "dvr-ae-off" (AL only), "dvr-ve-on" (with visibility enhancement). The manifest (study.json, stimuli.tsv) says each
// pair's truth.

#include "StudyManifest.h"
#include "StudyPatterns.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace neuroglow
{

struct StudyMakeOptions
{
  std::string t1, out;
  std::vector<std::string> conditions{ "slices", "dvr" };
  PatternSettings patterns;
  int screenWidth = 1920, screenHeight = 1080; // the screen the study is shown on, pixels
  double presentationS = 10.0;
  int viewPixels = 0; // each DVR view's edge (0: a quarter of the screen's width, at most half its height)
  std::array<int, 3> matrix{ 64, 64, 36 };
  std::array<double, 3> voxelMm{ 3.75, 3.75, 3.75 };
  double depthMm = 12.0;                     // cluster centres within this of the brain's outside, toward a view
  std::string brain = "auto", brainTemplate; // as `render --brain`
  std::string t1TransferFunction, emissionTransferFunction; // presets
};

/// The conditions `make` knows, with what each shows.
std::vector<StudyCondition> KnownStudyConditions();

/// Checks the options (InputError naming the first bad one) before any work.
void CheckStudyMakeOptions(const StudyMakeOptions& options);

/// Makes the study in options.out (created; an existing study.json there is refused).
/// `say` gets one line per step. Throws InputError on bad input or no X display for "dvr".
StudyManifest MakeStudy(const StudyMakeOptions& options, const std::function<void(const std::string&)>& say = {});

} // namespace neuroglow
