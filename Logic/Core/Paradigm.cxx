#include "Paradigm.h"

#include "MathConstants.h"

#include <algorithm>
#include <cmath>

namespace neuroglow
{
namespace
{
// Gamma density with shape k and unit scale, t in seconds.
double GammaDensity(double t, double k)
{
  return t <= 0.0 ? 0.0 : std::exp((k - 1.0) * std::log(t) - t - std::lgamma(k));
}

constexpr double HrfLengthS = 32.0;
constexpr double IntegrationStepS = 0.02;
} // namespace

double CanonicalHrf(double t)
{
  return GammaDensity(t, 6.0) - GammaDensity(t, 16.0) / 6.0;
}

BlockParadigm BlockParadigm::EqualBlocks(double periodS, bool taskFirst)
{
  return { periodS, 0.5 * periodS, taskFirst };
}

double BlockParadigm::AngularFrequency() const
{
  return 2.0 * Pi / this->periodS;
}

bool BlockParadigm::IsTask(double t) const
{
  if (t < 0.0)
  {
    return false;
  }
  const double phase = std::fmod(t, this->periodS);
  return this->taskFirst ? phase < this->taskS : phase >= this->periodS - this->taskS;
}

std::vector<ParadigmBlock> BlockParadigm::Blocks(double fromS, double toS) const
{
  std::vector<ParadigmBlock> blocks;
  if (!(this->periodS > 0.0))
  {
    return blocks;
  }
  const double from = std::max(0.0, fromS);
  const double restS = this->periodS - this->taskS;
  for (double start = std::floor(from / this->periodS) * this->periodS; start < toS; start += this->periodS)
  {
    const ParadigmBlock first{ start, this->taskFirst ? this->taskS : restS, this->taskFirst };
    const ParadigmBlock second{ start + first.durationS, this->periodS - first.durationS, !this->taskFirst };
    for (ParadigmBlock b : { first, second })
    {
      const double begin = std::max(b.onsetS, from), end = std::min(b.onsetS + b.durationS, toS);
      if (end > begin)
      {
        blocks.push_back({ begin, end - begin, b.task });
      }
    }
  }
  return blocks;
}

double BlockParadigm::Boxcar(double t) const
{
  return this->IsTask(t) ? 1.0 : 0.0;
}

double BlockParadigm::Response(double t) const
{
  // Midpoint rule over the HRF's support; the area of the HRF normalises the plateau to 1.
  double sum = 0.0, area = 0.0;
  for (double s = 0.5 * IntegrationStepS; s < HrfLengthS; s += IntegrationStepS)
  {
    const double h = CanonicalHrf(s);
    sum += h * this->Boxcar(t - s);
    area += h;
  }
  return sum / area;
}

} // namespace neuroglow
