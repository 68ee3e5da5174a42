#pragma once
// The `neuroglow` subcommands. Each Add*Command registers its options on the app and a
// callback that runs it; the callback throws InputError on bad input, which main() turns
// into one line on stderr and exit code 2.

#include <CLI/CLI.hpp>

namespace neuroglow::cli
{

void AddInfoCommand(CLI::App& app);
void AddT1Command(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddActivityCommand(CLI::App& app);
void AddLaoCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddMotionCorrectCommand(CLI::App& app);
void AddCoregisterCommand(CLI::App& app);
void AddReceiveCommand(CLI::App& app);
void AddSendIgtlCommand(CLI::App& app);
void AddSessionCommand(CLI::App& app);
void AddReportCommand(CLI::App& app);

} // namespace neuroglow::cli
