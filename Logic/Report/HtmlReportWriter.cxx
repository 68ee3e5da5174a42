#include "HtmlReportWriter.h"

#include "InputError.h"
#include "ReportImages.h"
#include "SvgChart.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace neuroglow
{
namespace
{
// The clusters the table lists, largest first (a noisy map has many of a voxel or two).
constexpr std::size_t ListedClusters = 20;

const char* TableStart = "<table border=\"1\" cellspacing=\"0\" cellpadding=\"3\"";

std::string Row(const std::vector<std::string>& cells, const char* tag = "td")
{
  std::string row = "<tr>";
  for (const auto& c : cells)
  {
    row += std::string("<") + tag + ">" + c + "</" + tag + ">";
  }
  return row + "</tr>\n";
}

// A key-value table from already escaped cells.
std::string KeyValues(const std::string& id, const std::vector<std::pair<std::string, std::string>>& rows)
{
  std::string t = std::string(TableStart) + " id=\"" + id + "\">\n";
  for (const auto& [key, value] : rows)
  {
    t += Row({ EscapeMarkup(key), value });
  }
  return t + "</table>\n";
}

// A JSON value as the report prints it: a string as itself, anything else as JSON text.
std::string ValueText(const nlohmann::json& v)
{
  return v.is_string() ? v.get<std::string>() : v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// A measured quantity: 6 significant digits of a fraction, an integer as it is.
std::string MeasureText(const nlohmann::json& v)
{
  return v.is_number_float() ? FormatNumber(v.get<double>()) : ValueText(v);
}

std::string Mm(const Eigen::Vector3d& p)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.1f, %.1f, %.1f", p.x(), p.y(), p.z());
  return text;
}

std::vector<double> Column(const std::vector<std::vector<double>>& rows, std::size_t c)
{
  std::vector<double> values;
  for (const auto& r : rows)
  {
    values.push_back(r[c]);
  }
  return values;
}

std::vector<double> Indices(std::size_t n)
{
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    x[i] = static_cast<double>(i);
  }
  return x;
}

std::string Picture(const ReportPicture& p)
{
  const int shownWidth = std::min(p.width, 700); // fits a printed page; the PNG keeps its pixels
  const int shownHeight = p.width > 0 ? p.height * shownWidth / p.width : p.height;
  return "<h3>" + EscapeMarkup(p.title) + "</h3>\n<p><img id=\"" + EscapeMarkup(p.id) + "\" alt=\"" +
    EscapeMarkup(p.title) + "\" width=\"" + std::to_string(shownWidth) + "\" height=\"" + std::to_string(shownHeight) +
    "\" src=\"data:image/png;base64," + Base64(p.png) + "\"/></p>\n<p class=\"caption\">" + EscapeMarkup(p.caption) +
    "</p>\n";
}
} // namespace

HtmlReportWriter::HtmlReportWriter(const SessionReport& report)
  : Report(report)
{
}

std::string HtmlReportWriter::Html() const
{
  return this->Header() + this->Patient() + this->Missing() + this->Design() + this->Settings() + this->Quality() +
    this->QualityPlots() + this->Map() + this->Clusters() + this->Latency() + this->Footer();
}

void HtmlReportWriter::Write(const std::string& path) const
{
  std::ofstream out(path, std::ios::binary);
  out << this->Html();
  out.close();
  if (!out)
  {
    throw InputError("report: could not write " + path);
  }
}

std::string HtmlReportWriter::Header() const
{
  const SessionReport& r = this->Report;
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>NeuroGlow session report: " +
    EscapeMarkup(r.folder) +
    "</title>\n<style>\nbody { font-family: sans-serif; font-size: 10pt; margin: 2em; }\n"
    "h1 { font-size: 16pt; } h2 { font-size: 13pt; margin-top: 1.5em; } h3 { font-size: 11pt; }\n"
    "table { border-collapse: collapse; } td, th { text-align: left; vertical-align: top; }\n"
    "th { background-color: #e8e8e8; } .warning { color: #a00000; font-weight: bold; }\n"
    ".caption { color: #444444; font-size: 9pt; }\n</style>\n</head>\n<body>\n"
    "<h1>NeuroGlow session report</h1>\n<p>Session folder: <code>" +
    EscapeMarkup(r.folder) + "</code><br/>Report written " + EscapeMarkup(r.createdUtc) + " by NeuroGlow " +
    EscapeMarkup(r.version) +
    "</p>\n<p class=\"warning\" id=\"not-for-diagnosis\">Not for diagnosis alone: a real-time fMRI map is a "
    "research and planning aid. It must be read with the full data by a qualified clinician.</p>\n";
}

