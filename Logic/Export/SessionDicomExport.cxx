#include "SessionDicomExport.h"

#include "DicomIdentity.h"
#include "DicomSeriesWriter.h"
#include "FusionImage.h"
#include "GlowPicture.h"
#include "InputError.h"
#include "Resample.h"
#include "SessionResult.h"
#include "SliceMosaic.h"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <functional>

namespace neuroglow
{
namespace
{
constexpr const char* NotForDiagnosis = " - not for diagnosis alone";

// The T1's patient, study and frame of reference, or (a NIfTI T1) new ones, said in `notes`.
DicomIdentity StudyOf(const SessionResult& result, const DicomExportOptions& options, std::vector<std::string>& notes)
{
  if (std::optional<DicomIdentity> t1 = AnatomyIdentity(result.t1Path))
  {
    if (t1->studyInstanceUid.empty() || t1->frameOfReferenceUid.empty())
    {
      throw InputError("dicom export: the T1 " + result.t1Path + " has no Study Instance or Frame of Reference UID");
    }
    return *t1;
  }
  DicomIdentity made;
  made.patientName = options.patientName;
  made.patientId = options.patientId;
  made.studyInstanceUid = NewDicomUid();
  made.frameOfReferenceUid = NewDicomUid();
  made.studyDate = LocalNow("%Y%m%d");
  made.studyTime = LocalNow("%H%M%S");
  made.studyDescription = "NeuroGlow fMRI (T1 from NIfTI)";
  notes.push_back("the T1 is NIfTI: a new Study and Frame of Reference UID were made (patient " + made.patientName +
    ", ID " + made.patientId + "); the export does not share the T1's frame of reference in PACS");
  return made;
}

// What the task was, shortly: the contrast, the events file's name, or the blocks' period.
std::string TaskLabel(const SessionOptions& o)
{
  if (!o.analysis.contrast.empty())
  {
    return o.analysis.contrast;
  }
  if (!o.analysis.eventsFile.empty())
  {
    return std::filesystem::path(o.analysis.eventsFile).stem().string();
  }
  char text[32];
  std::snprintf(text, sizeof(text), "blocks %gs", o.analysis.periodS);
  return text;
}

// "NeuroGlow CCA <task> <what> - not for diagnosis alone", the task shortened to fit 64 characters.
std::string Description(const SessionResult& result, const std::string& what)
{
  const std::string head = "NeuroGlow " + MethodLabel(result) + " ", tail = " " + what + NotForDiagnosis;
  std::string task = TaskLabel(result.options);
  const std::size_t room = head.size() + tail.size() < 64 ? 64 - head.size() - tail.size() : 0;
  task = task.substr(0, room);
  return head + task + tail;
}

// One series written as one item: its files join the manifest, a failure joins the problems.
class ExportItems
{
public:
  ExportItems(const std::string& folder, DicomExportReport& report, const DicomIdentity& study, long firstNumber)
    : Folder(folder)
    , Report(report)
    , Study(study)
    , NextNumber(firstNumber)
  {
  }

