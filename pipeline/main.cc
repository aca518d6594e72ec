// softcrystal: the command line of the pipeline (DESIGN.md, "The command
// line").  Errors become one line on stderr and an exit code:
//   0 success, 2 bad input ("error: <where>: <what> (allowed: <range>)"),
//   1 numerical failure.
#include "commands.h"
#include "common/errors.h"

#include <deal.II/base/exceptions.h>

#include <iostream>

int main(int argc, char **argv)
{
  CLI::App app{"softcrystal: soft granular crystals, from FE contacts to DEM"};
  app.require_subcommand(1);
  softcrystal::Action action;
  softcrystal::add_check_command(app, action);
  softcrystal::add_fit_command(app, action);
  softcrystal::add_calibrate_command(app, action);
  softcrystal::add_dem_command(app, action);
  softcrystal::add_em_command(app, action);
  softcrystal::add_run_command(app, action);
  softcrystal::add_pending_commands(app, action);
  try
    {
      app.parse(argc, argv);
    }
  catch (const CLI::CallForHelp &e)
    {
      return app.exit(e);
    }
  catch (const CLI::CallForAllHelp &e)
    {
      return app.exit(e);
    }
  catch (const CLI::ParseError &e)
    {
      std::cerr << "error: command line: " << e.what()
                << " (allowed: see softcrystal --help)\n";
      return 2;
    }
  try
    {
      return action();
    }
  catch (const softcrystal::InputError &e)
    {
      std::cerr << "error: " << e.what() << '\n';
      return 2;
    }
  catch (const softcrystal::NumericalError &e)
    {
      std::cerr << "error: numerical failure: " << e.what() << '\n';
      return 1;
    }
  catch (const std::exception &e)
    {
      std::cerr << "error: internal: " << e.what() << '\n';
      return 1;
    }
}
