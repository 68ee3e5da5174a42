#include "SessionReport.h"

#include "AnatomyReader.h"
#include "AtlasLookup.h"
#include "BrainExtraction.h"
#include "GlowPicture.h"
#include "InputError.h"
#include "MathConstants.h"
#include "NiftiIO.h"
#include "ReportImages.h"
#include "SliceMosaic.h"
#include "TransformFiles.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace neuroglow
{
namespace
{
namespace fs = std::filesystem;

std::string Text(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(path + ": cannot be read");
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json JsonFile(const std::string& path)
{
  auto json = nlohmann::json::parse(Text(path), nullptr, false);
  if (!json.is_object())
  {
    throw InputError(path + ": not a JSON object");
  }
  return json;
}

std::string NowUtc()
{
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S UTC", &utc);
  return text;
}

// What reading the folder keeps between its parts: the paths, the T1 and the final map.
struct FolderReading
{
  std::string folder;
  ReportInputs inputs;
  std::optional<Volume> t1, value, pvalue;
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  std::optional<PassingVoxels> passing;

  std::string Path(const std::string& name) const { return (fs::path(this->folder) / name).string(); }
};

// Runs one part of the reading; a part that fails is named in `missing` and the rest goes on.
template <typename Part>
void ReadPart(SessionReport& report, const std::string& name, Part part)
{
  try
  {
    part();
  }
  catch (const std::exception& e)
  {
    report.missing.push_back(name + ": " + e.what());
  }
}

void ReadSettings(SessionReport& r, const FolderReading& f)
{
  const std::string path = f.Path("session_command.json");
  if (!fs::is_regular_file(path))
  {
    throw InputError("report: " + f.folder + " is not a session folder (no session_command.json)");
  }
  const std::string text = Text(path);
  r.settings = JsonFile(path);
  r.options = SessionOptionsFromJson(text, path);
}

void ReadIdentity(SessionReport& r)
{
  r.identity = AnatomyIdentity(r.options.t1Path);
  if (!r.identity)
  {
    r.identityNote = "T1 from NIfTI: no patient identity";
  }
}

void ReadDesignAndMotion(SessionReport& r, const FolderReading& f)
{
  ReadPart(r, "events.tsv", [&] { // the rows as the file has them (rest rows too)
    const TsvTable events = ReadTsv(f.Path("events.tsv"));
    const int type = events.Column("trial_type");
    for (std::size_t e = 0; e < events.rows.size(); ++e)
    {
      r.events.push_back({ events.Number(e, "onset", "events.tsv"), events.Number(e, "duration", "events.tsv"),
        type < 0 ? std::string() : events.rows[e][static_cast<std::size_t>(type)] });
    }
  });
  ReadPart(r, "motion.par", [&] {
    for (auto row : ReadMotionPar(f.Path("motion.par")))
    {
      for (int a = 0; a < 3; ++a)
      {
        row[static_cast<std::size_t>(a)] *= 180.0 / Pi; // radians -> degrees, as a person reads them
      }
      r.motion.push_back(row);
    }
  });
  ReadPart(r, "fd.tsv", [&] {
    const TsvTable fd = ReadTsv(f.Path("fd.tsv"));
    for (std::size_t v = 0; v < fd.rows.size(); ++v)
    {
      r.fdMm.push_back(fd.Number(v, "fd_mm", "fd.tsv"));
    }
  });
}

void ReadQuality(SessionReport& r, const FolderReading& f)
{
  ReadPart(r, "qa.json", [&] {
    r.quality = JsonFile(f.Path("qa.json"));
    r.fdThresholdMm = r.quality.value("fd_threshold_mm", 0.0);
  });
  r.censoring = r.options.censorFdMm > 0.0;
  if (r.censoring)
  {
    r.fdThresholdMm = r.options.censorFdMm;
  }
  ReadPart(r, "qa.tsv", [&] {
    const TsvTable qa = ReadTsv(f.Path("qa.tsv"));
    for (std::size_t v = 0; v < qa.rows.size(); ++v)
    {
      VolumeReport q;
      q.acquisition = static_cast<long>(qa.Number(v, "acquisition", "qa.tsv"));
      q.timeS = qa.Number(v, "time_s", "qa.tsv");
      q.fdMm = qa.Number(v, "fd_mm", "qa.tsv");
      q.dvarsPercent = qa.Number(v, "dvars_percent", "qa.tsv");
      q.spike = qa.Number(v, "spike", "qa.tsv") != 0.0;
      q.overFdThreshold = qa.Number(v, "censor_fd", "qa.tsv") != 0.0;
      r.volumes.push_back(q);
    }
  });
}

std::string SeriesText(const Geometry& g, const SessionReport& r)
{
  char text[256];
  const double trS = r.volumes.size() > 1 ? r.volumes[1].timeS - r.volumes[0].timeS : 0.0;
  std::snprintf(text, sizeof(text), "%d x %d x %d voxels of %.3g x %.3g x %.3g mm, TR %.4g s, %zu volumes processed",
    g.dims[0], g.dims[1], g.dims[2], g.spacing[0], g.spacing[1], g.spacing[2], trS, r.volumes.size());
  return text;
}

// The brain the FDR is taken over, as the session took it: the window's mask, which is
// where the map is defined (the map is exactly 0 outside it).
std::vector<char> BrainMask(SessionReport& r, const FolderReading& f)
{
  const Volume& value = *f.value;
  std::vector<char> mask(value.Data().size(), 0);
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    mask[v] = value.Data()[v] != 0.0f;
  }
  r.maskSource = "the " + std::to_string(std::count(mask.begin(), mask.end(), 1)) + " voxels the map covers";
  return mask;
}

void ReadMap(SessionReport& r, FolderReading& f)
{
  const nlohmann::json maps = JsonFile(f.Path("maps.json"));
  r.mapFile = maps.value("main", std::string("activity_whole_run.nii.gz"));
  const nlohmann::json about = maps.value(r.mapFile, nlohmann::json::object());
  r.mapStatistic = about.value("statistic", std::string());
  r.mapVolumes = about.value("volumes", 0L);
  f.value = ReadNiftiVolume(f.Path(r.mapFile));
  f.pvalue = ReadNiftiVolume(f.Path(about.value("pvalues", std::string("pvalue_whole_run.nii.gz"))));
  r.fmriSeries = SeriesText(f.value->GetGeometry(), r);
  ReadPart(r, "fmri_to_t1.txt", [&] { f.fmriToT1 = ReadMatrixFile(f.Path("fmri_to_t1.txt")); });
  const GlowThreshold threshold = ChooseGlowThreshold(r.options.showAbove, r.options.pBelow, r.options.fdrQ);
  f.passing = FindPassingVoxels(*f.value, *f.pvalue, BrainMask(r, f), threshold, r.options.analysis.method);
  r.thresholdRule = f.passing->rule;
  r.passingVoxels = f.passing->count;
  r.clusters = FindActivatedClusters(*f.value, *f.pvalue, *f.passing, f.fmriToT1);
}

void LabelClusters(SessionReport& r, const FolderReading& f)
{
  const std::string folder = f.inputs.atlasFolder.empty() ? DefaultAtlasFolder : f.inputs.atlasFolder;
  std::string whyNot;
  const auto atlas = AtlasLookup::Open(folder, whyNot);
  const auto toTemplate = atlas && f.t1 ? T1ToTemplate(f.folder, f.t1->GetGeometry(), folder, whyNot) : std::nullopt;
  if (!f.t1 && whyNot.empty())
  {
    whyNot = "the T1 could not be read";
  }
  if (!toTemplate)
  {
    r.atlasNote = "No atlas labels: " + whyNot + ".";
    return;
  }
  r.atlasNote = "Labels: AAL (" + folder + "/aal.nii.gz) at each peak, T1 world -> Colin27 " +
    (fs::exists(f.Path("t1_to_template.txt")) ? "by t1_to_template.txt." : "by the identity (the T1 is Colin27).");
  for (auto& c : r.clusters)
  {
    c.atlasLabel = atlas->LabelAt((*toTemplate * c.peakT1Mm.homogeneous()).head<3>());
  }
}

// The T1 as the session showed it: the brain alone (its brain_mask.nii.gz, or extracted now
// when the session asked for it but did not write one) or the whole T1.
Volume BrainShown(SessionReport& r, const FolderReading& f)
{
  if (fs::exists(f.Path("brain_mask.nii.gz")))
  {
    const Volume mask = ReadNiftiVolume(f.Path("brain_mask.nii.gz"));
    if (mask.GetGeometry().SameGrid(f.t1->GetGeometry(), 1e-3))
    {
      VoxelMask inside(mask.Data().size());
      std::transform(mask.Data().begin(), mask.Data().end(), inside.begin(), [](float v) { return v > 0.5f; });
      r.brainShown = "the brain (brain_mask.nii.gz)";
      return BrainOnly(*f.t1, inside);
    }
  }
  if (r.options.brain != "auto")
  {
    r.brainShown = "the whole T1 (brain extraction off)";
    return *f.t1;
  }
  const std::string folder = !r.options.brainTemplate.empty() ? r.options.brainTemplate
    : !f.inputs.atlasFolder.empty()                           ? f.inputs.atlasFolder
                                                              : DefaultBrainTemplateFolder();
  const T1ForDisplay shown = ChooseT1ForDisplay(std::make_shared<const Volume>(*f.t1), BrainChoice::Auto, folder);
  r.brainShown = shown.brain ? "the brain (extracted for the report with the template in " + folder + ")"
                             : "the whole T1 (" + shown.note + ")";
  return *shown.t1;
}

void AddPicture(SessionReport& r, const std::string& id, const std::string& title, const std::string& caption,
  const MosaicImage& image)
{
  r.pictures.push_back({ id, title, caption, EncodePng(image), image.width, image.height });
}

void DrawPictures(SessionReport& r, const FolderReading& f)
{
  const Volume shown = f.passing ? PassingStatistic(*f.value, *f.passing) : Volume();
  const Volume glow = f.passing ? GradedGlow(*f.value, *f.passing, r.options.analysis.method) : Volume();
  ReadPart(r, "slice mosaic", [&] {
    AddPicture(r, "mosaic", "The final map, axial slices",
      "Radiological convention (the patient's right on the left), inferior to superior; red to yellow: the "
      "statistic where it passes " +
        r.thresholdRule + ".",
      SliceMosaic(*f.t1).Compose(f.passing ? &shown : nullptr, f.fmriToT1));
  });
  if (!f.inputs.views)
  {
    r.missing.push_back("3D views: not asked for (--no-views)");
    return;
  }
  ReadPart(r, "3D views", [&] {
    RequireDisplayForOpenGL(); // before a brain extraction that would be for nothing
    const Volume shownT1 = BrainShown(r, f);
    GlowPictureRequest request;
    request.t1 = &shownT1;
    request.glow = f.passing ? &glow : nullptr;
    request.fmriToT1 = f.fmriToT1;
    request.t1TransferFunction = r.options.t1TransferFunction;
    request.emissionTransferFunction = r.options.emissionTransferFunction;
    request.width = f.inputs.viewWidth;
    request.height = f.inputs.viewHeight;
    const std::vector<GlowViewAngle> angles = { { "from above", 0.0, 0.0, 0.0 },
      { "from the left", -90.0, 0.0, 90.0 } };
    const auto images = RenderGlowViews(request, angles);
    for (std::size_t a = 0; a < angles.size(); ++a)
    {
      AddPicture(r, "view" + std::to_string(a + 1), "3D view " + angles[a].name,
        "The glow mapper's rendering of " + r.brainShown +
          " with the final map's glow (LAO, AE), as the session "
          "shows it.",
        images[a]);
    }
  });
}
} // namespace

SessionReport SessionReport::Read(const std::string& folder, const ReportInputs& inputs)
{
  SessionReport r;
  FolderReading f{ folder, inputs, {}, {}, {}, Eigen::Matrix4d::Identity(), {} };
  r.folder = folder;
  r.version = NEUROGLOW_VERSION;
  r.createdUtc = NowUtc();
  ReadSettings(r, f);
  ReadPart(r, "patient and series", [&] { ReadIdentity(r); });
  ReadDesignAndMotion(r, f);
  ReadQuality(r, f);
  ReadPart(r, "T1 (" + r.options.t1Path + ")", [&] { f.t1 = ReadAnatomy(r.options.t1Path); });
  ReadPart(r, "final map", [&] { ReadMap(r, f); });
  if (!r.clusters.empty())
  {
    LabelClusters(r, f);
  }
  ReadPart(r, "timings.jsonl", [&] {
    r.latencies = ReadTimings(f.Path("timings.jsonl"));
    r.hasLatencies = true;
  });
  if (f.t1)
  {
    DrawPictures(r, f);
  }
  return r;
}

} // namespace neuroglow
