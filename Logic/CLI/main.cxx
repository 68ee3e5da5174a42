// neuroglow: the command-line front over the NeuroGlow libraries.
#include "Commands.h"

#include "InputError.h"
#include "ParallelBackend.h"

#include <iostream>

int main(int argc, char** argv)
{
  CLI::App app{ "NeuroGlow: real-time fMRI shown as light emission in the patient's T1" };
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("neuroglow 0.1.0"));
  neuroglow::EnableParallelBackend();
  neuroglow::cli::AddInfoCommand(app);
  neuroglow::cli::AddSimulateCommand(app);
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
