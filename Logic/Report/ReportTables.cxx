#include "ReportTables.h"

#include "InputError.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace neuroglow
{
namespace
{
std::vector<std::string> Fields(const std::string& line)
{
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, '\t'))
  {
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == '\t')
  {
    fields.emplace_back();
  }
  return fields;
}

double ParseNumber(const std::string& text, const std::string& where)
{
  std::size_t used = 0;
  double v = 0.0;
  try
  {
    v = std::stod(text, &used);
  }
  catch (const std::exception&)
  {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
  {
    throw InputError(where + ": \"" + text + "\" is not a number");
  }
  return v;
}
} // namespace

int TsvTable::Column(const std::string& name) const
{
  const auto found = std::find(this->header.begin(), this->header.end(), name);
  return found == this->header.end() ? -1 : static_cast<int>(found - this->header.begin());
}

double TsvTable::Number(std::size_t r, const std::string& name, const std::string& origin) const
{
  const int c = this->Column(name);
  if (c < 0)
  {
    throw InputError(origin + ": no column " + name);
  }
  return ParseNumber(this->rows[r][static_cast<std::size_t>(c)], origin + ":" + std::to_string(r + 2));
}

TsvTable ReadTsv(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(path + ": cannot be read");
  }
  TsvTable table;
  std::string line;
  if (!std::getline(in, line))
  {
    throw InputError(path + ": empty");
  }
  table.header = Fields(line);
  for (long number = 2; std::getline(in, line); ++number)
  {
    if (line.empty())
    {
      continue;
    }
    table.rows.push_back(Fields(line));
    if (table.rows.back().size() != table.header.size())
    {
      throw InputError(path + ":" + std::to_string(number) + ": " + std::to_string(table.rows.back().size()) +
        " fields where the header has " + std::to_string(table.header.size()));
    }
  }
  return table;
}

std::vector<std::vector<double>> ReadMotionPar(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(path + ": cannot be read");
  }
  std::vector<std::vector<double>> rows;
  std::string line;
  for (long number = 1; std::getline(in, line); ++number)
  {
    std::istringstream fields(line);
    std::vector<double> row;
    for (std::string f; fields >> f;)
    {
      row.push_back(ParseNumber(f, path + ":" + std::to_string(number)));
    }
    if (row.empty())
    {
      continue;
    }
    if (row.size() != 6)
    {
      throw InputError(path + ":" + std::to_string(number) + ": not the 6 numbers rx ry rz tx ty tz");
    }
    rows.push_back(row);
  }
  return rows;
}

SessionLatencies ReadTimings(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(path + ": cannot be read");
  }
  SessionLatencies l;
  std::string text;
  for (long number = 1; std::getline(in, text); ++number)
  {
    const auto line = nlohmann::json::parse(text, nullptr, false);
    if (!line.is_object())
    {
      throw InputError(path + ":" + std::to_string(number) + ": not a JSON object");
    }
    ++l.lines;
    if (line.value("refill", false))
    {
      continue; // a resume's reprocessing of the recording: no arrival to measure from
    }
    l.maps += line.value("map", false) ? 1 : 0;
    l.superseded += line.contains("superseded") ? 1 : 0;
    l.catchingUp += line.value("catching_up", false) ? 1 : 0;
    const auto seconds = [&](const char* key) {
      if (!line.at(key).is_number())
      {
        throw InputError(path + ":" + std::to_string(number) + ": " + key + " is not a number");
      }
      return line.at(key).get<double>();
    };
    if (line.contains("displayed_s") && line.contains("arrival_s"))
    {
      l.displayMs.push_back(1e3 * (seconds("displayed_s") - seconds("arrival_s")));
    }
    if (line.contains("processed_s") && line.contains("processing_started_s"))
    {
      l.processingMs.push_back(1e3 * (seconds("processed_s") - seconds("processing_started_s")));
    }
  }
  return l;
}

double Quantile(std::vector<double> values, double p)
{
  if (values.empty())
  {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const double h = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

} // namespace neuroglow