std::string HtmlReportWriter::Patient() const
{
  const SessionReport& r = this->Report;
  std::vector<std::pair<std::string, std::string>> rows;
  if (r.identity)
  {
    const DicomIdentity& d = *r.identity;
    rows = { { "Patient name", EscapeMarkup(d.patientName) }, { "Patient ID", EscapeMarkup(d.patientId) },
      { "Birth date", EscapeMarkup(d.patientBirthDate) }, { "Sex", EscapeMarkup(d.patientSex) },
      { "Study", EscapeMarkup(d.studyDescription) }, { "Study date", EscapeMarkup(d.studyDate) },
      { "Study instance UID", EscapeMarkup(d.studyInstanceUid) }, { "T1 series", EscapeMarkup(SeriesName(d)) } };
  }
  else
  {
    rows = { { "Patient",
      EscapeMarkup(r.identityNote.empty() ? "unknown (the T1 could not be read)" : r.identityNote) } };
  }
  rows.push_back({ "T1", "<code>" + EscapeMarkup(r.options.t1Path) + "</code>" });
  rows.push_back({ "fMRI source", "<code>" + EscapeMarkup(r.options.source) + "</code>" });
  rows.push_back({ "fMRI series", EscapeMarkup(r.fmriSeries.empty() ? "unknown (no final map)" : r.fmriSeries) });
  return "<h2>Patient and series</h2>\n" + KeyValues("patient", rows);
}

std::string HtmlReportWriter::Missing() const
{
  if (this->Report.missing.empty())
  {
    return "";
  }
  std::string list = "<h2>Missing from the session folder</h2>\n<ul id=\"missing\">\n";
  for (const auto& m : this->Report.missing)
  {
    list += "<li>" + EscapeMarkup(m) + "</li>\n";
  }
  return list + "</ul>\n";
}

std::string HtmlReportWriter::Design() const
{
  const SessionReport& r = this->Report;
  const AnalysisOptions& a = r.options.analysis;
  std::vector<std::pair<std::string, std::string>> rows = {
    { "Design",
      EscapeMarkup(a.eventsFile.empty() ? "blocks of " + FormatNumber(a.periodS) + " s (task and rest halves), " +
            (a.taskFirst ? "task first" : "rest first")
                                        : "events file " + a.eventsFile) },
    { "Contrast", EscapeMarkup(a.contrast.empty() ? "every condition +1" : a.contrast) },
    { "Method", EscapeMarkup(MethodName(a.method)) },
    { "Window", EscapeMarkup(a.wholeRun ? "the whole run" : FormatNumber(a.windowS) + " s") },
    { "Final map",
      EscapeMarkup(r.mapFile + " (" + r.mapStatistic + ", " + std::to_string(r.mapVolumes) + " volumes)") },
    { "Threshold", EscapeMarkup(r.thresholdRule) }
  };
  std::string html = "<h2>Design</h2>\n" + KeyValues("design", rows);
  html += "<h3>Events (events.tsv)</h3>\n" + std::string(TableStart) + " id=\"events\">\n" +
    Row({ "onset (s)", "duration (s)", "trial type" }, "th");
  for (const auto& e : r.events)
  {
    html += Row({ FormatNumber(e.onsetS), FormatNumber(e.durationS), EscapeMarkup(e.trialType) });
  }
  return html + "</table>\n";
}

std::string HtmlReportWriter::Settings() const
{
  std::vector<std::pair<std::string, std::string>> rows;
  for (const auto& [key, value] : this->Report.settings.items())
  {
    rows.push_back({ key, EscapeMarkup(ValueText(value)) });
  }
  return "<h2>Settings (session_command.json)</h2>\n" + KeyValues("settings", rows);
}

