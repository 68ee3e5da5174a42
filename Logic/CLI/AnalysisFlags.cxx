#include "AnalysisFlags.h"

#include "InputError.h"

namespace neuroglow::cli
{

std::vector<CLI::Option*> AddAnalysisFlags(CLI::App& command, AnalysisOptions& options, const std::string& trHelp)
{
  options.periodS = 0.0; // not given: RequireOneDesign asks for --period or --events
  return {
    command.add_option("--period", options.periodS, "task + rest period, s: blocks of half each (or --events)"),
    command.add_option(
      "--events", options.eventsFile, "task design: BIDS events.tsv or BrainVoyager .prt (or --period)"),
    command.add_option(
      "--contrast", options.contrast, "conditions weighed, e.g. finger-foot (default: every condition +1)"),
    command.add_flag(
      "--derivatives", options.derivatives, "also each condition's temporal derivative (absorbs HRF delays)"),
    command.add_option("--window", options.windowS, "sliding window, s")->capture_default_str(),
    command
      .add_option_function<std::string>(
        "--method", [&options](const std::string& name) { options.method = MethodNamed(name).value(); }, "cca or glm")
      ->check(CLI::IsMember({ MethodName(ActivityMethod::Cca), MethodName(ActivityMethod::Glm) }))
      ->default_str(MethodName(options.method)),
    command.add_flag_callback(
      "--rest-first", [&options] { options.taskFirst = false; }, "the run starts with a rest block"),
    command.add_option("--tr", options.trS, trHelp),
    command
      .add_option_function<std::vector<std::string>>(
        "--nuisance",
        [&options](const std::vector<std::string>& kinds) {
          for (const std::string& kind : kinds)
          {
            options.motionRegressors = options.motionRegressors || kind == "motion";
            options.motionDerivatives = options.motionDerivatives || kind == "motion-derivatives";
            options.polynomialDrift = options.polynomialDrift || kind == "drift";
          }
        },
        "regressed out besides the linear drift: motion (the 6 realignment parameters), motion-derivatives "
        "(and their change per volume), drift (polynomial: degree 1 + window / 150 s, 3 for the whole run), "
        "comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember({ "motion", "motion-derivatives", "drift" })),
  };
}

void RequireOneDesign(const AnalysisOptions& options, const std::string& command)
{
  if ((options.periodS > 0.0) == !options.eventsFile.empty())
  {
    throw InputError(command + ": give the design as --period (blocks) or --events (a file), one of them");
  }
}

OptionNames FlagNames(const std::string& command)
{
  OptionNames names;
  names.prefix = command + ": ";
  names.period = "--period";
  names.window = "--window";
  names.tr = "--tr";
  names.source = "--source";
  names.t1 = "--t1";
  names.outputFolder = "--out";
  names.showAbove = "--show-above";
  names.pBelow = "--p-below";
  names.fdrQ = "--fdr";
  names.censorFd = "--censor-fd";
  return names;
}

} // namespace neuroglow::cli
