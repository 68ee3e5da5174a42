#include "TransferFunction.h"

#include "InputError.h"

#include <nlohmann/json.hpp>
#include <vtkColorTransferFunction.h>
#include <vtkPiecewiseFunction.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace neuroglow
{

TransferFunction::TransferFunction()
  : ColorFunction(vtkSmartPointer<vtkColorTransferFunction>::New())
  , OpacityFunction(vtkSmartPointer<vtkPiecewiseFunction>::New())
{
}

TransferFunction TransferFunction::ReadPreset(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw InputError(path + ": no such file or not readable");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParsePreset(text.str(), path);
}

namespace
{
std::vector<double> Numbers(
  const nlohmann::json& preset, const char* key, std::size_t stride, const std::string& origin)
{
  std::vector<double> values;
  if (!preset.contains(key))
  {
    return values;
  }
  const auto& array = preset.at(key);
  if (!array.is_array())
  {
    throw InputError(origin + ": \"" + key + "\" must be an array of numbers");
  }
  for (const auto& v : array)
  {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
    {
      throw InputError(origin + ": \"" + key + "\" holds a value that is not a finite number");
    }
    values.push_back(v.get<double>());
  }
  if (values.size() % stride != 0)
  {
    throw InputError(origin + ": \"" + key + "\" has " + std::to_string(values.size()) +
      " numbers, not a multiple of " + std::to_string(stride));
  }
  for (std::size_t i = stride; i < values.size(); i += stride)
  {
    if (values[i] < values[i - stride])
    {
      throw InputError(origin + ": \"" + key + "\" scalar positions are not increasing");
    }
  }
  return values;
}

// The first preset of a preset file: a JSON array of presets, or one preset object.
nlohmann::json FirstPreset(const std::string& json, const std::string& origin)
{
  nlohmann::json doc;
  try
  {
    doc = nlohmann::json::parse(json);
  }
  catch (const nlohmann::json::exception& e)
  {
    // nlohmann's text starts with its own tag ("[json.exception.parse_error.101] "): the
    // reader needs only where and what.
    std::string what = e.what();
    const auto tag = what.find("] ");
    throw InputError(origin + ": not valid JSON (" + (tag == std::string::npos ? what : what.substr(tag + 2)) + ")");
  }
  if (doc.is_array())
  {
    if (doc.empty())
    {
      throw InputError(origin + ": preset file holds no preset");
    }
    doc = doc.front();
  }
  if (!doc.is_object())
  {
    throw InputError(origin + ": a ParaView preset must be a JSON object or array of objects");
  }
  return doc;
}

// ScalarOpacityUnitDistance in mm; `fallback` when the preset does not say.
double UnitDistanceMmOf(const nlohmann::json& preset, double fallback, const std::string& origin)
{
  if (!preset.contains("ScalarOpacityUnitDistance"))
  {
    return fallback;
  }
  const auto& u = preset["ScalarOpacityUnitDistance"];
  if (!u.is_number() || !(u.get<double>() > 0.0) || !std::isfinite(u.get<double>()))
  {
    throw InputError(origin + ": ScalarOpacityUnitDistance must be a positive number (mm)");
  }
  return u.get<double>();
}

// ParaView's names of VTK's colour spaces; an unknown name interpolates in RGB.
void SetColorSpace(vtkColorTransferFunction& color, const nlohmann::json& preset)
{
  if (!preset.contains("ColorSpace") || !preset["ColorSpace"].is_string())
  {
    return;
  }
  const std::string space = preset["ColorSpace"].get<std::string>();
  if (space == "HSV")
  {
    color.SetColorSpaceToHSV();
  }
  else if (space == "Lab" || space == "CIELAB")
  {
    color.SetColorSpaceToLab();
  }
  else if (space == "Diverging")
  {
    color.SetColorSpaceToDiverging();
  }
  else if (space == "Step")
  {
    color.SetColorSpaceToStep();
  }
  else
  {
    color.SetColorSpaceToRGB();
  }
}

// `rgb` holds (x, r, g, b) quadruples.
void AddColorPoints(vtkColorTransferFunction& color, const std::vector<double>& rgb, const std::string& origin)
{
  for (std::size_t i = 0; i < rgb.size(); i += 4)
  {
    for (int c = 1; c < 4; ++c)
    {
      if (rgb[i + c] < 0.0 || rgb[i + c] > 1.0)
      {
        throw InputError(origin + ": RGBPoints colour components must lie in [0, 1]");
      }
    }
    color.AddRGBPoint(rgb[i], rgb[i + 1], rgb[i + 2], rgb[i + 3]);
  }
}

// `points` holds (x, alpha, midpoint, sharpness) quadruples.
void AddOpacityPoints(vtkPiecewiseFunction& opacity, const std::vector<double>& points, const std::string& origin)
{
  for (std::size_t i = 0; i < points.size(); i += 4)
  {
    if (points[i + 1] < 0.0 || points[i + 1] > 1.0)
    {
      throw InputError(origin + ": Points opacities must lie in [0, 1]");
    }
    const double midpoint = std::clamp(points[i + 2], 0.0, 1.0);
    const double sharpness = std::clamp(points[i + 3], 0.0, 1.0);
    opacity.AddPoint(points[i], points[i + 1], midpoint, sharpness);
  }
}
} // namespace

TransferFunction TransferFunction::ParsePreset(const std::string& json, const std::string& origin)
{
  const nlohmann::json doc = FirstPreset(json, origin);
  TransferFunction tf;
  if (doc.contains("Name") && doc["Name"].is_string())
  {
    tf.Name = doc["Name"].get<std::string>();
  }
  tf.UnitDistanceMm = UnitDistanceMmOf(doc, tf.UnitDistanceMm, origin);
  const std::vector<double> rgb = Numbers(doc, "RGBPoints", 4, origin);
  const std::vector<double> points = Numbers(doc, "Points", 4, origin);
  if (rgb.empty())
  {
    throw InputError(origin + ": preset has no \"RGBPoints\"");
  }
  SetColorSpace(*tf.ColorFunction, doc);
  AddColorPoints(*tf.ColorFunction, rgb, origin);
  AddOpacityPoints(*tf.OpacityFunction, points, origin);
  return tf;
}

TransferFunction TransferFunction::FromFunctions(
  vtkColorTransferFunction* color, vtkPiecewiseFunction* opacity, double unitMm, const std::string& name)
{
  if (!color)
  {
    throw InputError("transfer function: no colour function");
  }
  if (!(unitMm > 0.0) || !std::isfinite(unitMm))
  {
    throw InputError("transfer function: the opacity unit distance must be a positive number of mm");
  }
  TransferFunction tf;
  tf.Name = name;
  tf.UnitDistanceMm = unitMm;
  tf.ColorFunction->DeepCopy(color);
  if (opacity)
  {
    tf.OpacityFunction->DeepCopy(opacity);
  }
  return tf;
}

bool TransferFunction::HasOpacity() const
{
  return this->OpacityFunction->GetSize() > 0;
}

std::array<double, 3> TransferFunction::Color(double x) const
{
  std::array<double, 3> c{};
  this->ColorFunction->GetColor(x, c.data());
  return c;
}

double TransferFunction::Opacity(double x) const
{
  if (!this->HasOpacity())
  {
    return 1.0;
  }
  return std::clamp(this->OpacityFunction->GetValue(x), 0.0, 1.0);
}

double TransferFunction::Extinction(double x) const
{
  // alpha = 1 would be an infinitely dense medium; cap so tau stays finite.
  const double alpha = std::min(this->Opacity(x), 1.0 - 1e-6);
  return -std::log1p(-alpha) / this->UnitDistanceMm;
}

std::array<double, 2> TransferFunction::Range() const
{
  double c[2], o[2] = { 0.0, 0.0 };
  this->ColorFunction->GetRange(c);
  if (this->HasOpacity())
  {
    this->OpacityFunction->GetRange(o);
    return { std::min(c[0], o[0]), std::max(c[1], o[1]) };
  }
  return { c[0], c[1] };
}

} // namespace neuroglow