std::string HtmlReportWriter::Quality() const
{
  const SessionReport& r = this->Report;
  std::vector<std::pair<std::string, std::string>> rows;
  for (const auto& [key, value] : r.quality.items())
  {
    rows.push_back({ key, EscapeMarkup(MeasureText(value)) });
  }
  std::string over;
  long spikes = 0;
  for (const auto& v : r.volumes)
  {
    over += v.overFdThreshold ? (over.empty() ? "" : ", ") + std::to_string(v.acquisition) : "";
    spikes += v.spike ? 1 : 0;
  }
  rows.push_back(
    { r.censoring ? "Censored volumes (left out of the maps)" : "Volumes over the FD threshold (not censored)",
      over.empty() ? "none" : over });
  rows.push_back(
    { "FD threshold (mm)", FormatNumber(r.fdThresholdMm) + (r.censoring ? " (censoring on)" : " (censoring off)") });
  rows.push_back({ "DVARS spikes", std::to_string(spikes) });
  return "<h2>Quality</h2>\n" + KeyValues("qa", rows);
}

std::string HtmlReportWriter::QualityPlots() const
{
  const SessionReport& r = this->Report;
  std::string html;
  if (!r.motion.empty())
  {
    const std::vector<double> x = Indices(r.motion.size());
    SvgChart translation("motion-plot", "Head motion: translation", "volume", "mm");
    SvgChart rotation("rotation-plot", "Head motion: rotation", "volume", "degrees");
    const char* names[] = { "x", "y", "z" };
    const char* colours[] = { "#d62728", "#2ca02c", "#1f77b4" };
    for (std::size_t a = 0; a < 3; ++a)
    {
      rotation.AddLine(std::string("r") + names[a], colours[a], x, Column(r.motion, a));
      translation.AddLine(std::string("t") + names[a], colours[a], x, Column(r.motion, a + 3));
    }
    html += "<p>" + translation.Svg() + "</p>\n<p>" + rotation.Svg() + "</p>\n";
  }
  if (!r.fdMm.empty())
  {
    SvgChart fd("fd-plot", "Framewise displacement", "volume", "mm");
    fd.AddLine("FD", "#333333", Indices(r.fdMm.size()), r.fdMm);
    fd.AddLevel(
      r.fdThresholdMm, "#d62728", (r.censoring ? "censoring " : "flag ") + FormatNumber(r.fdThresholdMm) + " mm");
    std::vector<double> cx, cy;
    for (std::size_t v = 0; v < r.volumes.size() && v < r.fdMm.size(); ++v)
    {
      if (r.volumes[v].overFdThreshold)
      {
        cx.push_back(static_cast<double>(v));
        cy.push_back(r.fdMm[v]);
      }
    }
    fd.AddMarks(r.censoring ? "censored" : "over-threshold", "#d62728", cx, cy);
    html += "<p>" + fd.Svg() + "</p>\n";
  }
  return html;
}

std::string HtmlReportWriter::Map() const
{
  const SessionReport& r = this->Report;
  std::string html = "<h2 id=\"map\">The final map</h2>\n<p>" + EscapeMarkup(r.mapFile) + ": " +
    std::to_string(r.passingVoxels) + " voxels pass " + EscapeMarkup(r.thresholdRule) +
    " (brain: " + EscapeMarkup(r.maskSource) + ").</p>\n";
  for (const auto& p : r.pictures)
  {
    html += Picture(p);
  }
  return html;
}

