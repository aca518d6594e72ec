// The disk-against-rigid-body contact cell (see contact_cell.h).
//
// The algorithm, per reported overlap (run()):
//   sub-step the cut-line displacement towards it (load_stepper.h); for
//   each sub-step
//     predict u by extrapolating the last increment,
//     Uzawa (load_state_solve.h): Newton (energy line search) at fixed
//            multipliers, then lambda <- p(g), until the contact force
//            stops changing;
//     a failed Newton or an inverted element halves the sub-step,
//     a fast one lets it grow;
//   measure the forces and write the state.
// The potential Newton minimises, at fixed multipliers, is
//   Pi(u) = integral W(F) dA + integral_arc psi(g(u)) dS   (per unit thickness).
// The discretisation is fe_bodies.h, the contact contact_set.h (the
// master's FE faces: the arcs are open).
#include "fem/contact_cell.h"

#include "common/errors.h"
#include "fem/body_boundary.h"
#include "fem/contact_checkpoint.h"
#include "fem/contact_set.h"
#include "fem/elastic_cell.h"
#include "fem/fe_bodies.h"
#include "fem/load_state_solve.h"
#include "fem/load_stepper.h"
#include "fem/neo_hookean.h"
#include "fem/newton.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    using namespace dealii;

    /// What one assembly pass finds, summed over the ranks.
    struct Evaluation
    {
      bool        valid = true; ///< false: an inverted element or a failed local Newton
      std::string error;
      double      strain_energy    = 0; ///< integral W dA, per unit thickness, quarter
      double      contact_energy   = 0;
      double      residual_norm    = 0; ///< free degrees of freedom
      double      reaction         = 0; ///< cut-line force per unit thickness, quarter
      double      traction         = 0; ///< contact force on body 0, same measure
      double      counter_reaction = 0; ///< body 1's cut line
      double      halfwidth        = 0;
      double      penetration      = 0;
      double      peak_pressure    = 0;

      double potential() const { return strain_energy + contact_energy; }
    };

    std::vector<NeoHookean> make_materials(const ContactCellSettings &s)
    {
      std::vector<NeoHookean> m = {NeoHookean(s.body.c1, s.body.bulk_modulus, s.plane)};
      if (s.counter_body)
        m.emplace_back(s.counter_body->c1, s.counter_body->bulk_modulus, s.plane);
      return m;
    }

    class ContactCellProblem
    {
    public:
      ContactCellProblem(const ContactCellSettings &settings, const CurveObserver &observer)
        : s_(settings)
        , observer_(observer)
        , materials_(make_materials(settings))
        , bodies_(MPI_COMM_WORLD, settings.degree)
        , contact_(boundaries_, bodies_.dofs, MasterSurface::faces, settings.degree,
                   [&obstacle = settings.obstacle](unsigned, const std::array<double, 2> &x) {
                     return obstacle.at(Point<2>(x[0], x[1]));
                   })
        , stepper_(settings.delta_max / settings.points, settings.max_step_cuts)
      {
      }

      ContactCurve run()
      {
        const auto start = std::chrono::steady_clock::now();
        make_mesh();
        setup_system();
        ContactCurve curve;
        curve.dofs    = bodies_.dof_handler.n_dofs();
        curve.cells   = bodies_.triangulation.n_active_cells();
        curve.penalty = contact_.candidates().front().penalty.epsilon;

        const double        spacing = s_.delta_max / s_.points;
        std::vector<double> targets;
        for (unsigned k = 1; k <= s_.points; ++k)
          targets.push_back(k * spacing);
        const std::size_t n_loading = targets.size();
        if (s_.unload)
          for (unsigned k = s_.points; k-- > 0;)
            targets.push_back(k * spacing);

        for (std::size_t k = 0; k < targets.size(); ++k)
          {
            point_                    = ContactCurvePoint();
            const std::string failure = stepper_.advance_to(targets[k], *this);
            if (!failure.empty())
              {
                curve.failure = failure;
                break;
              }
            (k < n_loading ? curve.points : curve.unloading).push_back(point_);
            write_output(k + 1, point_.overlap_mm);
            if (observer_ && bodies_.rank() == 0)
              observer_(point_, double(k + 1) / targets.size());
          }
        bodies_.write_pvd(s_.output_folder, "cell.pvd");
        curve.timing = bodies_.timing();
        curve.wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return curve;
      }

      // ------------------------------------------- the stepper's policy
      using Checkpoint = ContactCheckpoint;
      Checkpoint checkpoint() const { return Checkpoint::of(solution_, contact_); }
      void       undo_substep(const Checkpoint &saved) { saved.restore_into(solution_, contact_); }
      const Vector<double> &solution() const { return solution_; }

      SubStep try_substep(const double next, double, const Checkpoint &)
      {
        predict(next);
        ContactCurvePoint attempt;
        std::string       reason;
        const bool        converged = solve_load_state(next, attempt, reason);
        return record_attempt(point_, attempt, converged, reason);
      }

      std::string failure(const double from, const double to, const std::string &reason) const
      {
        std::ostringstream out;
        out << "contact cell: no convergence from overlap " << from << " mm to " << to
            << " mm after " << s_.max_step_cuts << " step halvings (last: " << reason << ")";
        return out.str();
      }

    private:
      // ---------------------------------------------------------------- setup
      unsigned n_bodies() const { return s_.counter_body ? 2 : 1; }

      /// One pass: the slave is the softer body (for one material the
      /// smaller, finer-meshed disk; for identical disks body 0, the master
      /// meshed a little coarser), its arc nodes the slave points.  Two half
      /// passes over-constrain the augmented Lagrangian (the two gap sets
      /// cannot both close; the multipliers drift) and Gauss slave points
      /// over-constrain the active set (it oscillates at the contact edge):
      /// both were tried and cost 3-10x the Newton iterations.
      bool identical_bodies() const
      {
        return s_.counter_body && same_material() && s_.radius == s_.counter_radius;
      }
      bool same_material() const
      {
        return s_.counter_body && s_.body.c1 == s_.counter_body->c1 &&
               s_.body.bulk_modulus == s_.counter_body->bulk_modulus;
      }

      void make_mesh()
      {
        const TimerOutput::Scope  scope(bodies_.timer, "mesh (Gmsh, read)");
        const MPI_Comm            comm = bodies_.comm();
        std::vector<CellBodyMesh> meshes;
        const std::vector<double> radii = {s_.radius, s_.counter_radius};
        for (unsigned b = 0; b < n_bodies(); ++b)
          {
            DiskMeshSettings mesh = s_.mesh;
            mesh.radius           = radii[b];
            mesh.quarter          = true;
            if (b == 1 && identical_bodies())
              {
                // The master of two identical disks is meshed a little
                // coarser: its mirrored nodes would otherwise sit exactly
                // under the slave nodes, on the kinks of the discrete surface.
                mesh.contact_size *= s_.master_mesh_coarsening;
                mesh.far_size *= s_.master_mesh_coarsening;
              }
            std::filesystem::path file;
            if (bodies_.rank() == 0)
              {
                file = FeBodies::mesh_file(s_.output_folder, "softcrystal_cell",
                                           "mesh" + (b == 0 ? std::string() : "_counter") + ".msh");
                write_disk_mesh(mesh, file);
              }
            meshes.push_back({Utilities::MPI::broadcast(comm, file.string(), 0), radii[b]});
          }
        read_contact_cell_mesh(meshes, bodies_.triangulation);
        MPI_Barrier(comm);
        if (bodies_.rank() == 0 && s_.output_folder.empty())
          for (const auto &mesh : meshes)
            std::filesystem::remove(mesh.file);
        bodies_.triangulation.refine_global(s_.refinements);
      }

      void setup_system()
      {
        const TimerOutput::Scope scope(bodies_.timer, "setup");
        bodies_.distribute_dofs();
        const DoFHandler<2> &dof_handler = bodies_.dof_handler;
        const unsigned       n           = dof_handler.n_dofs();

        // Dirichlet: u_x = 0 on the symmetry lines, u_y prescribed on the cuts.
        const ComponentMask x_only = bodies_.fe.component_mask(FEValuesExtractors::Scalar(0));
        const ComponentMask y_only = bodies_.fe.component_mask(FEValuesExtractors::Scalar(1));
        std::set<types::boundary_id> symmetry_ids, cut_ids;
        for (unsigned b = 0; b < n_bodies(); ++b)
          {
            symmetry_ids.insert(body_boundary(b, boundary::symmetry));
            cut_ids.insert(body_boundary(b, boundary::cut));
          }
        const IndexSet symmetry_x =
            DoFTools::extract_boundary_dofs(dof_handler, x_only, symmetry_ids);
        const IndexSet cut_y = DoFTools::extract_boundary_dofs(dof_handler, y_only, cut_ids);
        cut_body_.assign(n, -1);
        for (const auto dof : cut_y)
          cut_body_[dof] = bodies_.dofs.body[dof];
        AffineConstraints<double> &constraints = bodies_.constraints;
        constraints.clear();
        for (const auto dof : symmetry_x)
          constraints.add_line(dof);
        for (const auto dof : cut_y)
          constraints.add_line(dof);
        constraints.close();

        collect_arcs();
        setup_contact();

        // Each rank sees the couplings of its own cells, plus every arc-arc
        // coupling a contact node may create; rows it owns may also receive
        // entries from the other ranks.
        IndexSet relevant;
        DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
        DynamicSparsityPattern dsp(relevant);
        DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
        if (n_bodies() == 2)
          for (const auto row : arc_dofs_)
            if (relevant.is_element(row))
              for (const auto column : arc_dofs_)
                dsp.add(row, column);
        bodies_.reinit_matrix(dsp, relevant);
        solution_.reinit(n);
      }

      /// The arc of each body as nodes (the slave side) and faces (the
      /// master side); every arc dof may couple with every other.
      void collect_arcs()
      {
        std::vector<Point<2>> centres = {Point<2>(0, s_.radius)};
        if (n_bodies() == 2)
          centres.emplace_back(0, -s_.counter_radius);
        boundaries_ = collect_body_boundaries(
            bodies_.dof_handler, bodies_.mapping, s_.degree, bodies_.dofs.support_point,
            bodies_.owned,
            [](const DoFHandler<2>::active_cell_iterator &cell, const unsigned f) {
              const unsigned b = cell->material_id();
              return cell->face(f)->boundary_id() == body_boundary(b, boundary::contact) ? int(b)
                                                                                         : -1;
            },
            centres);
        std::set<types::global_dof_index> arc;
        for (const auto &body : boundaries_)
          for (const auto &face : body.faces)
            {
              arc.insert(face.x_dof.begin(), face.x_dof.end());
              arc.insert(face.y_dof.begin(), face.y_dof.end());
            }
        arc_dofs_.assign(arc.begin(), arc.end());
      }

      /// Who is slave to whom, and the penalty: the one contact candidate,
      /// every slave node against every master face (or the obstacle).
      void setup_contact()
      {
        const std::array<const Material *, 2> body = {&s_.body, s_.counter_body ? &*s_.counter_body
                                                                                : nullptr};
        ContactCandidate                      candidate;
        if (n_bodies() == 1)
          candidate.master = -1;
        else if (same_material() ? s_.radius <= s_.counter_radius
                                 : s_.body.c1 < s_.counter_body->c1)
          candidate.master = 1;
        else
          {
            candidate.slave  = 1;
            candidate.master = 0;
          }
        const unsigned slave      = candidate.slave;
        const double   modulus    = plane_modulus(*body[slave], s_.plane);
        candidate.penalty.epsilon = s_.penalty_factor * modulus / boundaries_[slave].node_spacing;
        for (unsigned k = 0; k < boundaries_[slave].nodes.size(); ++k)
          candidate.nodes.push_back(k);
        if (!candidate.against_obstacle())
          for (unsigned f = 0; f < boundaries_[candidate.master].faces.size(); ++f)
            candidate.faces.push_back(f);
        contact_element_size_ = boundaries_[slave].node_spacing;
        force_scale_          = modulus * (slave == 0 ? s_.radius : s_.counter_radius);
        contact_.set_candidates({candidate});
      }

      // ------------------------------------------------------------ assembly
      /// Potential, residual (into rhs = -gradient) and, if asked, the
      /// tangent at `u`, with the multipliers held fixed.
      Evaluation assemble(const Vector<double> &u, const bool with_matrix)
      {
        const TimerOutput::Scope scope(bodies_.timer,
                                       with_matrix ? "assembly" : "assembly (residual)");
        bodies_.begin_assembly(with_matrix);
        Evaluation          e;
        const CellsAssembly cells = bodies_.assemble_cells(
            u, with_matrix, update_gradients | update_JxW_values,
            [this](const unsigned body) -> const NeoHookean & { return materials_[body]; },
            [&](const FeBodies::Cell &, const FEValues<2> &,
                const std::vector<types::global_dof_index> &dofs, FullMatrix<double> &,
                Vector<double>                             &cell_rhs) {
              for (unsigned i = 0; i < dofs.size(); ++i)
                if (cut_body_[dofs[i]] == 0)
                  e.reaction += cell_rhs(i);
                else if (cut_body_[dofs[i]] == 1)
                  e.counter_reaction += cell_rhs(i);
            },
            false);
        e.strain_energy = cells.strain_energy;
        e.valid         = cells.valid;
        e.error         = cells.error;
        ContactSums sums;
        if (e.valid)
          {
            const TimerOutput::Scope contact_scope(bodies_.timer, "assembly: contact part");
            contact_.assemble(u, u, with_matrix, bodies_, sums, [&](const PressedNode &pressed) {
              // Force on body 0 (the slave is pushed along the master's normal).
              e.traction += (pressed.candidate.slave == 0 ? 1.0 : -1.0) * pressed.pressure *
                            pressed.weight * pressed.contact.normal[1];
              e.peak_pressure = std::max(e.peak_pressure, pressed.pressure);
              e.halfwidth     = std::max(e.halfwidth, std::abs(pressed.contact.x[0]));
            });
          }
        // Every rank must agree on validity and on the sums.
        e.valid = bodies_.finish_assembly(with_matrix, e.valid, e.error);
        if (!e.valid)
          return e;
        const MPI_Comm comm = bodies_.comm();
        e.residual_norm     = bodies_.rhs.l2_norm();
        e.strain_energy     = Utilities::MPI::sum(e.strain_energy, comm);
        e.contact_energy    = Utilities::MPI::sum(sums.energy, comm);
        e.reaction          = Utilities::MPI::sum(e.reaction, comm);
        e.counter_reaction  = Utilities::MPI::sum(e.counter_reaction, comm);
        e.traction          = Utilities::MPI::sum(e.traction, comm);
        e.halfwidth         = Utilities::MPI::max(e.halfwidth, comm);
        e.penetration       = Utilities::MPI::max(sums.penetration, comm);
        e.peak_pressure     = Utilities::MPI::max(e.peak_pressure, comm);
        return refuse_non_finite(e);
      }

      // -------------------------------------------------------------- Newton
      NewtonReport<Evaluation> newton()
      {
        return newton_with_line_search<Evaluation>(
            solution_, s_.newton_tolerance * force_scale_, s_.max_newton,
            [this](const Vector<double> &u, const bool with_matrix) {
              return assemble(u, with_matrix);
            },
            [this](double) { return bodies_.newton_step(); });
      }

      /// Uzawa loop at one cut-line displacement; the point is measured
      /// with the multipliers of its last Newton solve.  Settled: the
      /// contact force stopped changing and the remaining penetration is a
      /// small fraction of the contact element size.
      bool solve_load_state(const double delta, ContactCurvePoint &point, std::string &reason)
      {
        double     last_force = NAN;
        const auto report     = softcrystal::solve_load_state<Evaluation>(
            s_.max_uzawa, "the augmented-Lagrangian multipliers", [this] { return newton(); },
            [&](const Evaluation &state) {
              measure(delta, state, point);
              const double change = std::abs(point.force_traction_N - last_force);
              if (change <= s_.force_tolerance * std::abs(point.force_traction_N) &&
                  point.max_penetration_mm <= s_.penetration_tolerance * contact_element_size_)
                return true;
              last_force = point.force_traction_N;
              contact_.update_multipliers(contact_.pressures(solution_));
              return false;
            });
        point.newton_iterations += report.newton_iterations;
        point.uzawa_iterations = report.outer_iterations;
        reason                 = report.reason;
        return report.settled;
      }

      void measure(const double delta, const Evaluation &e, ContactCurvePoint &point) const
      {
        const double whole         = 2 * s_.thickness; // mirror half and thickness
        point.overlap_mm           = delta;
        point.force_N              = whole * e.reaction;
        point.force_traction_N     = whole * e.traction;
        point.force_counter_N      = whole * e.counter_reaction;
        point.contact_halfwidth_mm = e.halfwidth;
        point.max_penetration_mm   = e.penetration;
        point.peak_pressure_MPa    = e.peak_pressure;
        point.elastic_energy_mJ    = whole * e.strain_energy;
      }

      /// Predictor: extrapolate the last increment (the first step
      /// compresses body 0 uniformly, which keeps its contact point in place).
      void predict(const double next)
      {
        const DofTable &dofs = bodies_.dofs;
        if (stepper_.started())
          stepper_.extrapolate(solution_, next);
        else
          for (unsigned dof = 0; dof < solution_.size(); ++dof)
            if (dofs.component[dof] == 1 && dofs.body[dof] == 0)
              solution_[dof] = -next * dofs.support_point[dof][1] / s_.radius;
        for (unsigned dof = 0; dof < solution_.size(); ++dof)
          if (cut_body_[dof] >= 0)
            solution_[dof] = cut_body_[dof] == 0 ? -next : 0.0;
      }

      // -------------------------------------------------------------- output
      void write_output(const unsigned index, const double delta)
      {
        if (s_.output_folder.empty() || !s_.write_vtu)
          return;
        bodies_.write_vtu(
            s_.output_folder, "cell", index, delta, solution_,
            [this](const unsigned body) -> const NeoHookean & { return materials_[body]; });
      }

      const ContactCellSettings    &s_;
      const CurveObserver          &observer_;
      const std::vector<NeoHookean> materials_; ///< per body (material id)

      FeBodies                  bodies_;
      std::vector<BodyBoundary> boundaries_; ///< per body: arc faces and nodes
      ContactSet                contact_;
      LoadStepper               stepper_;
      std::vector<int>          cut_body_; ///< body whose cut line holds the y dof, or -1
      std::vector<types::global_dof_index> arc_dofs_;
      Vector<double>                       solution_; ///< the whole vector on every rank

      double            force_scale_          = 1;
      double            contact_element_size_ = 1; ///< node spacing at the arc [mm]
      ContactCurvePoint point_;                    ///< the overlap being reached
    };

    void validate(const ContactCellSettings &s)
    {
      s.body.validate("contact/" + s.body.name);
      const auto require = [](bool ok, const std::string &what, const std::string &allowed) {
        if (!ok)
          throw InputError("contact", what, allowed);
      };
      require(s.radius > 0 && std::isfinite(s.radius), "radius = " + short_string(s.radius) + " mm",
              "> 0");
      const double reach = 0.8 * (s.radius + (s.counter_body ? s.counter_radius : 0.0));
      require(s.delta_max > 0 && s.delta_max <= reach,
              "delta-max = " + short_string(s.delta_max) + " mm",
              "0 < delta-max <= 0.8 (sum of deformable radii) = " + short_string(reach) + " mm");
      if (s.counter_body)
        {
          s.counter_body->validate("contact/" + s.counter_body->name);
          require(s.counter_radius > 0 && std::isfinite(s.counter_radius),
                  "counter radius = " + short_string(s.counter_radius) + " mm", "> 0");
        }
      require(s.thickness > 0, "thickness = " + short_string(s.thickness) + " mm", "> 0");
      require(s.points >= 1 && s.points <= 10000, "points = " + std::to_string(s.points),
              "1 to 10000");
      require(s.degree >= 1 && s.degree <= 4, "degree = " + std::to_string(s.degree), "1 to 4");
      require(s.refinements <= 6, "refinements = " + std::to_string(s.refinements), "0 to 6");
      require(s.penalty_factor > 0, "penalty factor = " + short_string(s.penalty_factor), "> 0");
      require(s.obstacle.is_plane() || s.obstacle.radius > 0,
              "rigid disk radius = " + short_string(s.obstacle.radius) + " mm", "> 0");
    }
  } // namespace

  ContactCurve run_contact_cell(const ContactCellSettings &settings, const CurveObserver &observer)
  {
    validate(settings);
    FeBodies::create_output_folder(settings.output_folder);
    ContactCellProblem problem(settings, observer);
    return problem.run();
  }

  namespace
  {
    void append_rows(std::ostringstream &out, const std::vector<ContactCurvePoint> &points)
    {
      for (const auto &p : points)
        out << exact_string(p.overlap_mm) << ',' << exact_string(p.force_N) << ','
            << exact_string(p.force_traction_N) << ',' << exact_string(p.force_counter_N) << ','
            << exact_string(p.contact_halfwidth_mm) << ',' << exact_string(p.max_penetration_mm)
            << ',' << exact_string(p.peak_pressure_MPa) << ',' << exact_string(p.elastic_energy_mJ)
            << ',' << p.newton_iterations << ',' << p.uzawa_iterations << ',' << p.substeps << '\n';
    }
  } // namespace

  double default_delta_max(const ContactCellSettings &cell, const double fraction)
  {
    if (!cell.counter_body)
      return fraction * cell.radius;
    if (cell.counter_body->c1 == cell.body.c1 &&
        cell.counter_body->bulk_modulus == cell.body.bulk_modulus)
      return 2 * fraction * std::min(cell.radius, cell.counter_radius);
    return fraction * (cell.body.c1 < cell.counter_body->c1 ? cell.radius : cell.counter_radius);
  }

  std::string curve_csv(const std::vector<ContactCurvePoint> &points)
  {
    std::ostringstream out;
    out << "overlap_mm,force_N,force_traction_N,force_counter_N,contact_halfwidth_mm,max_"
           "penetration_mm,"
           "peak_pressure_MPa,elastic_energy_mJ,newton_iterations,uzawa_iterations,substeps\n";
    append_rows(out, points);
    return out.str();
  }
} // namespace softcrystal
