#include "StudyMake.h"

#include "AnatomyReader.h"
#include "BrainExtraction.h"
#include "GlowPicture.h"
#include "InputError.h"
#include "NiftiIO.h"
#include "SliceMosaic.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace neuroglow
{
namespace fs = std::filesystem;

namespace
{
constexpr int MosaicSlices = 30, MosaicColumns = 6; // the paper's 6 x 5

GlowPictureLook LookOf(const std::string& condition)
{
  GlowPictureLook look;
  look.ambientOcclusion = condition != "dvr-lao-off";
  look.ambientEmission = condition != "dvr-lao-off" && condition != "dvr-ae-off";
  look.visibilityEnhancement = condition == "dvr-ve-on";
  return look;
}

// Two pictures side by side on black (the side view left, the top view right).
MosaicImage SideBySide(const MosaicImage& left, const MosaicImage& right)
{
  MosaicImage image;
  image.width = left.width + right.width;
  image.height = std::max(left.height, right.height);
  image.rgb.assign(3 * static_cast<std::size_t>(image.width) * image.height, 0);
  for (int y = 0; y < image.height; ++y)
  {
    if (y < left.height)
    {
      std::copy_n(&left.rgb[3 * static_cast<std::size_t>(y) * left.width], 3 * left.width,
        &image.rgb[3 * static_cast<std::size_t>(y) * image.width]);
    }
    if (y < right.height)
    {
      std::copy_n(&right.rgb[3 * static_cast<std::size_t>(y) * right.width], 3 * right.width,
        &image.rgb[3 * (static_cast<std::size_t>(y) * image.width + left.width)]);
    }
  }
  return image;
}

std::string Name(const std::string& condition, const std::string& id, int pattern)
{
  return "images/" + condition + "/" + id + "_" + std::to_string(pattern + 1) + ".png";
}

struct Inputs
{
  std::shared_ptr<const Volume> t1;    // the whole head (the mosaic's grey)
  std::shared_ptr<const Volume> brain; // what is lit and drawn in 3D, and holds the grey matter
  std::string brainNote;
};

Inputs ReadInputs(const StudyMakeOptions& o, const std::function<void(const std::string&)>& say)
{
  Inputs in;
  in.t1 = std::make_shared<const Volume>(ReadAnatomy(o.t1));
  const T1ForDisplay shown = ChooseT1ForDisplay(in.t1, ParseBrainChoice(o.brain), o.brainTemplate);
  in.brain = shown.t1;
  in.brainNote =
    shown.brain ? "extracted (registration to Colin27)" : (o.brain == "off" ? "off: the whole T1" : shown.note);
  say("T1 " + o.t1 + "; brain " + in.brainNote);
  return in;
}

// Grey matter a view from outside shows, per side view: in the left hemisphere (RAS -x of the
// grid's middle, the brain's centroid), seen from the patient's left or from above; likewise
// on the right. The side view then always faces the pair's hemisphere.
std::vector<std::vector<char>> ShownGreyMatter(const Volume& brain, const Geometry& grid, double depthMm)
{
  const std::vector<char> grey = GreyMatterOnGrid(brain, grid);
  const std::vector<char> top = VisibleFromOutside(brain, grid, Eigen::Vector3d::UnitZ(), depthMm);
  std::vector<std::vector<char>> shown;
  for (const double side : { -1.0, 1.0 })
  {
    const std::vector<char> seen = VisibleFromOutside(brain, grid, side * Eigen::Vector3d::UnitX(), depthMm);
    std::vector<char> mask(grey.size(), 0);
    for (std::size_t v = 0; v < grey.size(); ++v)
    {
      const double i = static_cast<double>(v % static_cast<std::size_t>(grid.dims[0]));
      const bool thisSide = side < 0 ? i < 0.5 * (grid.dims[0] - 1) : i > 0.5 * (grid.dims[0] - 1);
      mask[v] = grey[v] && thisSide && (seen[v] || top[v]);
    }
    shown.push_back(mask);
  }
  return shown;
}

void WritePatterns(const std::string& out, const std::vector<PatternPair>& pairs)
{
  fs::create_directories(fs::path(out) / "patterns");
  for (const PatternPair& p : pairs)
  {
    WriteNifti((fs::path(out) / "patterns" / (p.pair.id + "_1.nii.gz")).string(), p.first);
    WriteNifti((fs::path(out) / "patterns" / (p.pair.id + "_2.nii.gz")).string(), p.second);
  }
}

void DrawSlices(
  const StudyMakeOptions& o, const Inputs& in, const std::string& condition, std::vector<PatternPair>& pairs)
{
  const SliceMosaic mosaic(*in.t1, MosaicSlices, MosaicColumns);
  fs::create_directories(fs::path(o.out) / "images" / condition);
  for (PatternPair& p : pairs)
  {
    const Volume* maps[2] = { &p.first, &p.second };
    for (int n = 0; n < 2; ++n)
    {
      WritePng((fs::path(o.out) / Name(condition, p.pair.id, n)).string(),
        mosaic.Compose(maps[n], Eigen::Matrix4d::Identity()));
    }
    p.pair.images.emplace_back(Name(condition, p.pair.id, 0), Name(condition, p.pair.id, 1));
  }
}

int ViewPixels(const StudyMakeOptions& o)
{
  return o.viewPixels > 0 ? o.viewPixels : std::min(o.screenWidth / 4, o.screenHeight / 2);
}

void DrawGlow(
  const StudyMakeOptions& o, const Inputs& in, const std::string& condition, std::vector<PatternPair>& pairs)
{
  GlowPictureRequest request;
  request.t1 = in.brain.get();
  request.t1TransferFunction = o.t1TransferFunction;
  request.emissionTransferFunction = o.emissionTransferFunction;
  request.width = request.height = ViewPixels(o);
  GlowPictureSeries series(request, LookOf(condition));
  // The report's two views: from the side (superior up) and from above (anterior up). The
  // side, the patient's left or right, is the pair's (both its patterns lie where it shows them).
  const std::vector<GlowViewAngle> views[2] = { { { "side", -90.0, 0.0, 90.0 }, { "top", 0.0, 0.0, 0.0 } },
    { { "side", 90.0, 0.0, -90.0 }, { "top", 0.0, 0.0, 0.0 } } };
  fs::create_directories(fs::path(o.out) / "images" / condition);
  for (PatternPair& p : pairs)
  {
    const std::vector<GlowViewAngle>& angles = views[p.view]; // ShownGreyMatter's order
    const Volume* maps[2] = { &p.first, &p.second };
    for (int n = 0; n < 2; ++n)
    {
      const std::vector<MosaicImage> views = series.Render(maps[n], Eigen::Matrix4d::Identity(), angles);
      WritePng((fs::path(o.out) / Name(condition, p.pair.id, n)).string(), SideBySide(views[0], views[1]));
    }
    p.pair.images.emplace_back(Name(condition, p.pair.id, 0), Name(condition, p.pair.id, 1));
  }
}

std::string Num(double v)
{
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string Triple(const std::array<double, 3>& v)
{
  std::ostringstream out;
  out << v[0] << " x " << v[1] << " x " << v[2];
  return out.str();
}

void Describe(StudyManifest& m, const StudyMakeOptions& o, const Inputs& in, const Geometry& grid)
{
  std::ostringstream sets, origin;
  for (const StudySet& s : o.patterns.sets)
  {
    sets << (sets.tellp() > 0 ? "; " : "") << s.name << ": " << Triple(s.shiftVoxels);
  }
  origin << grid.origin[0] << ", " << grid.origin[1] << ", " << grid.origin[2];
  const PatternSettings& p = o.patterns;
  m.made = { { "t1", fs::absolute(o.t1).string() }, { "brain", in.brainNote },
    { "fmri_grid",
      std::to_string(grid.dims[0]) + " x " + std::to_string(grid.dims[1]) + " x " + std::to_string(grid.dims[2]) +
        " voxels of " + Triple(grid.spacing) + " mm, axial, voxel (0,0,0) at RAS " + origin.str() +
        " mm (patterns/*.nii.gz hold the grid)" },
    { "fmri_to_t1", "identity (the fMRI world is the T1's)" },
    { "sets",
      "displacement of a different pair's second pattern, fMRI voxels (x, y, z), each axis's sign random: " +
        sets.str() },
    { "cluster",
      "one ellipsoid per pattern, mean radius " + Num(p.radiusVoxels) +
        " voxels (each axis 0.75..1.25 of it), value 1 inside, centred in grey matter a DVR view shows: within " +
        Num(o.depthMm) +
        " mm of the brain's outside toward the pair's side view or above (both centres of a pair, before the noise)" },
    { "noise",
      "per pattern: centre moved by up to " + Num(p.jitterVoxels) +
        " voxels along each axis; radii scaled by up to +-" + Num(p.shapeNoise) +
        " and the surface rippled by three random smooth waves of total amplitude up to " + Num(p.shapeNoise) },
    { "centre_voxels", "per pair, the centroid of each pattern's map, fMRI voxel index (i, j, k)" },
    { "slices",
      "SliceMosaic: " + std::to_string(MosaicSlices) + " axial slices, " + std::to_string(MosaicColumns) +
        " columns x " + std::to_string(MosaicSlices / MosaicColumns) + " rows, the pattern in red" },
    { "dvr",
      "GlowPicture: from the pair's side (side_view: the patient's left or right, superior up) and from "
      "above (top, anterior up), " +
        std::to_string(ViewPixels(o)) + " pixels square each, side by side" },
    { "images",
      "made for a " + std::to_string(o.screenWidth) + " x " + std::to_string(o.screenHeight) +
        " screen; the window scales each pair's two images to fit side by side" } };
}
} // namespace

std::vector<StudyCondition> KnownStudyConditions()
{
  return { { "slices", "6x5 slice mosaic: 30 axial slices, the pattern in red" },
    { "dvr", "glow DVR, side and top views (LAO: AL and AE on)" },
    { "dvr-lao-off", "glow DVR, side and top views, LAO off (no AL, no AE)" },
    { "dvr-ae-off", "glow DVR, side and top views, AE off (AL only)" },
    { "dvr-ve-on", "glow DVR, side and top views, with visibility enhancement" } };
}

void CheckStudyMakeOptions(const StudyMakeOptions& o)
{
  const std::vector<StudyCondition> known = KnownStudyConditions();
  std::string names;
  for (const StudyCondition& c : known)
  {
    names += (names.empty() ? "" : ", ") + c.name;
  }
  if (o.conditions.empty())
  {
    throw InputError("study make: --conditions lists none (known: " + names + ")");
  }
  for (std::size_t n = 0; n < o.conditions.size(); ++n)
  {
    const std::string& c = o.conditions[n];
    if (std::none_of(known.begin(), known.end(), [&](const StudyCondition& k) { return k.name == c; }))
    {
      throw InputError("study make: unknown condition '" + c + "' (known: " + names + ")");
    }
    if (std::count(o.conditions.begin(), o.conditions.end(), c) > 1)
    {
      throw InputError("study make: condition '" + c + "' is listed twice");
    }
  }
  if (o.patterns.pairs <= 0 || o.patterns.pairs % 2 != 0 || o.patterns.pairs > 999)
  {
    throw InputError(
      "study make: --pairs must be an even number from 2 to 998 (got " + std::to_string(o.patterns.pairs) + ")");
  }
  const PatternSettings& p = o.patterns;
  if (!(p.radiusVoxels >= 0.5 && p.radiusVoxels <= 10.0) || !(p.jitterVoxels >= 0.0 && p.jitterVoxels <= 2.0) ||
    !(p.shapeNoise >= 0.0 && p.shapeNoise <= 0.5) || !(o.depthMm > 0.0 && o.depthMm <= 100.0) ||
    !(o.presentationS > 0.0))
  {
    throw InputError("study make: --radius must be 0.5..10 voxels, --jitter 0..2 voxels, --shape-noise 0..0.5, "
                     "--depth-mm above 0 (at most 100) and --presentation-s above 0");
  }
  if (o.screenWidth < 64 || o.screenHeight < 64 || o.viewPixels < 0 || o.viewPixels > 4096)
  {
    throw InputError("study make: the screen must be at least 64 x 64 pixels and --view-size 0..4096");
  }
  if (fs::exists(fs::path(o.out) / "study.json"))
  {
    throw InputError("study make: " + (fs::path(o.out) / "study.json").string() +
      " exists (a study is made once: choose another --out)");
  }
}

StudyManifest MakeStudy(const StudyMakeOptions& o, const std::function<void(const std::string&)>& sayIt)
{
  const auto say = [&](const std::string& line) {
    if (sayIt)
    {
      sayIt(line);
    }
  };
  CheckStudyMakeOptions(o);
  const bool glow =
    std::any_of(o.conditions.begin(), o.conditions.end(), [](const std::string& c) { return c != "slices"; });
  if (glow)
  {
    RequireDisplayForOpenGL(); // before the work, not after it
  }
  const Inputs in = ReadInputs(o, say);
  const Geometry grid = StudyFmriGrid(*in.brain, o.matrix, o.voxelMm);
  std::vector<PatternPair> pairs = MakePatternPairs(grid, ShownGreyMatter(*in.brain, grid, o.depthMm), o.patterns);
  fs::create_directories(o.out);
  WritePatterns(o.out, pairs);
  say(std::to_string(pairs.size()) + " pairs of patterns in patterns/");
  StudyManifest m;
  m.screenWidth = o.screenWidth;
  m.screenHeight = o.screenHeight;
  m.presentationS = o.presentationS;
  m.seed = static_cast<unsigned>(o.patterns.seed);
  for (const std::string& c : o.conditions)
  {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<StudyCondition> known = KnownStudyConditions();
    m.conditions.push_back(
      *std::find_if(known.begin(), known.end(), [&](const StudyCondition& k) { return k.name == c; }));
    c == "slices" ? DrawSlices(o, in, c, pairs) : DrawGlow(o, in, c, pairs);
    char line[128];
    std::snprintf(line, sizeof line, "%s: %zu images in %.1f s", c.c_str(), 2 * pairs.size(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    say(line);
  }
  for (const PatternPair& p : pairs)
  {
    m.pairs.push_back(p.pair);
    m.pairs.back().sideView = p.view == 0 ? "left" : "right";
  }
  Describe(m, o, in, grid);
  WriteStudyManifest(o.out, m);
  say("wrote " + (fs::path(o.out) / "study.json").string() + " and stimuli.tsv");
  return m;
}

} // namespace neuroglow
