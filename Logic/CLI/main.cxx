// neuroglow: the command-line front over the NeuroGlow libraries.
#include "Commands.h"

#include "InputError.h"
#include "ParallelBackend.h"

#include <algorithm>
#include <iostream>
#include <string>

int main(int argc, char** argv)
{
  CLI::App app{ "NeuroGlow: real-time fMRI shown as light emission in the patient's T1" };
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("neuroglow 0.1.0"));
  neuroglow::EnableParallelBackend();
  neuroglow::cli::AddInfoCommand(app);
  neuroglow::cli::AddT1Command(app);
  neuroglow::cli::AddSimulateCommand(app);
  neuroglow::cli::AddActivityCommand(app);
  neuroglow::cli::AddLaoCommand(app);
  neuroglow::cli::AddRenderCommand(app);
  neuroglow::cli::AddMotionCorrectCommand(app);
  neuroglow::cli::AddCoregisterCommand(app);
  neuroglow::cli::AddReceiveCommand(app);
  neuroglow::cli::AddSendIgtlCommand(app);
  neuroglow::cli::AddSessionCommand(app);
  neuroglow::cli::AddDicomExportCommand(app);
  neuroglow::cli::AddDicomSendCommand(app);
  neuroglow::cli::AddReportCommand(app);
  neuroglow::cli::AddStudyCommand(app);
  const auto commands = app.get_subcommands([](const CLI::App*) { return true; });
  const bool known = argc > 1 &&
    std::any_of(commands.begin(), commands.end(), [&](const CLI::App* c) { return c->get_name() == argv[1]; });
  if (argc > 1 && argv[1][0] != '-' && !known)
  {
    std::cerr << "neuroglow: unknown command '" << argv[1] << "' (see neuroglow --help)\n";
    return 2;
  }
  if (argc > 2 && std::string(argv[1]) == "study" && std::string(argv[2]) == "run")
  {
    return neuroglow::cli::RunStudyWindow(argc, argv); // its arguments are neuroglow-study's
  }
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError& e)
  {
    if (e.get_exit_code() == 0)
    {
      return app.exit(e); // --help, --version
    }
    std::cerr << "neuroglow: " << e.what() << " (see --help)\n";
    return 2;
  }
  catch (const neuroglow::cli::StepFailed& e)
  {
    std::cerr << "neuroglow: " << e.what() << "\n";
    return e.exitCode;
  }
  catch (const neuroglow::InputError& e)
  {
    std::cerr << "neuroglow: " << e.what() << "\n";
    return 2;
  }
  catch (const std::exception& e)
  {
    std::cerr << "neuroglow: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
