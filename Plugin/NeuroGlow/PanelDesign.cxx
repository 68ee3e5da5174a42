#include "PanelDesign.h"

#include "DesignFiles.h"
#include "InputError.h"

#include <limits>

namespace neuroglow
{

DesignReading ReadPanelDesign(const QString& eventsFile, const QString& contrast, double trS)
{
  DesignReading reading;
  try
  {
    const TaskDesign design = ReadDesign(eventsFile.toStdString(), trS);
    const std::vector<double> weights = design.Weights(design.Contrast(contrast.toStdString()));
    for (int c = 0; c < design.ConditionCount(); ++c)
    {
      PlottedCondition plotted;
      plotted.name = QString::fromStdString(design.Conditions()[c]);
      plotted.weight = weights[c];
      reading.design.conditions.push_back(plotted);
    }
    constexpr double Forever = std::numeric_limits<double>::infinity(); // every event, unclipped
    for (const DesignEvent& e : design.Events(-Forever, Forever))
    {
      reading.design.conditions[e.condition].events.push_back({ e.onsetS, e.durationS });
    }
  }
  catch (const InputError& e)
  {
    reading = DesignReading{};
    reading.error = QString::fromStdString(e.what());
  }
  return reading;
}

} // namespace neuroglow
