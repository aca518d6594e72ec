// `softcrystal em SCENE.prm [--out DIR]`: quasi-static compression of the
// scene's crystal by energy minimisation (dem/minimiser.h): stress_strain.csv
// (strain,stress_kPa,iterations,residual,pair_fraction,zeta_small_mean,
// zeta_large_mean,...), shape_factor.csv, provenance.txt (the scene, table,
// code and contact model), snapshots (CSV, VTU, PNG) and figures
// (stress-strain, shape-factor contour map, pair fraction).
#include "pipeline/commands.h"
#include "common/output_lock.h"
#include "common/curve_rows.h"
#include "common/files.h"
#include "dem/analysis.h"
#include "dem/contact_laws.h"
#include "dem/minimiser.h"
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
  int run_em(const Scene &scene, const std::filesystem::path &out, const bool pictures,
             const bool quiet)
  {
    const Crystal      crystal = build_crystal(scene.crystal);
    const ContactTable table   = scene.contact_table();
    const LawSet       laws    = scene.laws(table, crystal);
    DemSystem          system  = make_em_system(crystal, scene.densities(), laws,
                                                scene.dem.skin * crystal.smallest_radius());

    const CurveRows          curve("em stress_strain.csv", {{"strain", "%.9g"},
                                                            {"stress_kPa", "%.9g"},
                                                            {"iterations", "%ld"},
                                                            {"residual", "%.4g"},
                                                            {"pair_fraction", "%.6g"},
                                                            {"zeta_small_mean", "%.6g"},
                                                            {"zeta_large_mean", "%.6g"},
                                                            {"converged", "%ld"},
                                                            {"stress_micro_kPa", "%.9g"},
                                                            {"energy_J", "%.9g"},
                                                            {"phase", "%s"}});
    std::string              rows = curve.header() + "\n";
    StructureRecorder        structure(scene.structure);
    std::vector<std::string> labels;
    Configuration            initial, unloaded;
    Progress                 progress("em " + scene.name);
    EmObserver               observer;
    observer.row = [&](const EmRow &r, const DemSystem &s) {
      const Configuration c    = s.configuration();
      const ShapeFactors  zeta = structure.record(c, s.walls(), r.strain, r.loading);
      rows += curve.row({r.strain, r.stress_kPa, r.iterations, r.residual, pair_fraction(c),
                         zeta.mean_small, zeta.mean_large, long(r.converged ? 1 : 0),
                         r.stress_micro_kPa, r.energy_J,
                         std::string(r.loading ? "loading" : "unloading")}) +
              "\n";
    };
    observer.snapshot = [&](const std::string &label, const DemSystem &s) {
      write_snapshot(out, label, snapshot_of(s.particles(), s.walls(), crystal.material), pictures);
      labels.push_back(label);
      if (label == "initial")
        initial = s.configuration();
      if (label == "unloaded")
        unloaded = s.configuration();
    };
    observer.progress = [&](double done, const EmRow &r) {
      char text[160];
      std::snprintf(text, sizeof text, "strain=%.4f iterations=%ld residual=%.2e", r.strain,
                    r.iterations, r.residual);
      progress.update(done, text);
    };
    const EmRunStats stats = keeping_partial_rows(out, rows, [&] {
      return run_quasi_static(system, scene.loading, scene.minimiser, observer);
    });
    if (pictures)
      write_snapshot_collection(out, labels);
    std::ostringstream timing;
    timing << "method: " << (scene.minimiser.method == MinimiserMethod::fire ? "fire" : "lbfgs")
           << (scene.minimiser.preconditioned ? " (preconditioned)" : "")
           << "\nincrements: " << stats.increments << "\niterations: " << stats.iterations
           << "\nunconverged: " << stats.unconverged << "\nwall_seconds: " << stats.wall_seconds
           << '\n';
    if (scene.loading.unload)
      timing << "reversibility_rms_per_lattice_constant: "
             << rms_displacement(unloaded, initial, crystal.lattice_constant) << '\n';
    write_file_atomically(out / "provenance.txt", scene.provenance(laws));
    write_file_atomically(out / "timing.txt", timing.str());
    write_file_atomically(out / "shape_factor.csv", structure.csv());
    write_file_atomically(out / "stress_strain.csv", rows);
    make_figures("em", out, pictures);
    if (!quiet) // the pipeline's stage lines say it there
      std::cout << "em: " << scene.name << " -> " << out.string() << "\n" << timing.str();
    return 0;
  }

  /// Stage em (pipeline/stages.registry).
  StageOutcome run_em_stage(const StageContext &context, const std::filesystem::path &folder)
  {
    run_em(context.scene, folder, context.pictures, true);
    return {};
  }

  /// Stage em-pair: the same minimisation with the pair law, beside a multi-contact run.
  StageOutcome run_em_pair_stage(const StageContext &context, const std::filesystem::path &folder)
  {
    run_em(with_pair_law(context.scene), folder, context.pictures, true);
    return {};
  }

  void add_em_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string scene, out;
      bool        no_pictures = false;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("em", "quasi-static compression by energy minimisation");
    cmd->add_option("scene", o->scene, "scene .prm file")->required();
    cmd->add_option("--out", o->out, "output folder (default: the scene's)");
    cmd->add_flag("--no-pictures", o->no_pictures, "CSV only: no VTU, PNG");
    cmd->callback([&action, o] {
      action = [o] {
        const Scene                 scene = read_scene(o->scene);
        const std::filesystem::path out =
            o->out.empty() ? scene.output.folder / "em" : std::filesystem::path(o->out);
        const OutputLock lock(out);
        return run_em(scene, out, !o->no_pictures, false);
      };
    });
  }
} // namespace softcrystal
