#include "TaskDesign.h"

#include "InputError.h"

#include <algorithm>
#include <cmath>
#include <ostream>

namespace neuroglow
{
namespace
{
constexpr double HrfLengthS = 32.0; // the canonical HRF is below 1e-6 of its peak after this
constexpr double TableStepS = 0.01;
constexpr double ImpulseS = 1.0; // an event of duration 0 counts as this long

// The HRF's running integral H(x) = int_0^x h(s) ds, tabulated, divided by its total area:
// a boxcar's response is then H(t - onset) - H(t - end), exact up to the table's step.
class CumulativeHrf
{
public:
  CumulativeHrf()
  {
    const int n = static_cast<int>(HrfLengthS / TableStepS);
    this->Table.resize(n + 1, 0.0);
    for (int i = 1; i <= n; ++i) // Simpson on each step: the table is exact to ~1e-9
    {
      const double a = (i - 1) * TableStepS, b = i * TableStepS;
      this->Table[i] =
        this->Table[i - 1] + TableStepS / 6.0 * (CanonicalHrf(a) + 4.0 * CanonicalHrf(0.5 * (a + b)) + CanonicalHrf(b));
    }
    this->Area = this->Table.back();
  }
  double operator()(double x) const
  {
    if (x <= 0.0)
    {
      return 0.0;
    }
    const double at = x / TableStepS;
    const std::size_t i = static_cast<std::size_t>(at);
    if (i + 1 >= this->Table.size())
    {
      return 1.0;
    }
    const double f = at - static_cast<double>(i);
    return ((1.0 - f) * this->Table[i] + f * this->Table[i + 1]) / this->Area;
  }
  double Density(double x) const { return CanonicalHrf(x) / this->Area; }

private:
  std::vector<double> Table;
  double Area = 1.0;
};

const CumulativeHrf& Hrf()
{
  static const CumulativeHrf hrf;
  return hrf;
}

double Length(const DesignEvent& e)
{
  return e.durationS > 0.0 ? e.durationS : ImpulseS;
}
} // namespace

TaskDesign::TaskDesign()
  : TaskDesign(Periodic(BlockParadigm{}))
{
}

TaskDesign TaskDesign::Periodic(const BlockParadigm& blocks)
{
  if (!(blocks.periodS > 0.0) || !std::isfinite(blocks.periodS) || !(blocks.taskS > 0.0) ||
    !(blocks.taskS < blocks.periodS))
  {
    throw InputError("task design: the block period must be positive and finite, with a task block "
                     "shorter than it (period " +
      std::to_string(blocks.periodS) + " s, task " + std::to_string(blocks.taskS) + " s)");
  }
  TaskDesign d(FromEvents({ "task" }, {}));
  d.Blocks = blocks;
  d.LongestS = std::max(blocks.taskS, blocks.periodS - blocks.taskS);
  return d;
}

TaskDesign TaskDesign::FromEvents(std::vector<std::string> conditions, std::vector<DesignEvent> events)
{
  if (conditions.empty())
  {
    throw InputError("task design: no condition (every row is the baseline, or there is no row)");
  }
  TaskDesign d{ Empty{} };
  d.Names = std::move(conditions);
  for (const DesignEvent& e : events)
  {
    if (e.condition < 0 || e.condition >= d.ConditionCount())
    {
      throw InputError("task design: an event names condition " + std::to_string(e.condition) + " of " +
        std::to_string(d.ConditionCount()));
    }
    if (!std::isfinite(e.onsetS) || !std::isfinite(e.durationS) || e.durationS < 0.0)
    {
      throw InputError("task design: an event's onset and duration must be finite, the duration >= 0 (onset " +
        std::to_string(e.onsetS) + " s, duration " + std::to_string(e.durationS) + " s)");
    }
    d.LongestS = std::max(d.LongestS, Length(e));
  }
  std::stable_sort(
    events.begin(), events.end(), [](const DesignEvent& a, const DesignEvent& b) { return a.onsetS < b.onsetS; });
  d.Sorted = std::move(events);
  return d;
}

std::vector<DesignEvent> TaskDesign::Events(double fromS, double toS) const
{
  std::vector<DesignEvent> out;
  if (this->Blocks)
  {
    for (const ParadigmBlock& b : this->Blocks->Blocks(fromS, toS))
    {
      if (b.task)
      {
        out.push_back({ b.onsetS, b.durationS, 0 });
      }
    }
    return out;
  }
  for (const DesignEvent& e : this->Sorted)
  {
    const double begin = std::max(e.onsetS, fromS), end = std::min(e.onsetS + e.durationS, toS);
    if (e.onsetS >= toS)
    {
      break;
    }
    if (end > begin || (e.durationS == 0.0 && e.onsetS >= fromS))
    {
      out.push_back({ begin, std::max(0.0, end - begin), e.condition });
    }
  }
  return out;
}

template <typename Visit>
void TaskDesign::ForEventsNear(int condition, double t, Visit&& visit) const
{
  const double earliest = t - HrfLengthS - this->LongestS;
  if (this->Blocks)
  {
    for (const DesignEvent& e : this->Events(earliest, t + 1.0))
    {
      visit(e); // clipped at `earliest`: only ends before the HRF's reach are cut
    }
    return;
  }
  auto first = std::lower_bound(
    this->Sorted.begin(), this->Sorted.end(), earliest, [](const DesignEvent& e, double s) { return e.onsetS < s; });
  for (auto e = first; e != this->Sorted.end() && e->onsetS <= t; ++e)
  {
    if (e->condition == condition)
    {
      visit(*e);
    }
  }
}

bool TaskDesign::Active(int condition, double t) const
{
  if (this->Blocks)
  {
    return condition == 0 && this->Blocks->IsTask(t);
  }
  bool active = false;
  this->ForEventsNear(
    condition, t, [&](const DesignEvent& e) { active = active || (t >= e.onsetS && t < e.onsetS + e.durationS); });
  return active;
}

double TaskDesign::Response(int condition, double t) const
{
  if (this->Blocks)
  {
    return condition == 0 ? this->Blocks->Response(t) : 0.0;
  }
  const CumulativeHrf& h = Hrf();
  double r = 0.0;
  this->ForEventsNear(condition, t, [&](const DesignEvent& e) { r += h(t - e.onsetS) - h(t - e.onsetS - Length(e)); });
  return r;
}

double TaskDesign::ResponseDerivative(int condition, double t) const
{
  if (condition < 0 || condition >= this->ConditionCount())
  {
    return 0.0;
  }
  const CumulativeHrf& h = Hrf();
  double d = 0.0;
  this->ForEventsNear(
    condition, t, [&](const DesignEvent& e) { d += h.Density(t - e.onsetS) - h.Density(t - e.onsetS - Length(e)); });
  return d;
}

std::vector<double> TaskDesign::Contrast(const std::string& spec) const
{
  std::vector<double> w(this->Names.size(), 0.0);
  auto known = [&] {
    std::string list;
    for (const std::string& n : this->Names)
    {
      list += (list.empty() ? "" : ", ") + n;
    }
    return list;
  };
  auto add = [&](const std::string& name, double sign) {
    const auto at = std::find(this->Names.begin(), this->Names.end(), name);
    if (at == this->Names.end())
    {
      throw InputError(
        "contrast \"" + spec + "\": no condition \"" + name + "\" in the design (it has: " + known() + ")");
    }
    w[at - this->Names.begin()] += sign;
  };
  if (spec.empty())
  {
    return this->Weights({});
  }
  if (std::find(this->Names.begin(), this->Names.end(), spec) != this->Names.end())
  {
    add(spec, 1.0);
    return w;
  }
  double sign = 1.0;
  std::string name;
  for (std::size_t i = 0; i <= spec.size(); ++i)
  {
    if (i == spec.size() || spec[i] == '+' || spec[i] == '-')
    {
      if (!name.empty())
      {
        add(name, sign);
      }
      else if (i > 0)
      {
        throw InputError("contrast \"" + spec + "\": a sign without a condition (conditions: " + known() + ")");
      }
      sign = i < spec.size() && spec[i] == '-' ? -1.0 : 1.0;
      name.clear();
    }
    else if (spec[i] != ' ')
    {
      name += spec[i];
    }
  }
  return this->Weights(w);
}

std::vector<double> TaskDesign::Weights(const std::vector<double>& weights) const
{
  if (weights.empty())
  {
    return std::vector<double>(this->Names.size(), 1.0);
  }
  if (weights.size() != this->Names.size())
  {
    throw InputError("contrast: " + std::to_string(weights.size()) + " weights for " +
      std::to_string(this->Names.size()) + " conditions");
  }
  if (std::all_of(weights.begin(), weights.end(), [](double w) { return w == 0.0; }))
  {
    throw InputError("contrast: every weight is 0");
  }
  return weights;
}

double TaskDesign::ContrastResponse(const std::vector<double>& weights, double t) const
{
  const std::vector<double> w = this->Weights(weights);
  double r = 0.0;
  for (int c = 0; c < this->ConditionCount(); ++c)
  {
    r += w[c] != 0.0 ? w[c] * this->Response(c, t) : 0.0;
  }
  return r;
}

bool TaskDesign::IsTask(const std::vector<double>& weights, double t) const
{
  const std::vector<double> w = this->Weights(weights);
  for (int c = 0; c < this->ConditionCount(); ++c)
  {
    if (w[c] > 0.0 && this->Active(c, t))
    {
      return true;
    }
  }
  return false;
}

void TaskDesign::WriteEventsTsv(std::ostream& out, double fromS, double toS) const
{
  out << "onset\tduration\ttrial_type\n";
  if (this->Blocks)
  {
    for (const ParadigmBlock& b : this->Blocks->Blocks(fromS, toS))
    {
      out << b.onsetS << "\t" << b.durationS << "\t" << (b.task ? this->Names[0] : "rest") << "\n";
    }
    return;
  }
  for (const DesignEvent& e : this->Events(fromS, toS))
  {
    out << e.onsetS << "\t" << e.durationS << "\t" << this->Names[e.condition] << "\n";
  }
}

} // namespace neuroglow
