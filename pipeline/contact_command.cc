// `softcrystal contact --body MATERIAL:RADIUS (--wall | --body MATERIAL:RADIUS | --body rigid:RADIUS)`:
// one FE force-overlap curve (fem/contact_cell.h) and its fit.
// `softcrystal contact --body MATERIAL:RADIUS --indenter (rigid:R | wall | MATERIAL:R)[,...]
// --angles A,B,... [--held A,...]`: the multi-contact cell
// (fem/multi_contact_cell.h), one disk pressed by indenters at those
// angles [degrees] (rigid disks, walls or deformable disks of a library
// material), a force per indenter.
//
// Writes DIR/curve.csv (overlap_mm,force_N,... loading branch; the fit and
// the table read it; the multi-contact cell: overlap_mm,force_<angle>_N per
// indenter,pin_force_N,...), DIR/unload.csv with --unload, DIR/fit.txt (the
// multi-contact cell: DIR/summary.txt), DIR/timing.txt, DIR/cell.pvd + VTU
// pieces (ParaView) and DIR/mesh.msh.  A run that fails after its step cuts
// writes DIR/curve.partial.csv (never curve.csv) and exits 1 with the
// reason.  Works under mpirun: rank 0 writes the files.
#include "pipeline/commands.h"
#include "pipeline/options.h"
#include "common/files.h"
#include "fem/contact_cell.h"
#include "fem/multi_contact_cell.h"
#include "fit/contact_fit.h"
#include "pipeline/progress.h"
#include "pipeline/scene.h"

#include <deal.II/base/mpi.h>

