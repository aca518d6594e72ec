// `softcrystal dem SCENE.prm [--out DIR]`: the DEM compression run of a
// scene, writing stress_strain.csv, snapshots (CSV, VTU, PNG) and a timing
// summary; with --steps N --dt DT --no-output it runs exactly N fixed steps
// and prints particle_steps_per_s (for benchmarks).
#include "pipeline/commands.h"
#include "common/output_lock.h"
#include "pipeline/options.h"
#include "common/files.h"
#include "common/version.h"
#include "dem/contact_laws.h"
#include "dem/dem_run.h"
#include "dem/output.h"
#include "dem/structure.h"
#include "pipeline/figures.h"
#include "pipeline/partial.h"
#include "pipeline/progress.h"
#include "pipeline/scene.h"
#include "pipeline/stage_registry.h"

#include <cstdio>
#include <iostream>
#include <sstream>

namespace softcrystal
{
  int run_dem(const Scene &scene, const std::filesystem::path &out, const bool pictures,
              const bool quiet)
  {
    const Crystal      crystal = build_crystal(scene.crystal);
    const ContactTable table   = scene.contact_table();
    const LawSet       laws    = scene.laws(table, crystal);
    DemSystem system = make_dem_system(crystal, scene.densities(), laws, scene.contact, scene.dem);

    std::string              rows = dem_row_header() + "\n";
    std::vector<std::string> labels;
    Progress                 progress("dem " + scene.name);
    DemObserver              observer;
    StructureRecorder        structure(scene.structure);
    observer.row = [&](DemRow &r, const DemSystem &s) {
      const ShapeFactors zeta = structure.record(s.configuration(), s.walls(), r.strain, r.loading);
      r.zeta_small_mean       = zeta.mean_small;
      r.zeta_large_mean       = zeta.mean_large;
      rows += dem_row_line(r) + "\n";
    };
    observer.snapshot = [&](const std::string &label, const DemSystem &s) {
      write_snapshot(out, label, snapshot_of(s.particles(), s.walls(), crystal.material), pictures);
      labels.push_back(label);
    };
    observer.progress = [&](const DemRow &r, double done) {
      char text[160];
      std::snprintf(text, sizeof text, "t=%.3f s strain=%.4f (%s) dt=%.2e s", r.time_s, r.strain,
                    r.loading ? "loading" : "unloading", system.critical_step());
      progress.update(done, text);
    };
    const DemRunStats stats = keeping_partial_rows(
        out, rows, [&] { return run_compression(system, scene.loading, scene.dem, observer); });
    if (pictures)
      write_snapshot_collection(out, labels);
    std::ostringstream timing;
    timing << "steps: " << stats.steps << "\nparticles: " << system.particles().size()
           << "\nwall_seconds: " << stats.wall_seconds
           << "\noutput_seconds: " << stats.output_seconds
           << "\nneighbour_builds: " << stats.neighbour_builds << "\ndt_min_s: " << stats.min_dt
           << "\ndt_max_s: " << stats.max_dt << "\nparticle_steps_per_s: "
           << stats.steps * static_cast<double>(system.particles().size()) /
                  std::max(1e-9, stats.wall_seconds - stats.output_seconds)
           << '\n';
    write_file_atomically(out / "provenance.txt", scene.provenance(laws));
    write_file_atomically(out / "timing.txt", timing.str());
    write_file_atomically(out / "shape_factor.csv", structure.csv());
    write_file_atomically(out / "stress_strain.csv", rows);
    make_figures("dem", out, pictures);
    if (!quiet)
      std::cout << "dem: " << scene.name << " -> " << out.string() << "\n" << timing.str();
    return 0;
  }

  /// Stage dem (pipeline/stages.registry).
  StageOutcome run_dem_stage(const StageContext &context, const std::filesystem::path &folder)
  {
    run_dem(context.scene, folder, context.pictures, true);
    return {};
  }

  /// Stage dem-pair: the same DEM with the pair law, beside a multi-contact run.
  StageOutcome run_dem_pair_stage(const StageContext &context, const std::filesystem::path &folder)
  {
    run_dem(with_pair_law(context.scene), folder, context.pictures, true);
    return {};
  }

  void add_dem_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string           scene, out;
      std::optional<long>   steps;
      std::optional<double> dt;
      bool                  no_output = false, no_pictures = false;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("dem", "DEM compression run of a scene");
    cmd->add_option("scene", o->scene, "scene .prm file")->required();
    cmd->add_option("--out", o->out, "output folder (default: the scene's)");
    cmd->add_option("--steps", o->steps, "run exactly N fixed steps (benchmark)")
        ->check(at_least(1));
    cmd->add_option("--dt", o->dt, "fixed time step [s] for --steps")->check(positive_number());
    cmd->add_flag("--no-output", o->no_output, "write nothing (benchmark; with --steps)");
    cmd->add_flag("--no-pictures", o->no_pictures, "snapshots as CSV only");
    cmd->callback([&action, o] {
      action = [o] {
        const Scene scene = read_scene(o->scene);
        if (o->no_output && !o->steps)
          throw InputError("dem", "--no-output without --steps",
                           "--no-output only with --steps N --dt DT (a benchmark)");
        if (o->steps || o->dt)
          {
            if (!o->steps || !o->dt)
              throw InputError("dem", "--steps and --dt go together", "--steps N > 0 --dt DT > 0");
            if (!o->out.empty() || o->no_pictures)
              throw InputError("dem", "--out or --no-pictures with --steps",
                               "--steps writes nothing: leave them out");
            const Crystal      crystal = build_crystal(scene.crystal);
            const ContactTable table   = scene.contact_table();
            const LawSet       laws    = scene.laws(table, crystal);
            DemSystem          system =
                make_dem_system(crystal, scene.densities(), laws, scene.contact, scene.dem);
            const double rate =
                run_fixed_steps(system, *o->steps, *o->dt, scene.loading.wall_speed);
            std::cout << "particles: " << system.particles().size() << "\nsteps: " << *o->steps
                      << "\nparticle_steps_per_s: " << rate << '\n';
            return 0;
          }
        const std::filesystem::path out =
            o->out.empty() ? scene.output.folder / "dem" : std::filesystem::path(o->out);
        const OutputLock lock(out);
        return run_dem(scene, out, !o->no_pictures, false);
      };
    });
  }
} // namespace softcrystal
