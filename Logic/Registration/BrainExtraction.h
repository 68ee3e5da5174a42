#pragma once
// Automatic brain extraction of a T1 for display: the scalp and skull in front of the brain
// would otherwise hide the glow inside it. The T1 is registered to a template head (MNI
// Colin27, `ch2.nii.gz`) by an affine Mattes-MI registration (ITK v4, two pyramid levels on a
// coarse working grid, so it takes seconds); the template's brain mask (`ch2bet.nii.gz` > 0)
// is carried back to the T1 grid as a probability (the mask Gaussian-blurred, so it falls
// from 0.95 to 0.05 across a band of `edgeBandMm` either side of the template's edge); then
// the mask is refined on the T1's own intensities: in that band a voxel is brain when its
// intensity lies in the tissue range of the sure brain (not dark CSF or bone, not bright
// fat), and the largest connected piece is kept with its holes filled.
// World coordinates RAS mm; the template is found in a folder holding both files (Debian's
// mricron-data installs them in /usr/share/mricron/templates).

#include "MaskMorphology.h"
#include "Volume.h"

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace neuroglow
{

/// The template head and its brain mask (1 inside, 0 outside) on the head's grid.
struct BrainTemplate
{
  Volume head;
  Volume brain;
};

/// The folder `--brain-template` defaults to: $NEUROGLOW_BRAIN_TEMPLATE when set, else
/// Debian's mricron-data folder, /usr/share/mricron/templates.
std::string DefaultBrainTemplateFolder();

/// Reads FOLDER/ch2.nii.gz and FOLDER/ch2bet.nii.gz; one InputError line when either is
/// missing or unreadable, or when they are not on one grid.
BrainTemplate ReadBrainTemplate(const std::string& folder);

struct BrainExtractionSettings
{
  double workingMm = 4.0;        // both heads resampled to this isotropic spacing to register
  int iterations = 100;          // per pyramid level (8 mm, 4 mm for the default), at most
  double samplingFraction = 0.5; // of the template head's working voxels, random (seeded)
  int histogramBins = 32;        // Mattes MI
  double maxStepMm = 4.0;        // the optimizer's first step at the coarsest level
  double minStepMm = 0.05;       // converged below this
  double edgeBandMm = 3.0;       // half width of the band around the carried edge refined on the T1
  double darkFraction = 0.65;    // of the sure brain's median: darker in the band is CSF or bone
  double brightFraction = 1.15;  // of the sure brain's 99th percentile: brighter in the band is fat
  unsigned seed = 1;
};

struct BrainExtractionResult
{
  VoxelMask mask;                                             // on the T1 grid
  std::size_t voxels = 0;                                     // inside
  Eigen::Matrix4d t1ToTemplate = Eigen::Matrix4d::Identity(); // T1 world -> template world (RAS mm)
  double metric = 0.0;                                        // final Mattes MI (negated: lower is better)
  int iterations = 0;
  bool converged = false;
  double darkThreshold = 0.0, brightThreshold = 0.0; // the band's tissue range (T1 intensity)
  double ms = 0.0;                                   // wall time
};

/// `progress` gets a fraction 0..1. Throws InputError for a T1 registration cannot use (not
/// scalar, non-finite, constant) or one with no overlap with the template.
BrainExtractionResult ExtractBrain(const Volume& t1, const BrainTemplate& brainTemplate,
  const BrainExtractionSettings& settings = {}, const std::function<void(double)>& progress = {});

/// The template's brain mask carried to `grid` through gridToTemplate (world mm -> world
/// mm): trilinear in the mask, inside at 0.5 and over (no refinement). The tests' truth for
/// a moved template, and the refinement's starting point.
VoxelMask CarriedBrainMask(
  const BrainTemplate& brainTemplate, const Geometry& grid, const Eigen::Matrix4d& gridToTemplate);

/// The T1 with every voxel outside `mask` set to 0 (the renderer's transfer functions make 0
/// transparent, and LAO then sees no tissue there).
Volume BrainOnly(const Volume& t1, const VoxelMask& mask);

/// The mask as a volume of 0 and 1 on `grid` (to write as NIfTI).
Volume MaskVolume(const Geometry& grid, const VoxelMask& mask);

/// What the operator asks for: the brain alone (auto, the default) or the whole T1 (off).
enum class BrainChoice
{
  Auto,
  Off
};
/// "auto" or "off"; InputError otherwise. And back.
BrainChoice ParseBrainChoice(const std::string& name);
std::string BrainChoiceName(BrainChoice choice);

/// The T1 as it is shown and lit: with Auto the brain only, else (Off, or when extraction
/// cannot be done: no template, a T1 that does not register) the whole T1, `note` saying
/// why in one line. A session or a render never fails for want of a brain mask.
struct T1ForDisplay
{
  std::shared_ptr<const Volume> t1;
  std::optional<BrainExtractionResult> brain; // set when the brain was extracted
  std::string note;                           // why the whole T1 is shown with Auto ("" otherwise)
};
T1ForDisplay ChooseT1ForDisplay(const std::shared_ptr<const Volume>& t1, BrainChoice choice,
  const std::string& templateFolder, const std::function<void(double)>& progress = {});

} // namespace neuroglow
