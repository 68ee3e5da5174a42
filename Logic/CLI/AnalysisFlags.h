#pragma once
// The flags `neuroglow activity` and `neuroglow session` share: the task design and its
// analysis (neuroglow::AnalysisOptions), and the names the commands give the options when
// they refuse one (neuroglow::OptionNames).

#include "SessionOptions.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace neuroglow::cli
{

/// Registers --period, --events, --contrast, --derivatives, --window, --method, --rest-first,
/// --tr (described by `trHelp`) and --nuisance onto `options`, and returns them. The command line states
/// its design: --period has no default here (RequireOneDesign).
std::vector<CLI::Option*> AddAnalysisFlags(CLI::App& command, AnalysisOptions& options, const std::string& trHelp);

/// Refuses a design given neither or both ways (--period and --events).
void RequireOneDesign(const AnalysisOptions& options, const std::string& command);

/// The commands' flags as the names of the options, after "COMMAND: ".
OptionNames FlagNames(const std::string& command);

} // namespace neuroglow::cli
