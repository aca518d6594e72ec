// Stage table: the contact-table rows the scene's crystal uses, with their
// sources (rows-used.txt).  Its key is those rows, so the stages that
// consume it (DEM, minimiser) rerun exactly when a row they use changes.
#include "common/files.h"
#include "pipeline/stage_registry.h"

namespace softcrystal
{
  StageOutcome run_table_stage(const StageContext &context, const std::filesystem::path &folder)
  {
    write_file_atomically(folder / "rows-used.txt", table_stage_inputs(context.scene));
    return {};
  }
} // namespace softcrystal
