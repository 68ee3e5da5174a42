#include "LaoSettings.h"

#include "InputError.h"

#include <cmath>

namespace neuroglow
{

void LaoSettings::Validate() const
{
  if (this->rays < 1 || this->rays > 4096)
  {
    throw InputError("LAO: rays must be between 1 and 4096 (got " + std::to_string(this->rays) + ")");
  }
  if (this->steps < 1 || this->steps > 4096)
  {
    throw InputError("LAO: steps must be between 1 and 4096 (got " + std::to_string(this->steps) + ")");
  }
  if (!std::isfinite(this->sweepStepMm) || this->sweepStepMm < 0.0)
  {
    throw InputError("LAO: the sweep step must be 0 (one slice) or a positive number of mm");
  }
  if (this->emissionGridFactor < 1 || this->emissionGridFactor > 4)
  {
    throw InputError(
      "LAO: the emission grid factor must be 1 to 4 (got " + std::to_string(this->emissionGridFactor) + ")");
  }
  if (!std::isfinite(this->radiusMm) || !std::isfinite(this->offsetMm) || this->offsetMm < 0.0 ||
    this->radiusMm <= this->offsetMm || this->radiusMm > 1000.0)
  {
    throw InputError("LAO: need 0 <= offset < radius <= 1000 mm (got offset " + std::to_string(this->offsetMm) +
      " mm, radius " + std::to_string(this->radiusMm) + " mm)");
  }
}

void ValidateLaoInputs(const Volume& tau, const LaoSettings& settings, const RayDirections& directions)
{
  settings.Validate();
  if (tau.Empty() || tau.GetComponents() != 1)
  {
    throw InputError("LAO: the extinction must be a non-empty scalar volume");
  }
  if (directions.Count() < 1 || directions.weights.size() != directions.world.size())
  {
    throw InputError("LAO: no ray directions");
  }
}

} // namespace neuroglow
