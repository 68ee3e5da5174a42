#include "SvgChart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace neuroglow
{
namespace
{
constexpr int Left = 64, Right = 16, Top = 26, Bottom = 38; // margins, pixels

// A step of 1, 2 or 5 times a power of ten giving about `ticks` ticks over `span`.
double TickStep(double span, int ticks)
{
  const double raw = span / ticks;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : { 1.0, 2.0, 5.0 })
  {
    if (m * power >= raw)
    {
      return m * power;
    }
  }
  return 10.0 * power;
}

void Include(double v, double& lo, double& hi)
{
  if (std::isfinite(v))
  {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}

std::string Joined(const std::vector<double>& values)
{
  std::string text;
  for (double v : values)
  {
    text += (text.empty() ? "" : " ") + FormatNumber(v);
  }
  return text;
}
} // namespace

std::string EscapeMarkup(const std::string& text)
{
  std::string out;
  out.reserve(text.size());
  for (char c : text)
  {
    switch (c)
    {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string FormatNumber(double value, int digits)
{
  char text[48];
  std::snprintf(text, sizeof(text), "%.*g", digits, value);
  return text;
}

SvgChart::SvgChart(std::string id, std::string title, std::string xLabel, std::string yLabel)
  : Id(std::move(id))
  , Title(std::move(title))
  , XLabel(std::move(xLabel))
  , YLabel(std::move(yLabel))
{
}

void SvgChart::AddLine(
  const std::string& name, const std::string& colour, const std::vector<double>& x, const std::vector<double>& y)
{
  this->Lines.push_back({ name, colour, x, y });
}

void SvgChart::AddLevel(double y, const std::string& colour, const std::string& label)
{
  this->Levels.push_back({ y, colour, label, false });
}

void SvgChart::AddMarks(
  const std::string& kind, const std::string& colour, const std::vector<double>& x, const std::vector<double>& y)
{
  this->MarkSets.push_back({ kind, colour, x, y });
}

void SvgChart::AddBars(const std::string& colour, const std::vector<double>& edges, const std::vector<double>& counts)
{
  this->BarSets.push_back({ colour, edges, counts });
}

void SvgChart::AddMark(double x, const std::string& colour, const std::string& label)
{
  this->Levels.push_back({ x, colour, label, true });
}

SvgChart::Range SvgChart::DataRange() const
{
  const double inf = std::numeric_limits<double>::infinity();
  Range r{ inf, -inf, 0.0, -inf }; // y from 0 unless data go below
  for (const auto& l : this->Lines)
  {
    for (double v : l.x)
      Include(v, r.x0, r.x1);
    for (double v : l.y)
      Include(v, r.y0, r.y1);
  }
  for (const auto& m : this->MarkSets)
  {
    for (double v : m.x)
      Include(v, r.x0, r.x1);
    for (double v : m.y)
      Include(v, r.y0, r.y1);
  }
  for (const auto& b : this->BarSets)
  {
    for (double v : b.edges)
      Include(v, r.x0, r.x1);
    for (double v : b.counts)
      Include(v, r.y0, r.y1);
  }
  for (const auto& l : this->Levels)
  {
    l.vertical ? Include(l.at, r.x0, r.x1) : Include(l.at, r.y0, r.y1);
  }
  if (!(r.x1 > r.x0))
  {
    r.x0 = std::isfinite(r.x0) ? r.x0 : 0.0;
    r.x1 = r.x0 + 1.0;
  }
  if (!(r.y1 > r.y0))
  {
    r.y1 = r.y0 + 1.0;
  }
  r.y1 += 0.05 * (r.y1 - r.y0); // headroom for the top line
  return r;
}

std::string SvgChart::Axes(const Range& r, int width, int height) const
{
  std::ostringstream s;
  const int w = width - Left - Right, h = height - Top - Bottom;
  s << "<rect x=\"" << Left << "\" y=\"" << Top << "\" width=\"" << w << "\" height=\"" << h
    << "\" fill=\"#ffffff\" stroke=\"#888888\"/>\n";
  const double xs = TickStep(r.x1 - r.x0, 8), ys = TickStep(r.y1 - r.y0, 4);
  for (double t = std::ceil(r.x0 / xs) * xs; t <= r.x1 + 1e-9 * xs; t += xs)
  {
    const double px = Left + (t - r.x0) / (r.x1 - r.x0) * w;
    s << "<line x1=\"" << px << "\" y1=\"" << Top + h << "\" x2=\"" << px << "\" y2=\"" << Top + h + 4
      << "\" stroke=\"#888888\"/><text x=\"" << px << "\" y=\"" << Top + h + 16
      << "\" font-size=\"11\" text-anchor=\"middle\" fill=\"#333333\">"
      << FormatNumber(std::abs(t) < 1e-9 * xs ? 0.0 : t, 4) << "</text>\n";
  }
  for (double t = std::ceil(r.y0 / ys) * ys; t <= r.y1 + 1e-9 * ys; t += ys)
  {
    const double py = Top + h - (t - r.y0) / (r.y1 - r.y0) * h;
    s << "<line x1=\"" << Left << "\" y1=\"" << py << "\" x2=\"" << Left + w << "\" y2=\"" << py
      << "\" stroke=\"#eeeeee\"/><text x=\"" << Left - 6 << "\" y=\"" << py + 4
      << "\" font-size=\"11\" text-anchor=\"end\" fill=\"#333333\">"
      << FormatNumber(std::abs(t) < 1e-9 * ys ? 0.0 : t, 4) << "</text>\n";
  }
  s << "<text x=\"" << Left << "\" y=\"16\" font-size=\"13\" font-weight=\"bold\" fill=\"#000000\">"
    << EscapeMarkup(this->Title) << "</text>\n";
  s << "<text x=\"" << Left + w / 2 << "\" y=\"" << height - 6 << "\" font-size=\"11\" text-anchor=\"middle\" "
    << "fill=\"#333333\">" << EscapeMarkup(this->XLabel) << "</text>\n";
  s << "<text x=\"12\" y=\"" << Top + h / 2 << "\" font-size=\"11\" text-anchor=\"middle\" fill=\"#333333\" "
    << "transform=\"rotate(-90 12 " << Top + h / 2 << ")\">" << EscapeMarkup(this->YLabel) << "</text>\n";
  return s.str();
}

std::string SvgChart::Svg(int width, int height) const
{
  const Range r = this->DataRange();
  const double w = width - Left - Right, h = height - Top - Bottom;
  const auto X = [&](double x) { return Left + (x - r.x0) / (r.x1 - r.x0) * w; };
  const auto Y = [&](double y) { return Top + h - (y - r.y0) / (r.y1 - r.y0) * h; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" id=\"" << EscapeMarkup(this->Id) << "\" width=\""
    << width << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << " " << height << "\">\n";
  s << this->Axes(r, width, height);
  for (const auto& b : this->BarSets)
  {
    for (std::size_t i = 0; i + 1 < b.edges.size() && i < b.counts.size(); ++i)
    {
      s << "<rect x=\"" << X(b.edges[i]) << "\" y=\"" << Y(b.counts[i]) << "\" width=\""
        << std::max(0.5, X(b.edges[i + 1]) - X(b.edges[i]) - 1.0) << "\" height=\"" << Y(0.0) - Y(b.counts[i])
        << "\" fill=\"" << b.colour << "\" data-count=\"" << FormatNumber(b.counts[i]) << "\"/>\n";
    }
  }
  for (const auto& l : this->Levels)
  {
    const double x1 = l.vertical ? X(l.at) : Left, x2 = l.vertical ? X(l.at) : Left + w;
    const double y1 = l.vertical ? Top : Y(l.at), y2 = l.vertical ? Top + h : Y(l.at);
    s << "<line x1=\"" << x1 << "\" y1=\"" << y1 << "\" x2=\"" << x2 << "\" y2=\"" << y2 << "\" stroke=\"" << l.colour
      << "\" stroke-dasharray=\"5,3\" data-at=\"" << FormatNumber(l.at) << "\"/><text x=\""
      << x2 - (l.vertical ? -3 : 4) << "\" y=\"" << (l.vertical ? Top + 12 : y1 - 4)
      << "\" font-size=\"11\" text-anchor=\"" << (l.vertical ? "start" : "end") << "\" fill=\"" << l.colour << "\">"
      << EscapeMarkup(l.label) << "</text>\n";
  }
  int legend = 0;
  for (const auto& l : this->Lines)
  {
    s << "<polyline fill=\"none\" stroke=\"" << l.colour << "\" stroke-width=\"1.5\" class=\"series\" data-name=\""
      << EscapeMarkup(l.name) << "\" data-values=\"" << Joined(l.y) << "\" points=\"";
    for (std::size_t i = 0; i < l.x.size() && i < l.y.size(); ++i)
    {
      s << (i ? " " : "") << X(l.x[i]) << "," << Y(l.y[i]);
    }
    s << "\"/>\n<text x=\"" << width - Right - 4 - 70 * (static_cast<int>(this->Lines.size()) - 1 - legend)
      << "\" y=\"16\" font-size=\"11\" text-anchor=\"end\" fill=\"" << l.colour << "\">" << EscapeMarkup(l.name)
      << "</text>\n";
    ++legend;
  }
  for (const auto& m : this->MarkSets)
  {
    for (std::size_t i = 0; i < m.x.size() && i < m.y.size(); ++i)
    {
      s << "<circle class=\"" << EscapeMarkup(m.kind) << "\" cx=\"" << X(m.x[i]) << "\" cy=\"" << Y(m.y[i])
        << "\" r=\"4\" fill=\"none\" stroke=\"" << m.colour << "\" stroke-width=\"2\" data-x=\"" << FormatNumber(m.x[i])
        << "\"/>\n";
    }
  }
  s << "</svg>\n";
  return s.str();
}

} // namespace neuroglow
