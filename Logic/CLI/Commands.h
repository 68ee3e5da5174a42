#pragma once
// The `neuroglow` subcommands. Each Add*Command registers its options on the app and a
// callback that runs it; the callback throws InputError on bad input, which main() turns
// into one line on stderr and exit code 2.

#include <CLI/CLI.hpp>

#include <ostream>
#include <stdexcept>
#include <string>

namespace neuroglow::cli
{

void AddInfoCommand(CLI::App& app);
void AddT1Command(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddActivityCommand(CLI::App& app);
void AddLaoCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddMotionCorrectCommand(CLI::App& app);
void AddCoregisterCommand(CLI::App& app);
void AddReceiveCommand(CLI::App& app);
void AddSendIgtlCommand(CLI::App& app);
void AddSessionCommand(CLI::App& app);
void AddDicomExportCommand(CLI::App& app);
void AddDicomSendCommand(CLI::App& app);

/// A command whose work is kept but whose last step failed (a PACS that did not take an
/// export, which stays on disk to resend): main() prints the line and returns `exitCode` (3).
struct StepFailed : std::runtime_error
{
  StepFailed(const std::string& message, int code)
    : std::runtime_error(message)
    , exitCode(code)
  {
  }
  int exitCode;
};

/// The DICOM export of a finished session and its C-STORE, as `dicom-export` and `session
/// --dicom-export/--pacs` run them (DicomExportCommand.cxx).
struct DicomExportRequest
{
  // The export folder; AET@HOST:PORT ("": no send); the T1 instead of the session's recorded
  // one ("": its own); the patient for a NIfTI T1 only.
  std::string exportFolder, pacs;
  std::string callingAeTitle = "NEUROGLOW";
  std::string t1;
  std::string patientName = "Anonymous", patientId = "NEUROGLOW";
  int timeoutS = 10;
  bool captures3d = true;
};
/// Parses `pacs` before any work starts (a typo fails at once); throws InputError.
void CheckDicomExportRequest(const DicomExportRequest& request);
/// Exports `sessionFolder` and sends it when a PACS is named; prints a JSON summary on `out`. Throws
/// StepFailed (exit code 3) when the send did not complete: the export stays to resend.
void ExportSessionAndSend(const std::string& sessionFolder, const DicomExportRequest& request, std::ostream& out);
void AddReportCommand(CLI::App& app);
void AddStudyCommand(CLI::App& app);
/// `neuroglow study run ...`: becomes neuroglow-study (execv, the same process) with the
/// arguments after "study"; returns 2 with one line on stderr when it is missing or fails.
int RunStudyWindow(int argc, char** argv);

} // namespace neuroglow::cli
