#pragma once
// The session folder's tab-separated tables (events.tsv, fd.tsv, qa.tsv, motion.par) and
// timings.jsonl, read for the report; each reader throws InputError naming file and line.

#include <string>
#include <vector>

namespace neuroglow
{

/// A TSV file: its header and rows of fields (every row as long as the header).
struct TsvTable
{
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// The column named `name`, or -1.
  int Column(const std::string& name) const;
  /// Row r's field in column `name` as a number; throws InputError naming `origin`.
  double Number(std::size_t r, const std::string& name, const std::string& origin) const;
};

TsvTable ReadTsv(const std::string& path);

/// motion.par: per volume rx ry rz (radians) tx ty tz (mm), FSL's order.
std::vector<std::vector<double>> ReadMotionPar(const std::string& path);

/// Latencies of a session, ms, from timings.jsonl (TimingsLog): arrival -> displayed of each
/// map a view showed (or, headless, lit) and each volume's processing (processing_started_s
/// -> processed_s); a resume's refill lines have no arrival and are left out.
struct SessionLatencies
{
  std::vector<double> displayMs, processingMs;
  long lines = 0, maps = 0, superseded = 0, catchingUp = 0;
};
SessionLatencies ReadTimings(const std::string& path);

/// The p-quantile (0..1) of `values`, linear between order statistics (NumPy's default); 0 for none.
double Quantile(std::vector<double> values, double p);

} // namespace neuroglow
