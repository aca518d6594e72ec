// The coupling calibration (see coupling_calibration.h).
#include "pipeline/coupling_calibration.h"

#include "common/errors.h"
#include "common/files.h"
#include "common/material.h"
#include "fit/contact_fit.h"
#include "fit/curve.h"
#include "geometry/crystal.h"
#include "pipeline/scene.h"
#include "pipeline/table_stage.h"

#include <deal.II/base/mpi.h>

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    namespace fs = std::filesystem;

    constexpr const char *schema = "# softcrystal coupling calibration, schema 1";

    /// Every input of a cell's curves, as text (hashed).
    std::string cell_text(const MultiContactCellSettings &c)
    {
      std::ostringstream out;
      const auto         material = [&](const Material &m) {
        out << m.name << " c1 " << exact_string(m.c1) << " K " << exact_string(m.bulk_modulus)
            << ' ';
      };
      material(c.body);
      out << "R " << exact_string(c.radius) << " indenters";
      for (const Indenter &k : c.indenters)
        {
          out << ' ' << exact_string(k.angle) << ':' << exact_string(k.shape.radius);
          if (k.material)
            material(*k.material);
        }
      out << " plane " << to_string(c.plane) << " t " << exact_string(c.thickness) << " delta max "
          << exact_string(c.delta_max) << " points " << c.points << " degree " << c.degree
          << " mesh " << exact_string(c.mesh.boundary_size) << ' '
          << exact_string(c.mesh.centre_size) << ' ' << exact_string(c.mesh.contact_size) << ' '
          << exact_string(c.mesh.grading) << " refinement "
          << exact_string(c.indenter_mesh_refinement) << ' ' << c.refinements << " rigid limit "
          << exact_string(c.rigid_indenter_limit) << " penalty " << exact_string(c.penalty_factor)
          << " tolerances " << exact_string(c.force_tolerance) << ' '
          << exact_string(c.penetration_tolerance) << ' ' << exact_string(c.newton_tolerance);
      return out.str();
    }

    /// The model of a cell's disk: its compliance and the scene's coupling.
    MultiContactSettings disk_model(const Scene &scene, const Material &material,
                                    const double radius)
    {
      MultiContactSettings model;
      model.enabled   = true;
      model.disk      = {DiskCompliance::of(material, scene.contact.plane),
                         DiskCompliance::of(material, scene.contact.plane)};
      model.thickness = scene.crystal.thickness;
      model.kappa     = scene.contact.kappa;
      model.frame     = scene.contact.kernel_frame;
      model.radius    = {radius, radius};
      return model;
    }

    /// The forces of column `column` of a multi-contact curve (its CSV text).
    std::vector<double> column_of(const CsvRows &csv, const std::string &column,
                                  const std::string &where)
    {
      const long at = csv.column(column);
      if (at < 0)
        throw InputError(where, "no column " + column, "a multi-contact cell curve");
      std::vector<double> values;
      for (const CsvRows::Row &row : csv.rows)
        values.push_back(parse_double(row.fields[std::size_t(at)], row.where, column));
      return values;
    }

    /// The curve of one cell: from its file while the hash there holds,
    /// else the FE run (written by rank 0, with its hash).
    CsvRows cell_curve(const MultiContactCellSettings &cell, const fs::path &file,
                       const std::string &hash, unsigned &fe_runs)
    {
      const std::string header = "# " + file.stem().string() + " fe:" + hash + "\n";
      if (fs::exists(file))
        {
          const std::string text = read_file(file);
          if (text.rfind(header, 0) == 0)
            return parse_csv(text, file.string());
        }
      const MultiContactCurve curve = run_multi_contact_cell(cell);
      ++fe_runs;
      const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
      if (!curve.failure.empty())
        {
          const fs::path partial = file.parent_path() / (file.stem().string() + ".partial.csv");
          if (root)
            write_file_atomically(partial, multi_contact_csv(cell, curve.points));
          throw NumericalError("coupling calibration: cell " + file.stem().string() + ": " +
                               curve.failure + "; the curve so far is in " + partial.string());
        }
      const std::string text = header + multi_contact_csv(cell, curve.points);
      if (root)
        write_file_atomically(file, text);
      return parse_csv(text, file.string());
    }

    struct FitData
    {
      const std::vector<CouplingFitCell> *cells;
      unsigned                            evaluations = 0;
    };

    /// Sum of squared relative errors of every cell at beta = exp(x);
    /// where the model has no solution, a large value (the search moves on).
    double squared_error(const std::vector<CouplingFitCell> &cells, const double beta,
                         std::vector<CouplingFitError> *errors)
    {
      double total = 0;
      for (const CouplingFitCell &cell : cells)
        {
          const std::vector<double> model = coupled_four_forces(cell, beta);
          CouplingFitError          e{cell.label};
          double                    sum = 0;
          for (std::size_t i = 0; i < model.size(); ++i)
            {
              const double relative = model[i] / cell.four_force[i] - 1;
              sum += relative * relative;
              e.max_rel_error = std::max(e.max_rel_error, std::abs(relative));
              ++e.points;
            }
          e.rms_rel_error = std::sqrt(sum / std::max(1u, e.points));
          total += sum;
          if (errors)
            errors->push_back(e);
        }
      return total;
    }

    double objective(unsigned, const double *x, double *, void *data)
    {
      auto &fit = *static_cast<FitData *>(data);
      ++fit.evaluations;
      try
        {
          return squared_error(*fit.cells, std::exp(x[0]), nullptr);
        }
      catch (const NumericalError &)
        {
          return 1e30;
        }
    }

    void optimise(nlopt::opt &optimiser, std::vector<double> &x, double &best)
    {
      try
        {
          optimiser.optimize(x, best);
        }
      catch (const nlopt::roundoff_limited &)
        {
          // At the round-off floor: x is as good as it gets.
        }
    }
  } // namespace

  std::vector<double> coupled_four_forces(const CouplingFitCell &cell, const double beta)
  {
    MultiContactSettings settings = cell.model;
    settings.saturation           = beta;
    MultiContactSolver  solver(settings);
    std::vector<double> forces;
    for (const double overlap : cell.overlap)
      {
        solver.begin();
        for (int k = 0; k < 4; ++k) // indenters: rigid for the model (their other load mirrors)
          solver.add(0, -1 - k, overlap, k * M_PI / 2, &cell.law);
        solver.solve({0});
        double sum = 0;
        for (std::size_t k = 0; k < solver.size(); ++k)
          sum += solver.response(k).force;
        forces.push_back(sum / double(solver.size()));
      }
    return forces;
  }

  CouplingCalibration fit_coupling_saturation(const std::vector<CouplingFitCell> &cells,
                                              const CouplingFitOptions           &options)
  {
    if (cells.empty())
      throw InputError("coupling calibration", "no cell", "at least one FE multi-contact cell");
    for (const CouplingFitCell &cell : cells)
      if (cell.overlap.size() < 3 || cell.overlap.size() != cell.four_force.size() ||
          !std::all_of(cell.four_force.begin(), cell.four_force.end(),
                       [](const double f) { return std::isfinite(f) && f > 0; }))
        throw InputError("coupling calibration: cell " + cell.label,
                         std::to_string(cell.four_force.size()) + " forces",
                         "at least 3 finite, positive four-indenter forces");
    FitData             data{&cells};
    std::vector<double> x{0.5 * (std::log(options.beta_min) + std::log(options.beta_max))};
    double              best = 0;
    {
      nlopt::opt global(nlopt::GN_DIRECT_L, 1);
      global.set_lower_bounds(std::log(options.beta_min));
      global.set_upper_bounds(std::log(options.beta_max));
      global.set_min_objective(objective, &data);
      global.set_maxeval(120);
      global.set_xtol_abs(1e-4);
      optimise(global, x, best);
    }
    x[0] = std::clamp(x[0], std::log(options.beta_min), std::log(options.beta_max));
    {
      nlopt::opt local(nlopt::LN_NELDERMEAD, 1);
      local.set_lower_bounds(std::log(options.beta_min));
      local.set_upper_bounds(std::log(options.beta_max));
      local.set_min_objective(objective, &data);
      local.set_xtol_rel(1e-10);
      local.set_maxeval(400);
      local.set_initial_step(0.05);
      optimise(local, x, best);
    }
    CouplingCalibration result;
    result.beta        = std::exp(x[0]);
    result.evaluations = data.evaluations;
    std::vector<CouplingFitError> per_cell;
    const double                  total = squared_error(cells, result.beta, &per_cell);
    CouplingFitError              all{"all"};
    for (const CouplingFitError &e : per_cell)
      {
        all.points += e.points;
        all.max_rel_error = std::max(all.max_rel_error, e.max_rel_error);
      }
    all.rms_rel_error = std::sqrt(total / all.points);
    result.errors.push_back(all);
    result.errors.insert(result.errors.end(), per_cell.begin(), per_cell.end());
    if (!std::isfinite(result.beta) || !(all.rms_rel_error <= options.max_rms_rel_error))
      throw NumericalError("coupling calibration: the saturated coupling fits the FE cells "
                           "within " +
                           short_string(100 * all.rms_rel_error) + " % rms at best (beta " +
                           short_string(result.beta) +
                           "; allowed: " + short_string(100 * options.max_rms_rel_error) + " %)");
    return result;
  }

  std::vector<CouplingCellPlan> coupling_cell_plans(const Scene &scene)
  {
    const Crystal                           crystal = build_crystal(scene.crystal);
    const FeContactSettings                &fe      = scene.fe;
    std::map<std::string, CouplingCellPlan> plans;
    // The table's rule, and the disks that deform enough to calibrate on:
    // not a species the rule takes rigid against the other one.
    const auto rigid = [&](const std::string &hard, const std::string &soft) {
      return hard != "rigid" && soft != "rigid" &&
             taken_rigid(scene.material(soft), scene.material(hard), fe.rigid_limit);
    };
    const auto calibrated = [&](const std::string &material) {
      for (int s = 0; s < 2; ++s)
        if (rigid(material, scene.species_material(s).name))
          return false;
      return material != "rigid";
    };
    for (const ContactKind &kind : contact_kinds_needed(crystal))
      for (int side = 0; side < 2; ++side)
        {
          if (kind.is_wall() && side == 1)
            continue;
          const std::string &disk         = side == 0 ? kind.material_a : kind.material_b;
          const double       radius       = side == 0 ? kind.radius_a : kind.radius_b;
          const std::string &other        = side == 0 ? kind.material_b : kind.material_a;
          const double       other_radius = side == 0 ? kind.radius_b : kind.radius_a;
          if (!calibrated(disk))
            continue;
          const Material          &body = scene.material(disk);
          MultiContactCellSettings cell;
          cell.body                 = body;
          cell.radius               = radius;
          cell.plane                = scene.contact.plane;
          cell.thickness            = crystal.thickness;
          cell.delta_max            = fe.coupling_delta_max * radius;
          cell.points               = fe.coupling_points;
          cell.degree               = fe.cell.degree;
          cell.refinements          = fe.cell.refinements;
          cell.mesh.contact_size    = fe.coupling_contact_size;
          cell.mesh.boundary_size   = fe.coupling_rim_size;
          cell.mesh.centre_size     = fe.cell.mesh.far_size;
          cell.mesh.grading         = fe.cell.mesh.grading;
          cell.penalty_factor       = fe.cell.penalty_factor;
          cell.rigid_indenter_limit = fe.rigid_limit;
          cell.write_vtu            = false;
          Indenter    indenter;
          std::string label = cell_body_label(disk, radius) + "-wall";
          if (!kind.is_wall())
            {
              indenter.shape.radius = other_radius;
              if (other == "rigid" || rigid(other, disk))
                label = cell_body_label(disk, radius) + "-rigid" + short_string(other_radius);
              else
                {
                  const Material &counter = scene.material(other);
                  if (counter.youngs_modulus() > body.youngs_modulus() &&
                      !counter.same_law_as(body))
                    continue; // a stiffer deformable indenter: the cell does not run it
                  indenter.material = counter;
                  label =
                      cell_body_label(disk, radius) + "-" + cell_body_label(other, other_radius);
                  // Two soft bodies' wide contacts: the active set's edge
                  // chatters below this force change (the cell's tests).
                  cell.force_tolerance = fe.coupling_soft_force_tolerance;
                }
            }
          CouplingCellPlan plan;
          plan.label = label;
          plan.pair  = cell;
          plan.four  = cell;
          for (const double degrees : {0.0, 180.0})
            {
              plan.pair.indenters.push_back(indenter);
              plan.pair.indenters.back().angle = degrees * M_PI / 180;
            }
          for (const double degrees : {0.0, 90.0, 180.0, 270.0})
            {
              plan.four.indenters.push_back(indenter);
              plan.four.indenters.back().angle = degrees * M_PI / 180;
            }
          plan.hash = content_hash(cell_text(plan.pair) + "\n" + cell_text(plan.four));
          plans.emplace(label, plan);
        }
    std::vector<CouplingCellPlan> list;
    for (auto &[label, plan] : plans)
      list.push_back(plan);
    return list;
  }

  namespace
  {
    /// The hash of every input of the calibration with these cells.
    std::string calibration_hash(const Scene &scene, const std::vector<CouplingCellPlan> &plans)
    {
      std::ostringstream out;
      out << schema << " kappa " << exact_string(scene.contact.kappa) << " frame "
          << (scene.contact.kernel_frame == KernelFrame::centre ? "centre" : "opposite") << '\n';
      const CouplingFitOptions options;
      out << "beta " << exact_string(options.beta_min) << ' ' << exact_string(options.beta_max)
          << ' ' << exact_string(options.max_rms_rel_error) << '\n';
      for (const CouplingCellPlan &plan : plans)
        out << plan.label << ' ' << plan.hash << '\n';
      return content_hash(out.str());
    }
  } // namespace

  std::string coupling_calibration_hash(const Scene &scene)
  {
    return calibration_hash(scene, coupling_cell_plans(scene));
  }

  fs::path coupling_calibration_file(const fs::path &table_file)
  {
    return table_file.parent_path() / (table_file.stem().string() + "-coupling.csv");
  }

  namespace
  {
    std::string calibration_csv(const CouplingCalibration &c)
    {
      std::ostringstream out;
      out << schema << "\n# beta of Contact/coupling saturation fitted to FE multi-contact "
          << "cells (pipeline/coupling_calibration.h); rel errors of the four-indenter force\n"
          << "cell,beta,rms_rel_error,max_rel_error,points,source\n";
      for (const CouplingFitError &e : c.errors)
        out << e.label << ',' << exact_string(c.beta) << ',' << exact_string(e.rms_rel_error) << ','
            << exact_string(e.max_rel_error) << ',' << e.points << ",fe:" << c.hash << '\n';
      return out.str();
    }

    /// The calibration in `file` if it was computed for inputs of `hash`;
    /// InputError when it is missing, unreadable or stale (a shared file:
    /// every column it needs is checked).
    CouplingCalibration read_calibration(const fs::path &file, const std::string &hash)
    {
      const std::string what = "Contact/coupling saturation = fe";
      const std::string how  = "the calibration of this scene's inputs (`softcrystal table` or "
                               "`softcrystal run` computes it)";
      if (!fs::exists(file))
        throw InputError(what, file.string() + " is missing", how);
      const CsvRows             csv = parse_csv(read_file(file), file.string());
      CouplingCalibration       c;
      const std::vector<double> beta = column_of(csv, "beta", file.string());
      const std::vector<double> rms  = column_of(csv, "rms_rel_error", file.string());
      const std::vector<double> max  = column_of(csv, "max_rel_error", file.string());
      const long                cell = csv.column("cell"), source = csv.column("source");
      if (beta.empty() || cell < 0 || source < 0)
        throw InputError(what, file.string() + " has no calibration", how);
      for (std::size_t r = 0; r < csv.rows.size(); ++r)
        {
          const std::vector<std::string> &fields = csv.rows[r].fields;
          if (fields[std::size_t(source)] != "fe:" + hash)
            throw InputError(what, file.string() + " was computed for other inputs", how);
          CouplingFitError e{fields[std::size_t(cell)]};
          e.rms_rel_error = rms[r];
          e.max_rel_error = max[r];
          c.errors.push_back(e);
        }
      c.beta = beta.front();
      c.hash = hash;
      const CouplingFitOptions options;
      if (!(c.beta >= options.beta_min && c.beta <= options.beta_max) ||
          c.errors.front().label != "all")
        throw InputError(what, file.string() + ": beta " + short_string(c.beta),
                         "in [" + short_string(options.beta_min) + ", " +
                             short_string(options.beta_max) + "], the fit's row first");
      return c;
    }
  } // namespace

  CouplingCalibration update_coupling_calibration(const Scene &scene, const fs::path &table_file,
                                                  unsigned &fe_runs)
  {
    const fs::path                      file  = coupling_calibration_file(table_file);
    const std::vector<CouplingCellPlan> plans = coupling_cell_plans(scene);
    const std::string                   hash  = calibration_hash(scene, plans);
    try
      {
        return read_calibration(file, hash);
      }
    catch (const InputError &)
      {
        // missing or stale: compute it
      }
    const fs::path curves = file.parent_path() / (table_file.stem().string() + "-curves");
    if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
      fs::create_directories(curves);
    MPI_Barrier(MPI_COMM_WORLD);
    std::vector<CouplingFitCell> cells;
    for (const CouplingCellPlan &plan : plans)
      {
        const CsvRows pair =
            cell_curve(plan.pair, curves / (plan.label + "-x2.csv"), plan.hash, fe_runs);
        const CsvRows four =
            cell_curve(plan.four, curves / (plan.label + "-x4.csv"), plan.hash, fe_runs);
        ForceOverlapCurve pair_curve;
        pair_curve.origin     = (curves / (plan.label + "-x2.csv")).string();
        pair_curve.overlap_mm = column_of(pair, "overlap_mm", pair_curve.origin);
        pair_curve.force_N    = column_of(pair, "force_0_N", pair_curve.origin);
        CouplingFitCell cell;
        cell.label   = plan.label;
        cell.law     = fit_contact_law(pair_curve).law;
        cell.model   = disk_model(scene, plan.four.body, plan.four.radius);
        cell.overlap = column_of(four, "overlap_mm", plan.label + "-x4.csv");
        const std::vector<std::string> columns = {"force_0_N", "force_90_N", "force_180_N",
                                                  "force_270_N"};
        cell.four_force.assign(cell.overlap.size(), 0);
        for (const std::string &column : columns)
          {
            const std::vector<double> f = column_of(four, column, plan.label + "-x4.csv");
            for (std::size_t i = 0; i < f.size(); ++i)
              cell.four_force[i] += f[i] / double(columns.size());
          }
        cells.push_back(cell);
      }
    CouplingCalibration calibration = fit_coupling_saturation(cells);
    calibration.hash                = hash;
    calibration.fitted_now          = true;
    if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
      write_file_atomically(file, calibration_csv(calibration));
    MPI_Barrier(MPI_COMM_WORLD);
    return calibration;
  }

  CouplingCalibration read_coupling_calibration(const Scene &scene, const fs::path &table_file)
  {
    return read_calibration(coupling_calibration_file(table_file),
                            coupling_calibration_hash(scene));
  }
} // namespace softcrystal
