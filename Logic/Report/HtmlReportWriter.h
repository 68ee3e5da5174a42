#pragma once
// The session report as ONE self-contained HTML file: no script, no external file, the pictures
// as base64 data: URIs and the plots as inline SVG (SvgChart), tables with HTML attributes
// rather than CSS for their borders (Qt's QTextDocument, which the PDF path uses, reads those
// and little CSS). Every string that comes from the folder (names, paths, labels, DICOM
// fields) is escaped: a patient name holding markup comes out as text.
// Sections and their ids (a reader and the test find them by these): patient, missing,
// design, events, settings, qa, motion-plot, fd-plot, map, clusters, latency, latency-plot.

#include "SessionReport.h"

#include <string>
#include <vector>

namespace neuroglow
{

class HtmlReportWriter
{
public:
  explicit HtmlReportWriter(const SessionReport& report);

  std::string Html() const;
  /// Writes Html() to `path`; throws InputError when it cannot.
  void Write(const std::string& path) const;

private:
  std::string Header() const;
  std::string Patient() const;
  std::string Missing() const;
  std::string Design() const;
  std::string Settings() const;
  std::string Quality() const;
  std::string QualityPlots() const;
  std::string Map() const;
  std::string Clusters() const;
  std::string Latency() const;
  std::string Footer() const;

  const SessionReport& Report;
};

/// Reads the session folder and writes its report to `out` (default FOLDER/report.html): what
/// both hosts call, the command and a session at its stop. Returns the path written; the parts
/// missing from the folder (said in the report too) go to `missing`. Throws InputError when the
/// folder is not a session folder or the file cannot be written.
std::string WriteSessionReport(const std::string& folder, const ReportInputs& inputs, std::vector<std::string>& missing,
  const std::string& out = "");

} // namespace neuroglow
