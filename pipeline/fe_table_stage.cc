// Stage fe-table: FE force-overlap curves and their fits for the contact
// kinds the scene's table lacks or holds stale (table_stage.h), written
// into the table file itself, each row cached by its own key; then the
// curves figure beside the table.  Runs on every MPI rank (each FE cell is
// collective); an update with no FE run is reported as skipped.
#include "pipeline/figures.h"
#include "pipeline/stage_registry.h"
#include "pipeline/table_stage.h"

namespace softcrystal
{
  StageOutcome run_fe_table_stage(const StageContext &context, const std::filesystem::path &)
  {
    namespace fs = std::filesystem;
    TableStageOptions options;
    options.pictures                  = context.pictures;
    options.convergence               = context.options.at("convergence");
    const fs::path         table_file = context.scene.contact.table;
    const TableStageReport fe         = update_contact_table(context.scene, table_file, options);
    on_root(context.comm, [&] {
      const fs::path curves =
          table_file.parent_path() / (table_file.stem().string() + "-curves.png");
      if (fe.fe_runs > 0 || !fs::exists(curves))
        make_figures("contact-curves", table_file, context.pictures && fe.fe_runs + fe.derived > 0);
    });
    if (fe.fe_runs == 0)
      return {false, "skipped (rows valid)"};
    return {true, "ran (" + std::to_string(fe.fe_runs) + " FE cells)"};
  }
} // namespace softcrystal
