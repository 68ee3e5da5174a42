#pragma once
// A transfer function read from a ParaView colour-map preset (JSON), so a preset saved from
// ParaView's colour-map editor loads here and back. Colour from `RGBPoints` (x, r, g, b),
// opacity from `Points` (x, alpha, midpoint, sharpness). Opacity is per
// `ScalarOpacityUnitDistance` millimetres (our own optional key, default 1 mm), as in
// ParaView's volume property; extinction is tau = -ln(1 - alpha) / unit, per mm.
// Evaluation goes through VTK's own functions, so midpoint, sharpness and colour space
// interpolate exactly as ParaView draws them.

#include <vtkColorTransferFunction.h>
#include <vtkPiecewiseFunction.h>
#include <vtkSmartPointer.h>

#include <array>
#include <string>

namespace neuroglow
{

class TransferFunction
{
public:
  TransferFunction();

  /// Reads the first preset of a ParaView preset file (a JSON array of presets, or one preset
  /// object). Throws InputError naming the file and what is wrong.
  static TransferFunction ReadPreset(const std::string& path);
  /// Parses preset JSON text; `origin` names the source in error messages.
  static TransferFunction ParsePreset(const std::string& json, const std::string& origin);
  /// Copies of VTK's functions (e.g. a volume property's, as ParaView's editor set them);
  /// `opacity` may be null (then everything is opaque). `unitMm` > 0: opacity per that many mm.
  static TransferFunction FromFunctions(
    vtkColorTransferFunction* color, vtkPiecewiseFunction* opacity, double unitMm, const std::string& name = {});

  const std::string& GetName() const { return this->Name; }
  /// Opacity unit distance in mm (ParaView's ScalarOpacityUnitDistance).
  double GetUnitDistanceMm() const { return this->UnitDistanceMm; }
  bool HasOpacity() const;

  std::array<double, 3> Color(double x) const;
  /// Opacity in [0, 1] per unit distance.
  double Opacity(double x) const;
  /// Extinction coefficient tau (per mm) = -ln(1 - alpha) / unit; alpha is capped just below 1.
  double Extinction(double x) const;
  /// Scalar range covered by the colour or opacity points.
  std::array<double, 2> Range() const;

  vtkColorTransferFunction* GetColorFunction() const { return this->ColorFunction; }
  vtkPiecewiseFunction* GetOpacityFunction() const { return this->OpacityFunction; }

private:
  std::string Name;
  double UnitDistanceMm = 1.0;
  vtkSmartPointer<vtkColorTransferFunction> ColorFunction;
  vtkSmartPointer<vtkPiecewiseFunction> OpacityFunction;
};

} // namespace neuroglow