#include <iomanip>
#include <map>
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

    /// Angles in degrees, comma separated, as rad.
    std::vector<double> parse_angles(const std::string &text, const std::string &option)
    {
      std::vector<double> angles;
      for (const std::string &field : split_csv_line(text))
        {
          const double degrees = parse_double(trim(field), option + " " + text, "angle");
          if (!std::isfinite(degrees) || degrees < -360 || degrees > 360)
            throw InputError(option + " " + text, "angle " + trim(field),
                             "degrees from -360 to 360");
          angles.push_back(degrees * M_PI / 180);
        }
      if (angles.empty())
        throw InputError(option, "no angle", "degrees, comma separated, e.g. 0,90,180,270");
      return angles;
    }

    /// The material library of --materials (default scenes/materials.prm)
    /// and a lookup that names it in its error.
    struct MaterialLibrary
    {
      std::filesystem::path           file;
      std::map<std::string, Material> materials;

      explicit MaterialLibrary(const std::string &option)
        : file(option.empty()
                   ? std::filesystem::path(SOFTCRYSTAL_SOURCE_DIR) / "scenes" / "materials.prm"
                   : std::filesystem::path(option))
        , materials(read_material_library(file))
      {
      }
      Material named(const std::string &name, const std::string &option = "--body") const
      {
        return find_material(materials, name,
                             option + " " + name + " (materials " + file.string() + ")");
      }
    };

    /// The progress line of either cell at a converged overlap.
    void report_overlap(Progress &progress, const double fraction, const double overlap,
                        const double force, const unsigned newton_iterations)
    {
      std::ostringstream text;
      text << "overlap " << std::setprecision(4) << overlap << " mm, force " << force
           << " N, Newton " << newton_iterations;
      progress.update(fraction, text.str());
    }

    /// Rank 0 after either cell: its timing, and on failure the curve so
    /// far as curve.partial.csv (never curve.csv) with the one-line error.
    void write_timing_or_fail(const std::filesystem::path &folder, const std::string &timing,
                              const std::string &failure, const std::string &partial_csv)
    {
      write_file_atomically(folder / "timing.txt", timing);
      if (failure.empty())
        return;
      write_file_atomically(folder / "curve.partial.csv", partial_csv);
      throw NumericalError(failure + "; the curve so far is in " +
                           (folder / "curve.partial.csv").string());
    }

    struct MultiContactOptions
    {
      std::string indenter, angles, held;
      double      rim_size = 0.1;
    };

    /// The multi-contact cell of `contact --angles`: the settings from the
    /// options, the run, and its files.
    int run_multi_contact(const MultiContactOptions &o, const BodySpec &body,
                          const MaterialLibrary &library, MultiContactCellSettings cell,
                          const std::optional<double> delta_max, const std::string &plane,
                          const std::string &out)
    {
      const Material material = library.named(body.material);
      // One indenter kind for all angles, or one per angle (a disk at a
      // wall with neighbours: wall,rigid:2.7,rigid:2.7).
      const std::vector<double> angles = parse_angles(o.angles, "--angles");
      std::vector<std::string>  kinds;
      for (std::size_t start = 0;;)
        {
          const std::size_t comma = o.indenter.find(',', start);
          kinds.push_back(o.indenter.substr(start, comma - start));
          if (comma == std::string::npos)
            break;
          start = comma + 1;
        }
      if (kinds.size() != 1 && kinds.size() != angles.size())
        throw InputError("--indenter " + o.indenter,
                         std::to_string(kinds.size()) + " indenters for " +
                             std::to_string(angles.size()) + " angles",
                         "one kind for all angles, or one per angle of --angles " + o.angles);
      std::vector<Indenter>    shapes;
      std::vector<std::string> names;
      for (const std::string &kind : kinds)
        {
          Indenter    shape;
          std::string name = "wall";
          if (kind != "wall")
            {
              const BodySpec indenter = parse_body(kind);
              shape.shape.radius      = indenter.radius;
              if (indenter.material != "rigid")
                shape.material = library.named(indenter.material, "--indenter");
              name = indenter.material + short_string(indenter.radius);
            }
          shapes.push_back(shape);
          names.push_back(name);
        }
      std::string indenter_name = names.front();
      for (std::size_t k = 1; k < names.size(); ++k)
        indenter_name += "," + names[k];
      const std::vector<double> held =
          o.held.empty() ? std::vector<double>() : parse_angles(o.held, "--held");
      for (std::size_t k = 0; k < angles.size(); ++k)
        {
          cell.indenters.push_back(shapes[kinds.size() == 1 ? 0 : k]);
          cell.indenters.back().angle = angles[k];
        }
      for (const double angle : held)
        {
          const auto it = std::find_if(
              cell.indenters.begin(), cell.indenters.end(), [angle](const Indenter &k) {
                return std::abs(std::remainder(k.angle - angle, 2 * M_PI)) < 1e-9;
              });
          if (it == cell.indenters.end())
            throw InputError("--held " + o.held,
                             "angle " + short_string(angle * 180 / M_PI) + " is no indenter's",
                             "angles listed in --angles " + o.angles);
          it->held = true;
        }
      cell.body               = material;
      cell.radius             = body.radius;
      cell.plane              = plane_from_string(plane, "--plane");
      cell.delta_max          = delta_max ? *delta_max : 0.2 * body.radius;
      cell.mesh.boundary_size = o.rim_size;
      if (!(cell.mesh.contact_size <= o.rim_size && o.rim_size <= cell.mesh.centre_size))
        throw InputError("--rim-size", short_string(o.rim_size),
                         "between --contact-size (" + short_string(cell.mesh.contact_size) +
                             ") and --far-size (" + short_string(cell.mesh.centre_size) + ")");
      const std::filesystem::path folder =
          out.empty()
              ? std::filesystem::path("contact-" + body.material + short_string(body.radius) + "-" +
                                      (names.size() == 1 ? indenter_name : std::string("mixed")) +
                                      "-x" + std::to_string(cell.indenters.size()))
              : std::filesystem::path(out);
      cell.output_folder = folder;

      Progress                progress("contact");
      const MultiContactCurve curve = run_multi_contact_cell(cell, [&](const MultiContactPoint &p,
                                                                       double fraction) {
        report_overlap(progress, fraction, p.overlap_mm, p.force_N.front(), p.newton_iterations);
      });
      if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
        return curve.failure.empty() ? 0 : 1;
      write_timing_or_fail(folder, curve.timing, curve.failure,
                           curve.failure.empty() ? std::string()
                                                 : multi_contact_csv(cell, curve.points));
      for (const MultiContactPoint &p : curve.points)
        for (const double f : p.force_N)
          if (!std::isfinite(f) || !(f >= -1e-9 * std::abs(p.force_N.front()) - 1e-12))
            throw NumericalError("multi-contact cell: indenter force " + short_string(f) +
                                 " N at overlap " + short_string(p.overlap_mm) +
                                 " mm (a contact force pulls or is not finite)");
      write_file_atomically(folder / "curve.csv", multi_contact_csv(cell, curve.points));
      std::ostringstream summary;
      summary << "body=" << material.name << ":" << short_string(body.radius)
              << " indenter=" << indenter_name << " angles=" << o.angles
              << " held=" << (o.held.empty() ? "none" : o.held);
      // A much stiffer deformable indenter ran as a rigid disk (the table's rule).
      std::string taken_rigid;
      for (const unsigned k : curve.taken_rigid)
        taken_rigid += (taken_rigid.empty() ? "" : ",") + indenter_label(cell.indenters[k]);
      summary << " taken_rigid=" << (taken_rigid.empty() ? "none" : taken_rigid)
              << " plane=" << plane << " thickness_mm=" << short_string(cell.thickness)
              << " dofs=" << curve.dofs << " cells=" << curve.cells
              << " ranks=" << dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD)
              << " seconds=" << short_string(curve.wall_seconds) << '\n';
      write_file_atomically(folder / "summary.txt", summary.str());
      std::cout << summary.str() << "curve: " << (folder / "curve.csv").string() << '\n';
      return 0;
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
      MultiContactOptions      multi;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("contact", "one FE force-overlap curve and its fit");
    cmd->add_option("--body", o->bodies,
                    "MATERIAL:RADIUS [mm] (twice for a pair; rigid:R is rigid)")
        ->required();
    cmd->add_flag("--wall", o->wall, "against the rigid frictionless wall");
    cmd->add_option(
        "--indenter", o->multi.indenter,
        "rigid:RADIUS, wall or MATERIAL:RADIUS (a deformable disk): the indenters of the "
        "multi-contact cell (with --angles), one for all angles or one per angle "
        "(wall,rigid:2.7,...)");
    cmd->add_option(
        "--angles", o->multi.angles,
        "A,B,... [degrees]: one disk pressed by an indenter at each angle (multi-contact "
        "cell; force_<angle>_N per indenter)");
    cmd->add_option("--held", o->multi.held,
                    "A,... [degrees]: these indenters stay at overlap 0 (multi-contact cell)");
    cmd->add_option("--rim-size", o->multi.rim_size,
                    "multi-contact cell: element size on the rim away from the indenters / R "
                    "(default 0.1)")
        ->check(finite_number(0, true, 1));
    cmd->add_option("--plane", o->plane, "stress (default) or strain")
        ->check(CLI::IsMember({"stress", "strain"}));
    cmd->add_option("--thickness", o->thickness, "cylinder length [mm] (default 9)")
        ->check(positive_number());
    cmd->add_option("--delta-max", o->delta_max,
                    "largest overlap [mm] (default 0.3 R of the deforming body; like pair: 0.6 "
                    "R_min; with --angles: 0.2 R)")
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
        if (!o->multi.angles.empty() || !o->multi.indenter.empty() || !o->multi.held.empty())
          {
            if (o->multi.angles.empty() || o->multi.indenter.empty())
              throw InputError("contact", "--indenter, --angles or --held alone",
                               "--indenter rigid:R|wall|MATERIAL:R with --angles A,B,... (and "
                               "--held)");
            if (bodies.size() != 1 || o->wall || o->unload)
              throw InputError("contact --angles",
                               bodies.size() != 1 ? "a second --body"
                                                  : (o->wall ? "--wall" : "--unload"),
                               "one --body and the --indenter (loading only)");
            if (bodies[0].material == "rigid")
              throw InputError("--body rigid", "the body is rigid", "a deformable body");
            const MaterialLibrary    library(o->materials);
            MultiContactCellSettings cell;
            cell.thickness         = o->thickness;
            cell.points            = o->cell.points;
            cell.degree            = o->cell.degree;
            cell.refinements       = o->cell.refinements;
            cell.mesh.contact_size = o->cell.mesh.contact_size;
            cell.mesh.centre_size  = o->cell.mesh.far_size;
            cell.mesh.grading      = o->cell.mesh.grading;
            cell.penalty_factor    = o->cell.penalty_factor;
            cell.force_tolerance   = o->cell.force_tolerance;
            cell.max_newton        = o->cell.max_newton;
            cell.max_step_cuts     = o->cell.max_step_cuts;
            cell.write_vtu         = !o->no_vtu;
            return run_multi_contact(o->multi, bodies[0], library, cell, o->delta_max, o->plane,
                                     o->out);
          }
        if (bodies.size() > 2)
          throw InputError("--body", std::to_string(bodies.size()) + " bodies", "one or two");
        if (o->wall == (bodies.size() == 2))
          throw InputError("contact", o->wall ? "--wall with two bodies" : "one body and no --wall",
                           "--body M:R --wall, or --body M:R --body M:R");
        if (bodies[0].material == "rigid")
          throw InputError("--body rigid", "the first body is rigid",
                           "a deformable first body (rigid:R as the second)");
        ContactCellSettings   cell = o->cell;
        const MaterialLibrary library(o->materials);
        std::string           counter = "wall";
        if (bodies.size() == 2 && bodies[1].material == "rigid")
          {
            cell.obstacle.radius = bodies[1].radius;
            counter              = "rigid" + short_string(bodies[1].radius);
          }
        else if (bodies.size() == 2)
          {
            cell.counter_body   = library.named(bodies[1].material);
            cell.counter_radius = bodies[1].radius;
            counter             = bodies[1].material + short_string(bodies[1].radius);
          }
        cell.body      = library.named(bodies[0].material);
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
              report_overlap(progress, fraction, p.overlap_mm, p.force_N, p.newton_iterations);
            });
        if (!root)
          return curve.failure.empty() ? 0 : 1;
        write_timing_or_fail(folder, curve.timing, curve.failure,
                             curve.failure.empty() ? std::string() : curve_csv(curve.points));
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