  void Series(const std::string& name, const std::string& description, const std::string& derivation,
    const std::function<std::vector<WrittenInstance>(const DicomSeriesWriter&)>& write)
  {
    DerivedSeries series{ this->Study, NewDicomUid(), this->NextNumber++, description, derivation };
    try
    {
      const DicomSeriesWriter writer(series, (std::filesystem::path(this->Folder) / name).string());
      const std::vector<WrittenInstance> written = write(writer);
      for (const WrittenInstance& w : written)
      {
        this->Report.manifest.files.push_back({ std::filesystem::relative(w.file, this->Folder).string(),
          series.seriesInstanceUid, w.sopClassUid, w.sopInstanceUid, FileSha256(w.file) });
      }
      this->Report.manifest.about["series"].push_back(
        { { "folder", name }, { "series_instance_uid", series.seriesInstanceUid },
          { "series_number", series.seriesNumber }, { "description", description }, { "instances", written.size() } });
    }
    catch (const std::exception& e)
    {
      this->Report.problems.push_back(name + ": not written (" + e.what() + ")");
    }
  }

private:
  std::string Folder;
  DicomExportReport& Report;
  DicomIdentity Study;
  long NextNumber;
};

// The slice mosaic and, with a display, the 3D glow from superior and from the side.
std::vector<WrittenInstance> WriteCaptures(const DicomSeriesWriter& writer, const SessionResult& result,
  const ThresholdedMap& map, const DicomExportOptions& options, std::vector<std::string>& problems)
{
  std::vector<WrittenInstance> written;
  const SliceMosaic mosaic(result.t1);
  written.push_back(writer.WriteCapture(mosaic.Compose(&map.statistic, result.fmriToT1), "mosaic.dcm"));
  if (!options.captures3d)
  {
    return written;
  }
  const Volume t1 = result.T1AsShown();
  GlowPictureRequest request;
  request.t1 = &t1;
  request.glow = &map.glowLevel;
  request.fmriToT1 = result.fmriToT1;
  request.t1TransferFunction = result.options.t1TransferFunction;
  request.emissionTransferFunction = result.options.emissionTransferFunction;
  request.width = 800;
  request.height = 600;
  // The report's two views: from superior (anterior up) and from the patient's left
  // (superior up); one lighting for both.
  const std::vector<GlowViewAngle> angles{ { "view_superior.dcm", 0.0, 0.0, 0.0 },
    { "view_lateral.dcm", -90.0, 0.0, 90.0 } };
  try
  {
    const std::vector<MosaicImage> pictures = RenderGlowViews(request, angles);
    for (std::size_t n = 0; n < angles.size(); ++n)
    {
      written.push_back(writer.WriteCapture(pictures[n], angles[n].name));
    }
  }
  catch (const std::exception& e)
  {
    problems.push_back(std::string("04_captures/view_*.dcm: not written (") + e.what() + ")");
  }
  return written;
}

void DescribeExport(DicomExportReport& report, const std::string& sessionFolder, const SessionResult& result,
  const DicomIdentity& study, const ThresholdedMap& map)
{
  nlohmann::json& about = report.manifest.about;
  about["session"] = std::filesystem::absolute(sessionFolder).string();
  about["t1"] = result.t1Path;
  about["patient_id"] = study.patientId;
  about["study_instance_uid"] = study.studyInstanceUid;
  about["frame_of_reference_uid"] = study.frameOfReferenceUid;
  about["shares_t1_frame_of_reference"] = report.notes.empty();
  about["statistic"] = StatisticLabel(result);
  about["threshold"] = map.rule;
  about["voxels_passing_fmri_grid"] = map.voxels;
  about["series"] = nlohmann::json::array();
}
} // namespace

DicomExportReport ExportSessionDicom(
  const std::string& sessionFolder, const std::string& exportFolder, const DicomExportOptions& options)
{
  const auto start = std::chrono::steady_clock::now();
  if (std::filesystem::exists(std::filesystem::path(exportFolder) / ManifestName))
  {
    throw InputError("dicom export: " + exportFolder +
      " already holds an export (never overwritten: resend it with `neuroglow dicom-send`, or choose another folder)");
  }
  const SessionResult result = ReadSessionResult(sessionFolder, options.t1);
  DicomExportReport report;
  report.folder = exportFolder;
  const DicomIdentity study = StudyOf(result, options, report.notes);
  const ThresholdedMap map = ThresholdResult(result);
  DescribeExport(report, sessionFolder, result, study, map);
  std::filesystem::create_directories(exportFolder);
  const Geometry& t1Grid = result.t1.GetGeometry();
  const Eigen::Matrix4d t1ToFmri = result.fmriToT1.inverse();
  const std::string statistic = StatisticLabel(result);
  const std::string frame = report.notes.empty() ? "in the T1's frame of reference" : "in a NEW frame of reference";
  ExportItems items(exportFolder, report, study, study.seriesNumber > 0 ? 100 * study.seriesNumber + 1 : 9001);
  items.Series("01_activity", Description(result, statistic + " whole run"),
    "NeuroGlow whole-run " + statistic + " map, trilinear on the T1 grid " + frame,
    [&](const DicomSeriesWriter& w) { return w.WriteMap(ResampleToGrid(result.activity, t1Grid, t1ToFmri)); });
  items.Series("02_thresholded", Description(result, map.rule.substr(0, map.rule.find(" ("))),
    "NeuroGlow whole-run " + statistic + " where " + map.rule + ", nearest fMRI voxel on the T1 grid " + frame,
    [&](const DicomSeriesWriter& w) { return w.WriteMap(ResampleNearest(map.statistic, t1Grid, t1ToFmri)); });
  items.Series("03_fusion", Description(result, "fusion"),
    "T1 in grey with the " + statistic + " map where " + map.rule + " in colour " + frame,
    [&](const DicomSeriesWriter& w) {
      return w.WriteColour(FuseOnT1(result.t1, ResampleNearest(map.statistic, t1Grid, t1ToFmri)));
    });
  items.Series("04_captures", Description(result, "captures"),
    "slice mosaic and 3D glow views of the " + statistic + " map where " + map.rule,
    [&](const DicomSeriesWriter& w) { return WriteCaptures(w, result, map, options, report.problems); });
  WriteManifest(exportFolder, report.manifest);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

} // namespace neuroglow
