// `softcrystal fe-crystal SCENE.prm [--out DIR]`: the FE crystal of a scene
// (fem/crystal_fe.h), with the DEM's outputs and analysis:
//
//   stress_strain.csv  strain,stress_kPa (the DEM's columns), the bottom-
//                      and side-wall stresses, the side walls' friction
//                      as a stress on the top (stress = bottom + it),
//                      energies (elastic,
//                      dissipated = stabilisation work, friction, wall
//                      work), pair_fraction,
//                      mean shape factors, newton_iterations,
//                      stabilisation_energy_fraction, ..., phase
//   shape_factor.csv   Voronoi shape factors of the deformed centroids
//   snapshots/         initial, eps05 ... eps25, unloaded: CSV (DEM columns,
//                      disk centre = centroid of the deformed body), PNG
//   vtu/crystal.pvd    the deformed crystal with stress (ParaView); the
//                      rigid disks, not meshed, in vtu/rigid_disks.pvd
//   timing.txt         dofs, cells, wall time, TimerOutput sections (while
//                      running: disks and dofs)
//
// stress_strain.partial.csv holds the states so far while the run goes
// (an interrupted or timed-out run keeps them); a run that fails
// numerically keeps it and the last good state (vtu/crystal_last_good),
// and exits 1.  Collective under
// mpirun (rank 0 writes).
#include "pipeline/commands.h"
#include "common/curve_rows.h"
#include "common/files.h"
#include "dem/analysis.h"
#include "dem/output.h"
#include "dem/structure.h"
#include "fem/crystal_fe.h"
#include "pipeline/figures.h"
#include "pipeline/progress.h"
#include "pipeline/scene.h"
#include "pipeline/stage_registry.h"

