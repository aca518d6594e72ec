// `softcrystal table SCENE.prm [--out TABLE.csv] [--convergence]`: the
// contact table the scene needs, FE rows computed only where the table has
// no valid row (pipeline/table_stage.h).  Prints what served each kind.
#include "pipeline/commands.h"
#include "pipeline/options.h"
#include "pipeline/scene.h"
#include "pipeline/table_stage.h"

#include <deal.II/base/mpi.h>

#include <chrono>
#include <iomanip>
#include <iostream>

namespace softcrystal
{
  void add_table_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string           scene, out;
      bool                  convergence = false, no_pictures = false;
      std::vector<unsigned> levels = {0, 1, 2};
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("table", "(re)generate the contact table a scene needs");
    cmd->add_option("scene", o->scene, "scene .prm file")->required();
    cmd->add_option("--out", o->out, "table CSV (default: the scene's Contact/table)");
    auto *convergence = cmd->add_flag(
        "--convergence", o->convergence,
        "also run every FE cell at mesh levels 0, 1, 2: <table>-convergence.csv/.png");
    cmd->add_option("--levels", o->levels, "mesh levels of --convergence (default 0 1 2)")
        ->delimiter(',')
        ->check(finite_number(0, false, 4))
        ->needs(convergence);
    cmd->add_flag("--no-pictures", o->no_pictures, "CSV only");
    cmd->callback([&action, o] {
      action = [o] {
        const Scene                 scene = read_scene(o->scene);
        const std::filesystem::path table =
            o->out.empty() ? scene.contact.table : std::filesystem::path(o->out);
        TableStageOptions options;
        options.convergence = o->convergence;
        options.levels      = o->levels;
        if (options.levels.size() < 2)
          throw InputError("--levels", std::to_string(options.levels.size()) + " level(s)",
                           "at least two mesh levels, e.g. 0,1,2");
        options.pictures              = !o->no_pictures;
        const auto             start  = std::chrono::steady_clock::now();
        const TableStageReport report = update_contact_table(scene, table, options);
        const double           seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
          return 0;
        for (const auto &line : report.lines)
          std::cout << line << '\n';
        std::cout << std::fixed << std::setprecision(1) << "table: " << table.string() << " ("
                  << report.fe_runs << " FE runs, " << report.fe_seconds << " s FE, " << report.kept
                  << " kept or served by rules, " << report.derived << " scaled; " << seconds
                  << " s)\n";
        return 0;
      };
    });
  }
} // namespace softcrystal
