#include "GlowGrading.h"

#include "InputError.h"
#include "Significance.h"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace neuroglow
{
namespace
{
double StatisticThreshold(const GlowThreshold& threshold, ActivityMethod method)
{
  return threshold.value > 0.0 ? threshold.value : (method == ActivityMethod::Glm ? 5.0 : 0.9);
}

// The p at or below which a voxel passes (FDR over the mask, or the uncorrected p).
double PThreshold(const Volume& pvalue, const std::vector<char>& mask, const GlowThreshold& threshold)
{
  if (threshold.kind == ThresholdKind::P)
  {
    return threshold.value;
  }
  std::vector<double> tested;
  const auto& p = pvalue.Data();
  for (std::size_t v = 0; v < mask.size(); ++v)
  {
    if (mask[v])
    {
      tested.push_back(p[v]);
    }
  }
  return FdrThreshold(std::move(tested), threshold.value);
}

std::string RuleText(const GlowThreshold& threshold, ActivityMethod method, double pThreshold)
{
  char rule[128];
  if (threshold.kind == ThresholdKind::Statistic)
  {
    std::snprintf(rule, sizeof(rule), "%s >= %.3g", method == ActivityMethod::Glm ? "t" : "rho",
      StatisticThreshold(threshold, method));
  }
  else if (threshold.kind == ThresholdKind::Fdr)
  {
    std::snprintf(
      rule, sizeof(rule), "FDR q %.3g (p <= %.3g) over the brain, positive only", threshold.value, pThreshold);
  }
  else
  {
    std::snprintf(rule, sizeof(rule), "p <= %.3g (uncorrected), positive only", threshold.value);
  }
  return rule;
}
} // namespace

PassingVoxels FindPassingVoxels(const Volume& value, const Volume& pvalue, const std::vector<char>& mask,
  const GlowThreshold& threshold, ActivityMethod method)
{
  const auto& values = value.Data();
  const auto& p = pvalue.Data();
  if (p.size() != values.size() || mask.size() != values.size())
  {
    throw InputError("the map, its p-values and the brain mask are not on one grid");
  }
  PassingVoxels passing;
  const bool byStatistic = threshold.kind == ThresholdKind::Statistic;
  passing.pThreshold = byStatistic ? 0.0 : PThreshold(pvalue, mask, threshold);
  passing.rule = RuleText(threshold, method, passing.pThreshold);
  const double above = StatisticThreshold(threshold, method);
  passing.passes.assign(values.size(), 0);
  passing.statisticFrom = byStatistic ? above : std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < values.size(); ++v)
  {
    const bool passes = byStatistic
      ? values[v] >= above
      : passing.pThreshold > 0.0 && mask[v] && values[v] > 0.0f && p[v] <= passing.pThreshold;
    if (passes)
    {
      passing.passes[v] = 1;
      ++passing.count;
      passing.statisticFrom = byStatistic ? above : std::min(passing.statisticFrom, static_cast<double>(values[v]));
    }
  }
  if (passing.count == 0)
  {
    passing.statisticFrom = byStatistic ? above : 0.0;
  }
  return passing;
}

Volume GradedGlow(const Volume& value, const PassingVoxels& passing, ActivityMethod method)
{
  Volume glow(value.GetGeometry());
  const double from = passing.statisticFrom;
  const double top = method == ActivityMethod::Glm ? 3.0 * from : 1.0;
  const double span = top - from;
  for (std::size_t v = 0; v < passing.passes.size(); ++v)
  {
    if (passing.passes[v])
    {
      const double f = span > 0.0 ? std::clamp((value.Data()[v] - from) / span, 0.0, 1.0) : 1.0;
      glow.Data()[v] = static_cast<float>(GlowFloor + (1.0 - GlowFloor) * f);
    }
  }
  return glow;
}

Volume PassingStatistic(const Volume& value, const PassingVoxels& passing)
{
  Volume shown(value.GetGeometry());
  for (std::size_t v = 0; v < passing.passes.size(); ++v)
  {
    shown.Data()[v] = passing.passes[v] ? value.Data()[v] : 0.0f;
  }
  return shown;
}

} // namespace neuroglow
