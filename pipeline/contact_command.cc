// `softcrystal contact --body MATERIAL:RADIUS (--wall | --body MATERIAL:RADIUS | --body rigid:RADIUS)`:
// one FE force-overlap curve (fem/contact_cell.h) and its fit.
//
// Writes DIR/curve.csv (overlap_mm,force_N,... loading branch; the fit and
// the table read it), DIR/unload.csv with --unload, DIR/fit.txt, DIR/timing.txt,
// DIR/cell.pvd + VTU pieces (ParaView) and DIR/mesh.msh.  A run that fails
// after its step cuts writes DIR/curve.partial.csv (never curve.csv) and
// exits 1 with the reason.  Works under mpirun: rank 0 writes the files.
#include "pipeline/commands.h"
#include "pipeline/options.h"
#include "common/files.h"
#include "fem/contact_cell.h"
#include "fit/contact_fit.h"
#include "pipeline/progress.h"
#include "pipeline/scene.h"

#include <deal.II/base/mpi.h>

#include <iomanip>
#include <iostream>

namespace softcrystal
{
  namespace
  {
    struct BodySpec
    {
      std::string material;
      double      radius = 0;
    };

    BodySpec parse_body(const std::string &text)
    {
      const auto        colon   = text.find(':');
      const std::string allowed = "MATERIAL:RADIUS_MM, e.g. rubber:5 or rigid:5";
      if (colon == std::string::npos || colon == 0)
        throw InputError("--body " + text, "no MATERIAL:RADIUS", allowed);
      BodySpec body;
      body.material = text.substr(0, colon);
      body.radius   = parse_double(text.substr(colon + 1), "--body " + text, "radius");
      if (!(body.radius > 0) || !std::isfinite(body.radius))
        throw InputError("--body " + text, "radius = " + text.substr(colon + 1), "> 0 mm");
      return body;
    }
  } // namespace

