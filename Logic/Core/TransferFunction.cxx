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
} // namespace

TransferFunction TransferFunction::ParsePreset(const std::string& json, const std::string& origin)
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

  TransferFunction tf;
  if (doc.contains("Name") && doc["Name"].is_string())
  {
    tf.Name = doc["Name"].get<std::string>();
  }
  if (doc.contains("ScalarOpacityUnitDistance"))
  {
    const auto& u = doc["ScalarOpacityUnitDistance"];
    if (!u.is_number() || !(u.get<double>() > 0.0) || !std::isfinite(u.get<double>()))
    {
      throw InputError(origin + ": ScalarOpacityUnitDistance must be a positive number (mm)");
    }
    tf.UnitDistanceMm = u.get<double>();
  }

  const std::vector<double> rgb = Numbers(doc, "RGBPoints", 4, origin);
  const std::vector<double> points = Numbers(doc, "Points", 4, origin);
  if (rgb.empty())
  {
    throw InputError(origin + ": preset has no \"RGBPoints\"");
  }
  if (doc.contains("ColorSpace") && doc["ColorSpace"].is_string())
  {
    const std::string space = doc["ColorSpace"].get<std::string>();
    if (space == "HSV")
    {
      tf.ColorFunction->SetColorSpaceToHSV();
    }
    else if (space == "Lab" || space == "CIELAB")
    {
      tf.ColorFunction->SetColorSpaceToLab();
    }
    else if (space == "Diverging")
    {
      tf.ColorFunction->SetColorSpaceToDiverging();
    }
    else if (space == "Step")
    {
      tf.ColorFunction->SetColorSpaceToStep();
    }
    else
    {
      tf.ColorFunction->SetColorSpaceToRGB();
    }
  }
  for (std::size_t i = 0; i < rgb.size(); i += 4)
  {
    for (int c = 1; c < 4; ++c)
    {
      if (rgb[i + c] < 0.0 || rgb[i + c] > 1.0)
      {
        throw InputError(origin + ": RGBPoints colour components must lie in [0, 1]");
      }
    }
    tf.ColorFunction->AddRGBPoint(rgb[i], rgb[i + 1], rgb[i + 2], rgb[i + 3]);
  }
  for (std::size_t i = 0; i < points.size(); i += 4)
  {
    if (points[i + 1] < 0.0 || points[i + 1] > 1.0)
    {
      throw InputError(origin + ": Points opacities must lie in [0, 1]");
    }
    const double midpoint = std::clamp(points[i + 2], 0.0, 1.0);
    const double sharpness = std::clamp(points[i + 3], 0.0, 1.0);
    tf.OpacityFunction->AddPoint(points[i], points[i + 1], midpoint, sharpness);
  }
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
