// softcrystal: the command line of the pipeline (DESIGN.md, "The command
// line").  Errors become one line on stderr and an exit code:
//   0 success, 2 bad input ("error: <where>: <what> (allowed: <range>)"),
//   1 numerical failure.
#include "pipeline/commands.h"
#include "common/errors.h"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>

#include <cstdlib>
#include <iostream>
#include <memory>

namespace
{
  /// Rank 0, or the only process; known before MPI starts from the
  /// launcher's environment (errors are printed once per job).
  bool is_root()
  {
    if (dealii::Utilities::MPI::job_supports_mpi())
      return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    for (const char *name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK"})
      if (const char *rank = std::getenv(name))
        return std::string(rank) == "0";
    return true;
  }
} // namespace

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
  softcrystal::add_contact_command(app, action);
  softcrystal::add_table_command(app, action);
  softcrystal::add_study_command(app, action);
  softcrystal::add_fe_crystal_command(app, action);
  softcrystal::add_bands_command(app, action);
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
      if (is_root())
        std::cerr << "error: command line: " << e.what() << " (allowed: see softcrystal --help)\n";
      return 2;
    }
  // MPI and PETSc start only for the subcommands that use them (MPI_Init
  // alone costs 0.4 s); one thread per process: the cores go to the ranks.
  std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize> mpi;
  for (const char *name : {"contact", "table", "run", "fe-crystal", "study"})
    if (app.got_subcommand(name))
      mpi = std::make_unique<dealii::Utilities::MPI::MPI_InitFinalize>(argc, argv, 1);
  const bool root = is_root();
  try
    {
      return action();
    }
  catch (const softcrystal::InputError &e)
    {
      if (root) // every rank reads the same input
        std::cerr << "error: " << e.what() << '\n';
      return 2;
    }
  catch (const softcrystal::PeerFailure &)
    {
      return 1; // the failing rank said why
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