  void add_contact_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::vector<std::string> bodies;
      bool                     wall = false, unload = false, no_vtu = false;
      std::string              plane     = "stress", out, materials;
      double                   thickness = 9;
      std::optional<double>    delta_max;
      ContactCellSettings      cell;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("contact", "one FE force-overlap curve and its fit");
    cmd->add_option("--body", o->bodies,
                    "MATERIAL:RADIUS [mm] (twice for a pair; rigid:R is rigid)")
        ->required();
    cmd->add_flag("--wall", o->wall, "against the rigid frictionless wall");
    cmd->add_option("--plane", o->plane, "stress (default) or strain")
        ->check(CLI::IsMember({"stress", "strain"}));
    cmd->add_option("--thickness", o->thickness, "cylinder length [mm] (default 9)")
        ->check(positive_number());
    cmd->add_option(
           "--delta-max", o->delta_max,
           "largest overlap [mm] (default 0.3 R of the deforming body; like pair: 0.6 R_min)")
        ->check(positive_number());
    cmd->add_option("--points", o->cell.points, "overlaps reported (default 30)")
        ->check(at_least(4));
    cmd->add_flag("--unload", o->unload, "unload back to zero too (unload.csv)");
    cmd->add_option("--degree", o->cell.degree, "displacement degree (default 2)")
        ->check(finite_number(1, false, 4));
    cmd->add_option("--refinements", o->cell.refinements, "global refinements of the mesh")
        ->check(finite_number(0, false, 4));
    cmd->add_option("--contact-size", o->cell.mesh.contact_size,
                    "element size at the contact point / R (default 0.05)")
        ->check(finite_number(0, true, 1));
    cmd->add_option("--far-size", o->cell.mesh.far_size,
                    "element size far from it / R (default 0.25)")
        ->check(finite_number(0, true, 2));
    cmd->add_option("--grading", o->cell.mesh.grading, "distance / R over which the size grows")
        ->check(positive_number());
    cmd->add_option("--penalty-factor", o->cell.penalty_factor,
                    "penalty = factor E / h (default 20; results do not depend on it)")
        ->check(positive_number());
    cmd->add_option("--force-tolerance", o->cell.force_tolerance,
                    "augmented-Lagrangian stop: relative force change (default 1e-6)")
        ->check(finite_number(0, true, 0.1));
    cmd->add_option("--max-newton", o->cell.max_newton, "Newton iterations per solve (default 25)")
        ->check(at_least(1));
    cmd->add_option("--max-step-cuts", o->cell.max_step_cuts,
                    "halvings of a load step before the run fails (default 12)")
        ->check(finite_number(0, false, 40));
    cmd->add_flag("--no-vtu", o->no_vtu, "skip the VTU/PVD output");
    cmd->add_option("--materials", o->materials, "material library (default scenes/materials.prm)");
    cmd->add_option("--out", o->out, "output folder (default contact-<body>-<counter-body>)");
    cmd->callback([&action, o] {
      action = [o] {
        const MPI_Comm        comm = MPI_COMM_WORLD;
        const bool            root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
        std::vector<BodySpec> bodies;
        for (const auto &text : o->bodies)
          bodies.push_back(parse_body(text));
        if (bodies.size() > 2)
          throw InputError("--body", std::to_string(bodies.size()) + " bodies", "one or two");
        if (o->wall == (bodies.size() == 2))
          throw InputError("contact", o->wall ? "--wall with two bodies" : "one body and no --wall",
                           "--body M:R --wall, or --body M:R --body M:R");
        if (bodies[0].material == "rigid")
          throw InputError("--body rigid", "the first body is rigid",
                           "a deformable first body (rigid:R as the second)");
        ContactCellSettings         cell = o->cell;
        const std::filesystem::path library =
            o->materials.empty()
                ? std::filesystem::path(SOFTCRYSTAL_SOURCE_DIR) / "scenes" / "materials.prm"
                : std::filesystem::path(o->materials);
        const auto materials      = read_material_library(library);
        const auto material_named = [&](const std::string &name) {
          return find_material(materials, name,
                               "--body " + name + " (materials " + library.string() + ")");
        };
        std::string counter = "wall";
        if (bodies.size() == 2 && bodies[1].material == "rigid")
          {
            cell.obstacle.radius = bodies[1].radius;
            counter              = "rigid" + short_string(bodies[1].radius);
          }
        else if (bodies.size() == 2)
          {
            cell.counter_body   = material_named(bodies[1].material);
            cell.counter_radius = bodies[1].radius;
            counter             = bodies[1].material + short_string(bodies[1].radius);
          }
        cell.body      = material_named(bodies[0].material);
        cell.radius    = bodies[0].radius;
        cell.plane     = plane_from_string(o->plane, "--plane");
        cell.thickness = o->thickness;
        cell.delta_max = o->delta_max ? *o->delta_max : default_delta_max(cell, 0.3);
        cell.unload    = o->unload;
        cell.write_vtu = !o->no_vtu;
        const std::filesystem::path folder =
            o->out.empty() ? std::filesystem::path("contact-" + bodies[0].material +
                                                   short_string(cell.radius) + "-" + counter)
                           : std::filesystem::path(o->out);
        cell.output_folder = folder;

        Progress           progress("contact");
        const ContactCurve curve =
            run_contact_cell(cell, [&](const ContactCurvePoint &p, double fraction) {
              std::ostringstream text;
              text << "overlap " << std::setprecision(4) << p.overlap_mm << " mm, force "
                   << p.force_N << " N, Newton " << p.newton_iterations;
              progress.update(fraction, text.str());
            });
        if (!root)
          return curve.failure.empty() ? 0 : 1;
        write_file_atomically(folder / "timing.txt", curve.timing);
        if (!curve.failure.empty())
          {
            write_file_atomically(folder / "curve.partial.csv", curve_csv(curve.points));
            throw NumericalError(curve.failure + "; the curve so far is in " +
                                 (folder / "curve.partial.csv").string());
          }
        if (cell.unload)
          write_file_atomically(folder / "unload.csv", curve_csv(curve.unloading));
        const std::string csv = curve_csv(curve.points);
        write_file_atomically(folder / "curve.csv", csv);
        std::string fit_line;
        try
          {
            fit_line =
                summary_line(fit_contact_law(parse_curve(csv, (folder / "curve.csv").string())));
          }
        catch (const InputError &error) // too few points: the curve stands alone
          {
            fit_line = std::string("fit skipped: ") + error.what();
          }
        std::ostringstream summary;
        summary << "body=" << cell.body.name << ":" << short_string(cell.radius)
                << " counter=" << counter << " plane=" << o->plane
                << " thickness_mm=" << short_string(cell.thickness) << " dofs=" << curve.dofs
                << " cells=" << curve.cells
                << " ranks=" << dealii::Utilities::MPI::n_mpi_processes(comm)
                << " seconds=" << short_string(curve.wall_seconds) << '\n'
                << fit_line << '\n';
        write_file_atomically(folder / "fit.txt", summary.str());
        std::cout << summary.str() << "curve: " << (folder / "curve.csv").string() << '\n';
        return 0;
      };
    });
  }
} // namespace softcrystal
