// The table stage (see table_stage.h).
#include "pipeline/table_stage.h"

#include "common/files.h"
#include "geometry/crystal.h"
#include "fem/contact_cell.h"
#include "pipeline/coupling_calibration.h"
#include "pipeline/figures.h"
#include "fit/contact_fit.h"

#include <deal.II/base/mpi.h>

#include <chrono>
#include <iomanip>
#include <map>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    namespace fs = std::filesystem;

    /// The FE cell a contact kind needs, and what identifies its curve.
    struct CellPlan
    {
      ContactCellSettings cell;
      std::string         label;          ///< file stem, e.g. rubber5.1-ptfe2.7
      std::string         hash;           ///< of every input that determines the curve
      std::string         similarity_key; ///< the same inputs made dimensionless
      std::string         note;           ///< e.g. the rigid counter-body and its error estimate
      bool                pair_from_wall = false; ///< identical disks served by the wall run
    };

    std::string solver_text(const ContactCellSettings &c)
    {
      std::ostringstream out;
      out << "plane " << to_string(c.plane) << " thickness " << exact_string(c.thickness)
          << " points " << c.points << " degree " << c.degree << " refinements " << c.refinements
          << " mesh " << exact_string(c.mesh.contact_size) << ' ' << exact_string(c.mesh.far_size)
          << ' ' << exact_string(c.mesh.grading) << " penalty " << exact_string(c.penalty_factor)
          << " tolerances " << exact_string(c.force_tolerance) << ' '
          << exact_string(c.penetration_tolerance) << ' ' << exact_string(c.newton_tolerance)
          << " master coarsening " << exact_string(c.master_mesh_coarsening);
      return out.str();
    }

    /// Canonical inputs: absolute (hash) or scaled by body 0's c1 and R
    /// (similarity key; thickness and plane stay, F is per that cylinder).
    std::string inputs_text(const ContactCellSettings &c, const bool dimensionless)
    {
      const double       force  = dimensionless ? c.body.c1 : 1.0;
      const double       length = dimensionless ? c.radius : 1.0;
      std::ostringstream out;
      out << "body c1 " << exact_string(c.body.c1 / force) << " K "
          << exact_string(c.body.bulk_modulus / force) << " R " << exact_string(c.radius / length);
      if (c.counter_body)
        out << " counter c1 " << exact_string(c.counter_body->c1 / force) << " K "
            << exact_string(c.counter_body->bulk_modulus / force) << " R "
            << exact_string(c.counter_radius / length);
      else
        out << " obstacle " << exact_string(c.obstacle.radius / length);
      out << " delta max " << exact_string(c.delta_max / length) << ' ' << solver_text(c);
      return out.str();
    }

    CellPlan plan_kind(const Scene &scene, const ContactKind &kind)
    {
      CellPlan            plan;
      ContactCellSettings c = scene.fe.cell;
      c.output_folder.clear();
      c.write_vtu           = false;
      const double fraction = scene.fe.delta_max_fraction;
      if (kind.material_a == "rigid" && (kind.is_wall() || kind.material_b == "rigid"))
        throw InputError("contact " + kind.label(), "two rigid bodies", "a deformable body");
      // Body 0 is the deformable (or softer) body; a rigid disk is an obstacle.
      const bool        a_rigid = kind.material_a == "rigid";
      const std::string first   = a_rigid ? kind.material_b : kind.material_a;
      const double      r0      = a_rigid ? kind.radius_b : kind.radius_a;
      c.body                    = scene.material(first);
      c.radius                  = r0;
      if (kind.is_wall())
        {
          plan.label = cell_body_label(first, r0) + "-wall";
        }
      else if (a_rigid || kind.material_b == "rigid")
        {
          c.obstacle.radius = a_rigid ? kind.radius_a : kind.radius_b;
          plan.label = cell_body_label(first, r0) + "-rigid" + short_string(c.obstacle.radius);
        }
      else if (kind.material_a == kind.material_b && kind.radius_a == kind.radius_b)
        {
          plan.pair_from_wall = true;
          plan.label          = cell_body_label(first, r0) + "-wall";
        }
      else
        {
          const Material &a = scene.material(kind.material_a), &b = scene.material(kind.material_b);
          const bool a_softer  = a.c1 < b.c1 || (a.c1 == b.c1 && kind.radius_a <= kind.radius_b);
          const Material &soft = a_softer ? a : b, &hard = a_softer ? b : a;
          const double    soft_r = a_softer ? kind.radius_a : kind.radius_b;
          const double    hard_r = a_softer ? kind.radius_b : kind.radius_a;
          c.body                 = soft;
          c.radius               = soft_r;
          if (taken_rigid(soft, hard, scene.fe.rigid_limit))
            {
              c.obstacle.radius = hard_r;
              plan.label = cell_body_label(soft.name, soft_r) + "-rigid" + short_string(hard_r);
              std::ostringstream note;
              note << hard.name << " taken rigid (est. force error 3 E_" << soft.name << "/E_"
                   << hard.name << " = " << std::setprecision(2)
                   << 100 * rigid_partner_error(soft, hard) << " %)";
              plan.note = note.str();
            }
          else
            {
              c.counter_body   = hard;
              c.counter_radius = hard_r;
              plan.label =
                  cell_body_label(soft.name, soft_r) + "-" + cell_body_label(hard.name, hard_r);
            }
        }
      c.delta_max         = default_delta_max(c, fraction);
      plan.cell           = c;
      plan.hash           = content_hash(inputs_text(c, false));
      plan.similarity_key = inputs_text(c, true) + (plan.pair_from_wall ? " pair" : "");
      return plan;
    }

    /// The hash in an FE row's source ("fe:<hash>;..."), or empty.
    std::string fe_hash(const ContactRow &row)
    {
      if (row.source.rfind("fe:", 0) != 0)
        return "";
      return row.source.substr(3, row.source.find(';') - 3);
    }

    ContactRow row_from_curve(const CellPlan &plan, const ContactKind &kind,
                              const ForceOverlapCurve &curve, const std::string &curve_name)
    {
      const ContactFit fit = fit_contact_law(curve);
      ContactRow       row;
      row.kind = plan.pair_from_wall ? ContactKind::wall(plan.cell.body.name, plan.cell.radius)
                                     : kind.normalised();
      row.law  = fit.law;
      row.delta_min_mm  = fit.delta_min_mm;
      row.delta_max_mm  = fit.delta_max_mm;
      row.rms_rel_error = fit.rms_rel_error;
      row.plane         = plan.cell.plane;
      row.thickness_mm  = plan.cell.thickness;
      if (plan.pair_from_wall)
        row = transformed_row(row, kind, 1.0, 2.0); // F_pair(d) = F_wall(d / 2)
      row.source = "fe:" + plan.hash + ";" + plan.label +
                   (plan.pair_from_wall ? ";pair from the wall run F_pair(d)=F_wall(d/2)" : "") +
                   (plan.note.empty() ? "" : ";" + plan.note) + ";curve=" + curve_name;
      return row;
    }

    struct ConvergenceRow
    {
      std::string         label;
      unsigned            level = 0, dofs = 0;
      double              seconds = 0;
      std::vector<double> force;
    };

    void write_convergence(const fs::path &file, const std::vector<ConvergenceRow> &rows,
                           const bool pictures)
    {
      std::ostringstream out;
      out << "cell,level,dofs,wall_s,force_1_N,force_2_N,force_3_N,rel_error_1,rel_error_2,"
             "rel_error_3\n";
      for (const auto &r : rows)
        {
          const ConvergenceRow *finest = nullptr; // same cell, highest level
          for (const auto &other : rows)
            if (other.label == r.label && (!finest || other.level > finest->level))
              finest = &other;
          out << r.label << ',' << r.level << ',' << r.dofs << ',' << exact_string(r.seconds);
          for (const double f : r.force)
            out << ',' << exact_string(f);
          for (std::size_t k = 0; k < r.force.size(); ++k)
            out << ',' << exact_string(std::abs(r.force[k] / finest->force[k] - 1));
          out << '\n';
        }
      write_file_atomically(file, out.str());
      make_figures("table-convergence", file, pictures);
    }
  } // namespace

  std::string cell_body_label(const std::string &material, const double radius)
  {
    return material + short_string(radius);
  }

  TableStageReport update_contact_table(const Scene &scene, const fs::path &table_file,
                                        const TableStageOptions &options)
  {
    const bool     root       = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    const Crystal  crystal    = build_crystal(scene.crystal);
    const auto     kinds      = contact_kinds_needed(crystal);
    const Plane    plane      = scene.contact.plane;
    const double   thickness  = scene.crystal.thickness;
    const fs::path curves_dir = table_file.parent_path() / (table_file.stem().string() + "-curves");
    TableStageReport report;
    ContactTable stored = fs::exists(table_file) ? ContactTable::read(table_file) : ContactTable();

    // Drop stale FE rows: their inputs changed (a material, the FE settings).
    ContactTable table;
    for (const auto &row : stored.rows())
      {
        const std::string hash  = fe_hash(row);
        bool              valid = hash.empty();
        if (!valid)
          try
            {
              valid = plan_kind(scene, row.kind).hash == hash;
            }
          catch (const InputError &) // a material this scene does not define: keep it
            {
              valid = true;
            }
        if (valid)
          table.add(row);
      }
    // The file is rewritten only when its rows change (a published table
    // keeps its comments; an unchanged table is not touched).
    bool       changed = table.rows().size() != stored.rows().size();
    const auto save    = [&]() {
      if (root && changed)
        table.write(table_file);
    };

    std::map<std::string, ForceOverlapCurve> curves; // by plan hash: one run per cell
    std::vector<ConvergenceRow>              convergence;
    for (const auto &kind : kinds)
      {
        const CellPlan plan = plan_kind(scene, kind);
        std::string    line = kind.label() + ": ";
        if (const auto row = table.find(kind, plane, thickness))
          {
            ++report.kept;
            report.lines.push_back(line + "in table (" + row->source + ")");
            continue;
          }
        // An exact rule from the rows there: lookup's rules, then material similarity.
        std::optional<ContactRow> served;
        try
          {
            ContactRow row = table.lookup(kind, plane, thickness);
            if (row.source.rfind("approx:", 0) != 0) // an estimate is not exact: compute instead
              served = row;
          }
        catch (const InputError &)
          {
          }
        if (!served)
          for (const auto &row : table.rows())
            {
              if (fe_hash(row).empty() || !row.fits(plane, thickness))
                continue;
              CellPlan other;
              try
                {
                  other = plan_kind(scene, row.kind);
                }
              catch (const InputError &)
                {
                  continue;
                }
              if (other.similarity_key != plan.similarity_key || other.hash == plan.hash)
                continue;
              const double m = plan.cell.body.c1 / other.cell.body.c1;
              const double s = plan.cell.radius / other.cell.radius;
              served         = transformed_row(row, kind, m * s, s);
              served->source = "fe:" + plan.hash + ";scaled from " + row.kind.label() +
                               " (similarity: c1 x" + short_string(m) + " R x" + short_string(s) +
                               ")";
              break;
            }
        if (served)
          {
            if (fe_hash(*served).empty()) // served by a lookup rule: stays a rule
              {
                ++report.kept;
                report.lines.push_back(line + "rule (" + served->source + ")");
                continue;
              }
            table.add_or_replace(*served);
            changed = true;
            save();
            ++report.derived;
            report.lines.push_back(line + "scaled (" + served->source + ")");
            continue;
          }

        // An FE run (once per distinct cell).
        const std::string curve_name = curves_dir.filename().string() + "/" + plan.label + ".csv";
        if (!curves.count(plan.hash))
          {
            ContactCellSettings cell  = plan.cell;
            const auto          start = std::chrono::steady_clock::now();
            const ContactCurve  curve = run_contact_cell(cell);
            report.fe_seconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            ++report.fe_runs;
            if (root)
              fs::create_directories(curves_dir);
            if (!curve.failure.empty())
              {
                const fs::path partial = curves_dir / (plan.label + ".partial.csv");
                if (root)
                  write_file_atomically(partial, curve_csv(curve.points));
                throw NumericalError("table: " + kind.label() + ": " + curve.failure +
                                     "; the curve so far is in " + partial.string());
              }
            const std::string csv = "# " + plan.label + " " + plan.note + " fe:" + plan.hash +
                                    "\n" + curve_csv(curve.points);
            if (root)
              write_file_atomically(curves_dir / (plan.label + ".csv"), csv);
            curves[plan.hash] = parse_curve(csv, curve_name);
          }
        const ContactRow row = row_from_curve(plan, kind, curves[plan.hash], curve_name);
        table.add_or_replace(row);
        changed = true;
        save(); // after each row: an interrupted stage keeps what it finished
        report.lines.push_back(line + "FE (" + row.source + ")");
      }

    if (options.convergence)
      {
        std::map<std::string, CellPlan> cells;
        // Only the cells whose FE rows serve this scene (not published rows).
        for (const auto &kind : kinds)
          if (kind.material_a != "rigid" &&
              table.lookup(kind, plane, thickness).source.find("fe:") != std::string::npos)
            {
              const CellPlan plan = plan_kind(scene, kind);
              cells.emplace(plan.label, plan);
            }
        for (const auto &[label, plan] : cells)
          for (const unsigned level : options.levels)
            {
              ContactCellSettings cell = plan.cell;
              cell.refinements         = level;
              cell.points              = 3;
              const ContactCurve curve = run_contact_cell(cell);
              if (!curve.failure.empty())
                throw NumericalError("table --convergence: " + label + ": " + curve.failure);
              ConvergenceRow r{label, level, curve.dofs, curve.wall_seconds, {}};
              for (const auto &p : curve.points)
                r.force.push_back(p.force_N);
              convergence.push_back(r);
            }
        if (root && !convergence.empty())
          write_convergence(table_file.parent_path() /
                                (table_file.stem().string() + "-convergence.csv"),
                            convergence, options.pictures);
      }
    save();
    MPI_Barrier(MPI_COMM_WORLD); // the next reader (any rank) sees this table
    if (scene.contact.model == ContactModel::multi_contact &&
        scene.contact.coupling_saturation_from_fe)
      {
        const auto                start = std::chrono::steady_clock::now();
        unsigned                  runs  = 0;
        const CouplingCalibration c     = update_coupling_calibration(scene, table_file, runs);
        if (runs > 0)
          report.fe_seconds +=
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        report.fe_runs += runs;
        const bool at_bound = c.beta >= 0.999 * CouplingFitOptions().beta_max;
        report.lines.push_back(
            "coupling saturation: beta = " + short_string(c.beta) +
            (at_bound ? " (its upper bound: the cells ask for no saturation)" : "") + " " +
            (c.fitted_now ? "fitted to " + std::to_string(c.errors.size() - 1) + " FE cells (" +
                                std::to_string(runs) + " run now)"
                          : std::string("kept")) +
            " (rms " + short_string(100 * c.errors.front().rms_rel_error) + " %, max " +
            short_string(100 * c.errors.front().max_rel_error) + " %; " +
            coupling_calibration_file(table_file).filename().string() + ")");
      }
    report.table = table;
    return report;
  }
} // namespace softcrystal
