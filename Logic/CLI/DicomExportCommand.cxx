// neuroglow dicom-export / dicom-send: a finished session's results as DICOM in the T1's study
// and frame of reference (SessionDicomExport.h), and their C-STORE to a PACS (PacsSender.h).
// Exit codes: 0 done; 2 bad input (a session folder that is not one, a malformed --pacs);
// 3 the export is on disk but the PACS did not take all of it (resend with dicom-send).
#include "Commands.h"

#include "InputError.h"
#include "JsonText.h"
#include "PacsSender.h"
#include "SessionDicomExport.h"

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

namespace neuroglow::cli
{
namespace
{
PacsSender SenderFor(const DicomExportRequest& request)
{
  PacsSettings settings;
  settings.callingAeTitle = request.callingAeTitle;
  settings.timeoutS = request.timeoutS;
  return PacsSender(ParsePacsNode(request.pacs), settings);
}

// Sends the export; the summary's "sent" part. Throws StepFailed when not everything arrived.
nlohmann::json SendExport(
  const std::string& exportFolder, const DicomExportRequest& request, nlohmann::json& summary, std::ostream& out)
{
  const PacsSender sender = SenderFor(request);
  const std::string resend = "the export stays in " + exportFolder + "; resend: neuroglow dicom-send " + exportFolder +
    " --pacs " + sender.Node().Name();
  SendReport report;
  try
  {
    report = sender.Send(exportFolder);
  }
  catch (const PacsError& e)
  {
    out << ToJsonText(summary, 2) << std::endl;
    throw StepFailed(std::string(e.what()) + " (" + resend + ")", 3);
  }
  summary["sent"] = { { "pacs", sender.Node().Name() }, { "files", report.files }, { "sent_now", report.sent },
    { "already_sent", report.alreadySent }, { "failed", report.failed }, { "seconds", report.seconds } };
  out << ToJsonText(summary, 2) << std::endl;
  for (const std::string& line : report.failed)
  {
    std::cerr << "neuroglow: not acknowledged by " << sender.Node().Name() << ": " << line << "\n";
  }
  if (!report.Complete())
  {
    throw StepFailed("PACS " + sender.Node().Name() + " acknowledged " +
        std::to_string(report.sent + report.alreadySent) + " of " + std::to_string(report.files) + " files (" + resend +
        ")",
      3);
  }
  return summary["sent"];
}

void AddConnectionFlags(CLI::App& c, DicomExportRequest& r)
{
  c.add_option("--calling-aet", r.callingAeTitle, "this workstation's AE title")->capture_default_str();
  c.add_option("--pacs-timeout", r.timeoutS, "seconds to wait for the PACS (connecting, each answer)")
    ->check(CLI::Range(1, 3600))
    ->capture_default_str();
}
} // namespace

void CheckDicomExportRequest(const DicomExportRequest& request)
{
  if (!request.pacs.empty())
  {
    ParsePacsNode(request.pacs);
  }
}

void ExportSessionAndSend(const std::string& sessionFolder, const DicomExportRequest& request, std::ostream& out)
{
  CheckDicomExportRequest(request);
  DicomExportOptions options;
  options.t1 = request.t1;
  options.patientName = request.patientName;
  options.patientId = request.patientId;
  options.captures3d = request.captures3d;
  const DicomExportReport report = ExportSessionDicom(sessionFolder, request.exportFolder, options);
  for (const std::string& note : report.notes)
  {
    std::cerr << "neuroglow: dicom export: note: " << note << "\n";
  }
  for (const std::string& problem : report.problems)
  {
    std::cerr << "neuroglow: dicom export: " << problem << "\n";
  }
  nlohmann::json summary = { { "export", request.exportFolder }, { "files", report.manifest.files.size() },
    { "series", report.manifest.about["series"] },
    { "study_instance_uid", report.manifest.about["study_instance_uid"] },
    { "frame_of_reference_uid", report.manifest.about["frame_of_reference_uid"] },
    { "shares_t1_frame_of_reference", report.manifest.about["shares_t1_frame_of_reference"] },
    { "threshold", report.manifest.about["threshold"] }, { "notes", report.notes }, { "problems", report.problems },
    { "export_seconds", report.seconds } };
  if (request.pacs.empty())
  {
    out << ToJsonText(summary, 2) << std::endl;
    return;
  }
  SendExport(request.exportFolder, request, summary, out);
}

void AddDicomExportCommand(CLI::App& app)
{
  auto session = std::make_shared<std::string>();
  auto r = std::make_shared<DicomExportRequest>();
  CLI::App* c = app.add_subcommand("dicom-export",
    "Write a finished session's maps, fusion and captures as DICOM in the T1's study and frame of reference "
    "(and send them to a PACS)");
  c->add_option("SESSIONDIR", *session, "the session folder (neuroglow session --out)")->required();
  c->add_option("--out", r->exportFolder, "the export folder to write (never overwritten)")->required();
  c->add_option("--pacs", r->pacs, "send the export by C-STORE to AET@HOST:PORT");
  AddConnectionFlags(*c, *r);
  c->add_option("--t1", r->t1, "the T1 instead of the one the session recorded (NIfTI or a DICOM series folder)");
  c->add_option("--patient-name", r->patientName, "for a NIfTI T1 only (a DICOM T1's patient is kept)")
    ->capture_default_str();
  c->add_option("--patient-id", r->patientId, "for a NIfTI T1 only")->capture_default_str();
  c->add_flag_callback(
    "--no-3d", [r] { r->captures3d = false; }, "no 3D view captures (they need an X display)");
  c->callback([session, r] { ExportSessionAndSend(*session, *r, std::cout); });
}

void AddDicomSendCommand(CLI::App& app)
{
  auto folder = std::make_shared<std::string>();
  auto r = std::make_shared<DicomExportRequest>();
  CLI::App* c = app.add_subcommand(
    "dicom-send", "Send (or resend) a DICOM export to a PACS: what it has not acknowledged yet (sent.json)");
  c->add_option("DIR", *folder, "the export folder (dicom-export --out, or a session's OUT/dicom)")->required();
  c->add_option("--pacs", r->pacs, "AET@HOST:PORT")->required();
  AddConnectionFlags(*c, *r);
  c->callback([folder, r] {
    nlohmann::json summary = { { "export", *folder } };
    SendExport(*folder, *r, summary, std::cout);
  });
}

} // namespace neuroglow::cli
