// The table stage (DESIGN.md stage 1-2): the contact kinds a scene's
// crystal needs, FE force-overlap curves for the rows the table does not
// already hold, their fits, the table written atomically.
//
// For each kind, in order:
//   1. a stored row that is still valid: a non-FE row (published, manual) is
//      kept as given; an FE row ("fe:<hash>;..." in `source`) only if its
//      hash is that of the run the kind would need now (materials' c1 and
//      K, radii, plane, thickness, FE settings), so a changed c1 reruns the
//      rows of that material and no other;
//   2. an exact rule from a valid row: the table's lookup rules (a wall
//      from identical disks, size similarity) or material similarity
//      (same K/c1 per body, same c1 ratio and radius ratio: F scales with
//      c1_a t R_a, contact_table.h transformed_row), marked in `source`;
//   3. an FE run (fem/contact_cell.h), one per distinct cell:
//      wall kind      -> disk against the wall;
//      identical pair -> the wall run of that disk, F_pair(d) = F_wall(d/2);
//      unlike pair    -> the softer disk against a rigid disk when the hard
//                        body's estimated force share 3 E_soft / E_hard is
//                        below `rigid counter-body limit`, else both deformable.
// Curves are kept next to the table: <table stem>-curves/<cell label>.csv.
// With Contact/model = multi-contact and coupling saturation = fe, the
// stage then calibrates the coupling on FE multi-contact cells
// (coupling_calibration.h): <table stem>-coupling.csv.
#pragma once

#include "fit/contact_table.h"
#include "pipeline/scene.h"

#include <filesystem>
#include <string>
#include <vector>

namespace softcrystal
{
  struct TableStageOptions
  {
    bool                  convergence = false; ///< also run each FE cell at 3 mesh levels
    std::vector<unsigned> levels      = {0, 1, 2};
    bool                  pictures    = true;
  };

  struct TableStageReport
  {
    ContactTable             table;
    std::vector<std::string> lines; ///< one per contact kind: what served it
    unsigned                 fe_runs = 0, kept = 0, derived = 0;
    double                   fe_seconds = 0;
  };

  /// A body's part of an FE cell's label (its curve files): e.g. rubber5.1.
  std::string cell_body_label(const std::string &material, double radius);

  /// Brings `table_file` up to date for the scene; collective over MPI
  /// (each FE cell runs on all ranks; rank 0 writes).  Throws NumericalError
  /// when an FE run fails (its partial curve saved next to the table).
  TableStageReport update_contact_table(const Scene &scene, const std::filesystem::path &table_file,
                                        const TableStageOptions &options = {});
} // namespace softcrystal
