// neuroglow report: the session report of a finished session folder, one self-contained HTML
// file (Logic/Report). The PDF comes from neuroglow-report-pdf (Qt, in Widgets/): this command
// starts no other program (Testing/Reliability/no_shell_test.sh), it says how to make one.
#include "Commands.h"

#include "AtlasLookup.h"
#include "HtmlReportWriter.h"
#include "InputError.h"
#include "JsonText.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>

namespace neuroglow::cli
{
namespace
{
struct ReportCommandLine
{
  std::string folder, out, atlas = DefaultAtlasFolder;
  bool noViews = false;
};

void RunReport(const ReportCommandLine& c)
{
  if (!std::filesystem::is_directory(c.folder))
  {
    throw InputError("report: " + c.folder + " is not a folder");
  }
  ReportInputs inputs;
  inputs.atlasFolder = c.atlas;
  inputs.views = !c.noViews;
  std::vector<std::string> missing;
  const std::string written = WriteSessionReport(c.folder, inputs, missing, c.out);
  for (const auto& m : missing)
  {
    std::cerr << "neuroglow report: not in the report: " << m << "\n";
  }
  std::cout << ToJsonText(nlohmann::json{ { "report", written }, { "missing", missing } }, 2) << "\n";
}
} // namespace

void AddReportCommand(CLI::App& app)
{
  auto line = std::make_shared<ReportCommandLine>();
  CLI::App* c = app.add_subcommand("report",
    "Write a finished session's report: one self-contained HTML file (PDF: neuroglow-report-pdf REPORT.html OUT.pdf)");
  c->add_option("folder", line->folder, "the session folder (as `neuroglow session --out` wrote it)")->required();
  c->add_option("--out", line->out, "the HTML file to write (default: FOLDER/report.html)");
  c->add_option("--atlas", line->atlas, "folder with the AAL atlas on Colin27 (aal.nii.gz, aal.nii.txt, ch2.nii.gz)")
    ->capture_default_str();
  c->add_flag("--no-views", line->noViews, "no 3D views (they need an X display for OpenGL)");
  c->callback([line] { RunReport(*line); });
}

} // namespace neuroglow::cli
