#pragma once
// A made user study (neuroglow study make): the stimulus pairs, their truth, and which image
// each condition shows for each pair. Written as DIR/study.json (the manifest the study
// window and `study score` read) and DIR/stimuli.tsv (the same truth, one row per pair, for a
// reader with a spreadsheet). Paths in the manifest are relative to DIR.
//
// The paper's study (section 6) has two conditions, "slices" (the 6x5 mosaic) and "dvr"
// (the glow's side and top views); `make --conditions` can list others (LAO on/off, ...).
// Every participant sees every pair once per condition, in an order of their own.

#include <string>
#include <vector>
#include <utility>

namespace neuroglow
{

/// "same" pairs differ by the noise alone; "different" ones also by their set's displacement.
enum class PairTruth
{
  Same,
  Different
};

struct StudyCondition
{
  std::string name;        // "slices", "dvr", "lao-off", ... (unique, [a-z0-9-]+)
  std::string description; // what it shows, for the report ("6x5 slice mosaic, 30 axial slices")
};

struct StudyPair
{
  std::string id;  // "p001" ...
  std::string set; // "A" or "B"
  PairTruth truth = PairTruth::Same;
  /// Displacement of the second pattern from the first, fMRI voxels (x, y, z), 0 for "same".
  double shiftVoxels[3] = { 0.0, 0.0, 0.0 };
  /// Per condition (in StudyManifest::conditions' order): the first and the second image.
  std::vector<std::pair<std::string, std::string>> images;
  /// Centroid of the first and the second pattern, fMRI voxel index (i, j, k): their
  /// difference is the shift plus the noise of position and shape (written by `study make`).
  double centreVoxels[2][3] = { { 0.0, 0.0, 0.0 }, { 0.0, 0.0, 0.0 } };
  /// The DVR side view of both patterns: "left" or "right" (the patient's), written by `study make`.
  std::string sideView;
};

struct StudyManifest
{
  int version = 1;
  int screenWidth = 1920, screenHeight = 1080; // pixels the stimuli were rendered for
  double presentationS = 10.0;                 // how long a pair is shown
  unsigned seed = 1;
  std::vector<StudyCondition> conditions;
  std::vector<StudyPair> pairs;
  /// How the stimuli were made (T1, fMRI grid, sets' displacements, noise), as key and text:
  /// written under "made" in study.json for the reader; nothing reads them back to work.
  std::vector<std::pair<std::string, std::string>> made;

  /// Index of a condition by name, or -1.
  int ConditionIndex(const std::string& name) const;
};

/// Reads DIR/study.json. Throws InputError (one line naming the file and what is wrong) when
/// it is missing, not JSON, or names an image that does not exist.
StudyManifest ReadStudyManifest(const std::string& studyFolder);
/// The same without looking for the images (scoring needs only the truth: a results folder
/// copied without its stimuli still scores).
StudyManifest ReadStudyManifestTruth(const std::string& studyFolder);
/// Writes DIR/study.json and DIR/stimuli.tsv (atomically: a temporary file renamed).
void WriteStudyManifest(const std::string& studyFolder, const StudyManifest& manifest);

const char* PairTruthName(PairTruth truth); // "same", "different"

/// One participant's presentation order: every condition a part, in `conditionOrder`, each
/// part every pair once, shuffled by a generator seeded from the manifest's seed and the
/// participant's id (so a rerun for the same participant shows the same order).
struct StudyTrial
{
  int part = 0;      // 0, 1, ...
  int condition = 0; // index into StudyManifest::conditions
  int pair = 0;      // index into StudyManifest::pairs
};
std::vector<StudyTrial> PresentationOrder(
  const StudyManifest& manifest, const std::string& participant, const std::vector<int>& conditionOrder);

} // namespace neuroglow