#include <deal.II/base/mpi.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    const CurveRows &fe_crystal_rows()
    {
      static const CurveRows rows("fe-crystal stress_strain.csv",
                                  {{"strain", "%.9g"},
                                   {"stress_kPa", "%.9g"},
                                   {"stress_bottom_kPa", "%.9g"},
                                   {"stress_side_kPa", "%.9g"},
                                   {"side_friction_kPa", "%.9g"},
                                   {"elastic_J", "%.9g"},
                                   {"dissipated_J", "%.9g"},
                                   {"friction_J", "%.9g"},
                                   {"wall_work_J", "%.9g"},
                                   {"pair_fraction", "%.6g"},
                                   {"zeta_small_mean", "%.6g"},
                                   {"zeta_large_mean", "%.6g"},
                                   {"newton_iterations", "%ld"},
                                   {"uzawa_iterations", "%ld"},
                                   {"substeps", "%ld"},
                                   {"raised_substeps", "%ld"},
                                   {"contacts", "%ld"},
                                   {"max_penetration_mm", "%.6g"},
                                   {"stabilisation_energy_fraction", "%.6g"},
                                   {"phase", "%s"}});
      return rows;
    }
  } // namespace

  std::string fe_crystal_row_header() { return fe_crystal_rows().header(); }

  int run_fe_crystal(const Scene &scene, const std::filesystem::path &out, const bool pictures,
                     const bool quiet, const MPI_Comm comm)
  {
    const bool        root     = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
    FeCrystalSettings settings = scene.fe_crystal;
    settings.output_folder     = out / "vtu";
    const Crystal &crystal     = settings.crystal;
    const double   area        = crystal.box.width * crystal.thickness; // mm^2

    std::string              rows        = fe_crystal_row_header() + "\n";
    const std::size_t        header_size = rows.size();
    StructureRecorder        structure(scene.structure);
    Progress                 progress("fe-crystal " + scene.name);
    std::vector<std::string> labels;
    const auto               observer = [&](const FeCrystalState &s, const double done) {
      Configuration configuration{s.centroid_x, s.centroid_y, {}, {}, {}};
      for (const auto &disk : crystal.disks)
        {
          configuration.radius.push_back(disk.radius);
          configuration.species.push_back(int(disk.species));
        }
      Domain walls            = Domain::box(crystal.box);
      walls.walls[3].py       = crystal.box.height * (1 - s.strain);
      const ShapeFactors zeta = structure.record(configuration, walls, s.strain, s.loading);
      const std::string  line =
          fe_crystal_rows().row(
                            {s.strain,
               1e3 * s.top_force_N / area,
               1e3 * s.bottom_force_N / area,
               1e3 * s.side_force_N / (2 * crystal.box.height * (1 - s.strain) * crystal.thickness),
               1e3 * s.side_friction_N / area,
               1e-3 * s.elastic_energy_mJ,
               1e-3 * s.dissipated_mJ,
               1e-3 * s.friction_mJ,
               1e-3 * s.wall_work_mJ,
               pair_fraction(configuration),
               zeta.mean_small,
               zeta.mean_large,
               long(s.newton_iterations),
               long(s.uzawa_iterations),
               long(s.substeps),
               long(s.snap_substeps),
               long(s.contacts),
               s.max_penetration_mm,
               s.stabilisation_energy_fraction(),
               std::string(s.loading ? "loading" : "unloading")}) +
          "\n";
      const bool first_state = rows.size() == header_size;
      rows += line;
      write_file_atomically(out / "stress_strain.partial.csv", rows);
      if (first_state) // the size of the run
        write_file_atomically(out / "timing.txt", "disks: " + std::to_string(crystal.disks.size()) +
                                                                    "\ndofs: " + std::to_string(s.dofs) +
                                                                    "\nrunning\n");
      if (!s.label.empty())
        {
          SnapshotData snapshot;
          snapshot.x       = s.centroid_x;
          snapshot.y       = s.centroid_y;
          snapshot.radius  = configuration.radius;
          snapshot.species = configuration.species;
          snapshot.vx = snapshot.vy = snapshot.fx = snapshot.fy =
              std::vector<double>(crystal.disks.size(), 0.0);
          snapshot.material = crystal.material;
          snapshot.domain   = walls;
          write_snapshot(out, s.label, snapshot, pictures);
          labels.push_back(s.label);
        }
      char text[160];
      std::snprintf(text, sizeof text, "strain=%.4f (%s) stress=%.3g kPa newton=%u", s.strain,
                    s.loading ? "loading" : "unloading", 1e3 * s.top_force_N / area,
                                  s.newton_iterations);
      progress.update(done, text);
    };
    const FeCrystalResult result = run_fe_crystal(settings, observer, comm);
    if (!root)
      {
        if (!result.failure.empty())
          throw NumericalError(result.failure);
        return 0;
      }
    if (!result.failure.empty())
      {
        write_file_atomically(out / "stress_strain.partial.csv", rows);
        throw NumericalError(result.failure + "; the states so far are in " +
                             (out / "stress_strain.partial.csv").string() +
                             ", the last good state in " + (out / "vtu").string());
      }
    std::ostringstream timing;
    timing << "disks: " << crystal.disks.size() << "\ndofs: " << result.dofs
           << "\ncells: " << result.cells << "\nstates: " << result.states.size()
           << "\nranks: " << dealii::Utilities::MPI::n_mpi_processes(comm)
           << "\nwall_seconds: " << result.wall_seconds << "\n\n"
           << result.timing;
    write_file_atomically(out / "timing.txt", timing.str());
    write_file_atomically(out / "shape_factor.csv", structure.csv());
    write_file_atomically(out / "stress_strain.csv", rows);
    std::filesystem::remove(out / "stress_strain.partial.csv");
    if (pictures)
      write_snapshot_collection(out, labels);
    make_figures("fe-crystal", out, pictures);
    if (!quiet)
      std::cout << "fe-crystal: " << scene.name << " -> " << out.string()
                << "\ndisks: " << crystal.disks.size() << "\ndofs: " << result.dofs
                << "\nwall_seconds: " << result.wall_seconds << '\n';
    return 0;
  }

  /// Stage fe-crystal (pipeline/stages.registry): on every rank.
  StageOutcome run_fe_crystal_stage(const StageContext          &context,
                                    const std::filesystem::path &folder)
  {
    run_fe_crystal(context.scene, folder, context.pictures, true, context.comm);
    return {};
  }

  void add_fe_crystal_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string scene, out;
      bool        no_pictures = false;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("fe-crystal", "FE compression of the whole crystal of a scene");
    cmd->add_option("scene", o->scene, "scene .prm file")->required();
    cmd->add_option("--out", o->out, "output folder (default: <scene output>/fe-crystal)");
    cmd->add_flag("--no-pictures", o->no_pictures, "CSV and VTU only");
    cmd->callback([&action, o] {
      action = [o] {
        const Scene                 scene = read_scene(o->scene);
        const std::filesystem::path out =
            o->out.empty() ? scene.output.folder / "fe-crystal" : std::filesystem::path(o->out);
        const auto lock = lock_on_root(MPI_COMM_WORLD, out);
        return run_fe_crystal(scene, out, !o->no_pictures, false, MPI_COMM_WORLD);
      };
    });
  }
} // namespace softcrystal