std::string HtmlReportWriter::Clusters() const
{
  const SessionReport& r = this->Report;
  std::string html = "<h2>Activated clusters</h2>\n";
  if (r.clusters.empty())
  {
    return html + "<p id=\"no-clusters\">No voxel passes the threshold: no cluster.</p>\n";
  }
  html += std::string(TableStart) + " id=\"clusters\">\n" +
    Row({ "#", "voxels", "volume (mm&#179;)", "peak statistic", "peak p", "peak fMRI RAS (mm)", "peak T1 RAS (mm)",
          "atlas label" },
      "th");
  std::size_t number = 1;
  long restVoxels = 0;
  for (const auto& c : r.clusters)
  {
    if (number > ListedClusters)
    {
      restVoxels += c.voxels;
      continue;
    }
    char p[32];
    std::snprintf(p, sizeof(p), "%.3g", c.peakP);
    html += Row({ std::to_string(number++), std::to_string(c.voxels), FormatNumber(c.volumeMm3, 5),
      FormatNumber(c.peakStatistic, 4), p, Mm(c.peakFmriMm), Mm(c.peakT1Mm),
      EscapeMarkup(c.atlasLabel ? *c.atlasLabel : "no label") });
  }
  html += "</table>\n";
  if (r.clusters.size() > ListedClusters)
  {
    html += "<p id=\"more-clusters\">" + std::to_string(r.clusters.size() - ListedClusters) +
      " smaller clusters not listed (" + std::to_string(restVoxels) + " voxels in all, " +
      std::to_string(r.clusters[ListedClusters].voxels) + " voxels or fewer each).</p>\n";
  }
  return html + "<p class=\"caption\">" + EscapeMarkup(r.atlasNote) + "</p>\n";
}

std::string HtmlReportWriter::Latency() const
{
  const SessionReport& r = this->Report;
  std::string html = "<h2>Latency</h2>\n";
  if (!r.hasLatencies)
  {
    return html + "<p id=\"no-latency\">No latency statistics: timings.jsonl is missing or unreadable.</p>\n";
  }
  const SessionLatencies& l = r.latencies;
  html +=
    std::string(TableStart) + " id=\"latency\">\n" + Row({ "ms", "count", "median", "p90", "p95", "p99", "max" }, "th");
  const auto row = [](const std::string& name, const std::vector<double>& ms) {
    return Row(
      { name, std::to_string(ms.size()), FormatNumber(Quantile(ms, 0.5), 5), FormatNumber(Quantile(ms, 0.9), 5),
        FormatNumber(Quantile(ms, 0.95), 5), FormatNumber(Quantile(ms, 0.99), 5), FormatNumber(Quantile(ms, 1.0), 5) });
  };
  html += row("arrival to display", l.displayMs) + row("processing", l.processingMs) + "</table>\n";
  html += "<p>" + std::to_string(l.lines) + " volumes in timings.jsonl, " + std::to_string(l.maps) + " maps, " +
    std::to_string(l.superseded) + " superseded by a newer map, " + std::to_string(l.catchingUp) +
    " processed while catching up.</p>\n";
  if (!l.displayMs.empty())
  {
    const double top = std::max(1.0, Quantile(l.displayMs, 1.0));
    const int bins = 20;
    std::vector<double> edges(bins + 1), counts(bins, 0.0);
    for (int b = 0; b <= bins; ++b)
    {
      edges[b] = top * b / bins;
    }
    for (double ms : l.displayMs)
    {
      counts[std::min(bins - 1, static_cast<int>(ms / top * bins))] += 1.0;
    }
    SvgChart histogram("latency-plot", "Arrival to display", "ms", "maps");
    histogram.AddBars("#1f77b4", edges, counts);
    histogram.AddMark(Quantile(l.displayMs, 0.5), "#2ca02c", "median");
    histogram.AddMark(Quantile(l.displayMs, 0.95), "#d62728", "p95");
    html += "<p>" + histogram.Svg() + "</p>\n";
  }
  return html;
}

std::string WriteSessionReport(
  const std::string& folder, const ReportInputs& inputs, std::vector<std::string>& missing, const std::string& out)
{
  const SessionReport report = SessionReport::Read(folder, inputs);
  const std::string path = out.empty() ? (std::filesystem::path(folder) / "report.html").string() : out;
  HtmlReportWriter(report).Write(path);
  missing = report.missing;
  return path;
}

std::string HtmlReportWriter::Footer() const
{
  return "<hr/>\n<p class=\"caption\" id=\"software\">NeuroGlow " + EscapeMarkup(this->Report.version) +
    ". Coordinates are RAS millimetres (NIfTI world). Not for diagnosis alone.</p>\n</body>\n</html>\n";
}

} // namespace neuroglow
