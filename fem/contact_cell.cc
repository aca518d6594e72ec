// The disk-against-rigid-body contact cell (see contact_cell.h).
//
// The algorithm, per reported overlap (run()):
//   sub-step the cut-line displacement towards it; for each sub-step
//     predict u by extrapolating the last increment,
//     Uzawa: Newton (energy line search) at fixed multipliers, then
//            lambda <- p(g), until the multipliers stop changing;
//     a failed Newton or an inverted element halves the sub-step,
//     a fast one lets it grow;
//   measure the forces and write the state.
// The potential Newton minimises, at fixed multipliers, is
//   Pi(u) = integral W(F) dA + integral_arc psi(g(u)) dS   (per unit thickness).
#include "fem/contact_cell.h"

#include "fem/augmented_penalty.h"
#include "fem/elastic_cell.h"
#include "fem/newton.h"
#include "fem/body_boundary.h"
#include "common/errors.h"
#include "common/files.h"
#include "fem/deformed_output.h"
#include "fem/direct_solver.h"
#include "fem/neo_hookean.h"
#include "fem/node_to_segment.h"
#include "fem/node_to_segment_ad.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/shared_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/fe/mapping_q_eulerian.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <unistd.h>

#include <array>
#include <chrono>
#include <map>
#include <set>
#include <cmath>
#include <fstream>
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

    /// The slave body against the master body (or the obstacle, master -1).
    struct ContactPass
    {
      unsigned            slave  = 0;
      int                 master = -1;
      AugmentedPenalty    penalty;
      std::vector<double> multiplier; ///< per slave node [MPa]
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
        , comm_(MPI_COMM_WORLD)
        , rank_(Utilities::MPI::this_mpi_process(comm_))
        , materials_(make_materials(settings))
        , triangulation_(comm_)
        , fe_(FE_Q<2>(QGaussLobatto<1>(settings.degree + 1)), 2)
        , mapping_(settings.degree)
        , dof_handler_(triangulation_)
        , cell_quadrature_(settings.degree + 1)
        , timer_(timer_stream_, TimerOutput::never, TimerOutput::wall_times)
      {
      }

      ContactCurve run()
      {
        const auto start = std::chrono::steady_clock::now();
        make_mesh();
        setup_system();
        ContactCurve curve;
        curve.dofs    = dof_handler_.n_dofs();
        curve.cells   = triangulation_.n_active_cells();
        curve.penalty = pass_.penalty.epsilon;

        const double        spacing = s_.delta_max / s_.points;
        std::vector<double> targets;
        for (unsigned k = 1; k <= s_.points; ++k)
          targets.push_back(k * spacing);
        const std::size_t n_loading = targets.size();
        if (s_.unload)
          for (unsigned k = s_.points; k-- > 0;)
            targets.push_back(k * spacing);

        step_ = 0.5 * spacing; // the first contact is the hardest step
        for (std::size_t k = 0; k < targets.size(); ++k)
          {
            ContactCurvePoint point;
            const std::string failure = advance_to(targets[k], spacing, point);
            if (!failure.empty())
              {
                curve.failure = failure;
                break;
              }
            (k < n_loading ? curve.points : curve.unloading).push_back(point);
            write_output(k + 1, point.overlap_mm);
            if (observer_ && rank_ == 0)
              observer_(point, double(k + 1) / targets.size());
          }
        {
          const TimerOutput::Scope scope(timer_, "output");
          write_pvd();
        }
        timer_.print_summary();
        curve.timing = timer_stream_.str();
        curve.wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return curve;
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
        const TimerOutput::Scope  scope(timer_, "mesh (Gmsh, read)");
        std::vector<CellBodyMesh> bodies;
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
            if (rank_ == 0)
              {
                const std::string name = "mesh" + (b == 0 ? std::string() : "_counter") + ".msh";
                file                   = s_.output_folder.empty()
                                             ? std::filesystem::temp_directory_path() /
                                 ("softcrystal_cell_" + std::to_string(::getpid()) + "_" + name)
                                             : s_.output_folder / name;
                write_disk_mesh(mesh, file);
              }
            bodies.push_back({Utilities::MPI::broadcast(comm_, file.string(), 0), radii[b]});
          }
        read_contact_cell_mesh(bodies, triangulation_);
        MPI_Barrier(comm_);
        if (rank_ == 0 && s_.output_folder.empty())
          for (const auto &body : bodies)
            std::filesystem::remove(body.file);
        triangulation_.refine_global(s_.refinements);
      }

      void setup_system()
      {
        const TimerOutput::Scope scope(timer_, "setup");
        dof_handler_.distribute_dofs(fe_);
        owned_           = dof_handler_.locally_owned_dofs();
        const unsigned n = dof_handler_.n_dofs();

        DofTable table = make_dof_table(dof_handler_, mapping_);
        support_point_ = std::move(table.support_point);
        component_     = std::move(table.component);
        body_of_dof_   = std::move(table.body);

        // Dirichlet: u_x = 0 on the symmetry lines, u_y prescribed on the cuts.
        const ComponentMask          x_only = fe_.component_mask(FEValuesExtractors::Scalar(0));
        const ComponentMask          y_only = fe_.component_mask(FEValuesExtractors::Scalar(1));
        std::set<types::boundary_id> symmetry_ids, cut_ids;
        for (unsigned b = 0; b < n_bodies(); ++b)
          {
            symmetry_ids.insert(body_boundary(b, boundary::symmetry));
            cut_ids.insert(body_boundary(b, boundary::cut));
          }
        const IndexSet symmetry_x =
            DoFTools::extract_boundary_dofs(dof_handler_, x_only, symmetry_ids);
        const IndexSet cut_y = DoFTools::extract_boundary_dofs(dof_handler_, y_only, cut_ids);
        cut_body_.assign(n, -1);
        for (const auto dof : cut_y)
          cut_body_[dof] = body_of_dof_[dof];
        constraints_.clear();
        for (const auto dof : symmetry_x)
          constraints_.add_line(dof);
        for (const auto dof : cut_y)
          constraints_.add_line(dof);
        constraints_.close();

        collect_arcs();
        setup_pass();

        // Each rank sees the couplings of its own cells, plus every arc-arc
        // coupling a contact node may create; rows it owns may also receive
        // entries from the other ranks.
        IndexSet relevant;
        DoFTools::extract_locally_relevant_dofs(dof_handler_, relevant);
        DynamicSparsityPattern dsp(relevant);
        DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
        if (n_bodies() == 2)
          for (const auto row : arc_dofs_)
            if (relevant.is_element(row))
              for (const auto column : arc_dofs_)
                dsp.add(row, column);
        SparsityTools::distribute_sparsity_pattern(dsp, owned_, comm_, relevant);
        matrix_.reinit(owned_, owned_, dsp, comm_);
        linear_solver_.pattern_changed();
        rhs_.reinit(owned_, comm_);
        update_.reinit(owned_, comm_);
        solution_.reinit(n);
        previous_.reinit(n);
        lambda3_.assign(triangulation_.n_active_cells() * cell_quadrature_.size(), 1.0);
      }

      /// The arc of each body as nodes (the slave side) and faces (the
      /// master side); every arc dof may couple with every other.
      void collect_arcs()
      {
        std::vector<Point<2>> centres = {Point<2>(0, s_.radius)};
        if (n_bodies() == 2)
          centres.emplace_back(0, -s_.counter_radius);
        const std::vector<BodyBoundary> bodies = collect_body_boundaries(
            dof_handler_, mapping_, s_.degree, support_point_, owned_,
            [](const DoFHandler<2>::active_cell_iterator &cell, const unsigned f) {
              const unsigned b = cell->material_id();
              return cell->face(f)->boundary_id() == body_boundary(b, boundary::contact) ? int(b)
                                                                                         : -1;
            },
            centres);
        std::set<types::global_dof_index> arc;
        for (unsigned b = 0; b < bodies.size(); ++b)
          {
            boundaries_[b] = bodies[b];
            for (const auto &face : bodies[b].faces)
              {
                arc.insert(face.x_dof.begin(), face.x_dof.end());
                arc.insert(face.y_dof.begin(), face.y_dof.end());
              }
          }
        arc_dofs_.assign(arc.begin(), arc.end());
      }

      /// Who is slave to whom, and the penalty.
      void setup_pass()
      {
        const auto plane_modulus = [&](const Material &m) {
          const double nu = m.poisson_ratio();
          return m.youngs_modulus() / (s_.plane == Plane::strain ? 1 - nu * nu : 1.0);
        };
        const std::array<const Material *, 2> body = {&s_.body, s_.counter_body ? &*s_.counter_body
                                                                                : nullptr};
        if (n_bodies() == 1)
          pass_.master = -1;
        else if (same_material() ? s_.radius <= s_.counter_radius
                                 : s_.body.c1 < s_.counter_body->c1)
          pass_.master = 1;
        else
          {
            pass_.slave  = 1;
            pass_.master = 0;
          }
        const unsigned slave = pass_.slave;
        pass_.penalty.epsilon =
            s_.penalty_factor * plane_modulus(*body[slave]) / boundaries_[slave].node_spacing;
        pass_.multiplier.assign(boundaries_[slave].nodes.size(), 0.0);
        contact_element_size_ = boundaries_[slave].node_spacing;
        force_scale_ = plane_modulus(*body[slave]) * (slave == 0 ? s_.radius : s_.counter_radius);
      }

      // --------------------------------------------------- contact geometry
      /// Current gap of a slave node: against the rigid obstacle, or the
      /// closest master face (index into the master's faces, and its xi).
      struct NodeContact
      {
        double                gap = INFINITY;
        Tensor<1, 2>          normal;
        Tensor<2, 2>          normal_derivative;
        int                   face       = -1;
        double                xi         = 0;
        bool                  on_segment = true;
        std::array<double, 2> x{};
      };

      std::array<double, 2> current(const types::global_dof_index x_dof,
                                    const types::global_dof_index y_dof,
                                    const Vector<double>         &u) const
      {
        return current_position(support_point_, x_dof, y_dof, u);
      }

      std::vector<std::array<double, 2>> current_nodes(const BoundaryFace   &face,
                                                       const Vector<double> &u) const
      {
        return softcrystal::current_nodes(support_point_, face, u);
      }

      NodeContact node_contact(const ContactPass &pass, const BoundaryNode &node,
                               const Vector<double> &u) const
      {
        NodeContact c;
        c.x = current(node.x_dof, node.y_dof, u);
        if (pass.master < 0)
          {
            const RigidObstacle::Contact r = s_.obstacle.at(Point<2>(c.x[0], c.x[1]));
            c.gap                          = r.gap;
            c.normal                       = r.normal;
            c.normal_derivative            = r.normal_derivative;
            return c;
          }
        // The closest point over the master arc; faces the node projects
        // onto inside are preferred to end points.
        Projection  best;
        const auto &faces = boundaries_[pass.master].faces;
        for (unsigned f = 0; f < faces.size(); ++f)
          {
            const Projection p = project(faces[f].segment, c.x, current_nodes(faces[f], u));
            if (p.better_than(best))
              {
                best   = p;
                c.face = f;
              }
          }
        if (c.face < 0)
          return c;
        c.xi         = best.xi;
        c.on_segment = best.on_segment;
        double n[2];
        c.gap = segment_gap(faces[c.face].segment, c.xi, c.x, current_nodes(faces[c.face], u), n);
        c.normal[0] = n[0];
        c.normal[1] = n[1];
        return c;
      }

      // ------------------------------------------------------------ assembly
      /// Potential, residual (into rhs_ = -gradient) and, if asked, the
      /// tangent at `u`, with the multipliers held fixed.
      Evaluation assemble(const Vector<double> &u, const bool with_matrix)
      {
        const TimerOutput::Scope scope(timer_, with_matrix ? "assembly" : "assembly (residual)");
        if (with_matrix)
          matrix_ = 0;
        rhs_ = 0;
        Evaluation  e;
        FEValues<2> values(mapping_, fe_, cell_quadrature_, update_gradients | update_JxW_values);
        const unsigned                       n_dofs = fe_.n_dofs_per_cell();
        const unsigned                       n_q    = cell_quadrature_.size();
        FullMatrix<double>                   cell_matrix(n_dofs, n_dofs);
        Vector<double>                       cell_rhs(n_dofs);
        std::vector<types::global_dof_index> dofs(n_dofs);

        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            if (!cell->is_locally_owned() || !e.valid)
              continue;
            const NeoHookean &material = materials_[cell->material_id()];
            values.reinit(cell);
            cell->get_dof_indices(dofs);
            cell_matrix = 0;
            cell_rhs    = 0;
            try
              {
                e.strain_energy += assemble_elastic_cell(values, material, u,
                                                         &lambda3_[cell->active_cell_index() * n_q],
                                                         with_matrix, cell_matrix, cell_rhs);
              }
            catch (const NumericalError &error)
              {
                e.valid = false;
                e.error = error.what();
              }
            if (!e.valid)
              continue;
            for (unsigned i = 0; i < n_dofs; ++i)
              if (cut_body_[dofs[i]] == 0)
                e.reaction += cell_rhs(i);
              else if (cut_body_[dofs[i]] == 1)
                e.counter_reaction += cell_rhs(i);
            if (with_matrix)
              constraints_.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix_, rhs_);
            else
              constraints_.distribute_local_to_global(cell_rhs, dofs, rhs_);
          }
        if (e.valid)
          {
            const TimerOutput::Scope contact_scope(timer_, "assembly: contact part");
            assemble_contact(u, with_matrix, e);
          }
        if (with_matrix)
          matrix_.compress(VectorOperation::add);
        rhs_.compress(VectorOperation::add);

        // Every rank must agree on validity and on the sums.
        e.valid = Utilities::MPI::min(e.valid ? 1 : 0, comm_) == 1;
        if (!e.valid)
          {
            e.error = gather_first_error(e.error);
            return e;
          }
        e.residual_norm    = rhs_.l2_norm();
        e.strain_energy    = Utilities::MPI::sum(e.strain_energy, comm_);
        e.contact_energy   = Utilities::MPI::sum(e.contact_energy, comm_);
        e.reaction         = Utilities::MPI::sum(e.reaction, comm_);
        e.counter_reaction = Utilities::MPI::sum(e.counter_reaction, comm_);
        e.traction         = Utilities::MPI::sum(e.traction, comm_);
        e.halfwidth        = Utilities::MPI::max(e.halfwidth, comm_);
        e.penetration      = Utilities::MPI::max(e.penetration, comm_);
        e.peak_pressure    = Utilities::MPI::max(e.peak_pressure, comm_);
        if (!std::isfinite(e.potential()) || !std::isfinite(e.residual_norm))
          {
            e.valid = false;
            e.error = "non-finite energy or residual";
          }
        return e;
      }

      /// The contact nodes this rank owns: rigid obstacle in closed form,
      /// node-to-segment by automatic differentiation of the node's energy.
      void assemble_contact(const Vector<double> &u, const bool with_matrix, Evaluation &e)
      {
        const ContactPass &pass = pass_;
        for (unsigned k = 0; k < boundaries_[pass.slave].nodes.size(); ++k)
          {
            const BoundaryNode &node = boundaries_[pass.slave].nodes[k];
            if (!node.owned)
              continue;
            const NodeContact c          = node_contact(pass, node, u);
            const double      multiplier = pass.multiplier[k];
            const double      p          = pass.penalty.pressure(c.gap, multiplier);
            const double      w          = node.weight;
            if (p <= 0)
              continue;
            e.contact_energy += w * pass.penalty.potential(c.gap, multiplier);
            // Force on body 0 (the slave is pushed along the master's normal).
            e.traction += (pass.slave == 0 ? 1.0 : -1.0) * p * w * c.normal[1];
            e.peak_pressure = std::max(e.peak_pressure, p);
            e.halfwidth     = std::max(e.halfwidth, std::abs(c.x[0]));
            e.penetration   = std::max(e.penetration, -c.gap);
            if (pass.master < 0)
              {
                const std::vector<types::global_dof_index> dofs = {node.x_dof, node.y_dof};
                Vector<double>                             local_rhs(2);
                FullMatrix<double>                         local_matrix(2, 2);
                for (unsigned i = 0; i < 2; ++i)
                  {
                    local_rhs(i) = p * c.normal[i] * w;
                    for (unsigned j = 0; j < 2; ++j)
                      local_matrix(i, j) = (pass.penalty.epsilon * c.normal[i] * c.normal[j] -
                                            p * c.normal_derivative[i][j]) *
                                           w;
                  }
                distribute(local_matrix, local_rhs, dofs, with_matrix);
                continue;
              }
            // Independent variables: the slave node, then the master face's nodes.
            const BoundaryFace                  &face      = boundaries_[pass.master].faces[c.face];
            std::vector<types::global_dof_index> dofs      = {node.x_dof, node.y_dof};
            std::vector<double>                  positions = {c.x[0], c.x[1]};
            for (unsigned m = 0; m < face.x_dof.size(); ++m)
              {
                dofs.push_back(face.x_dof[m]);
                dofs.push_back(face.y_dof[m]);
                const auto x = current(face.x_dof[m], face.y_dof[m], u);
                positions.push_back(x[0]);
                positions.push_back(x[1]);
              }
            const double       epsilon = pass.penalty.epsilon;
            Vector<double>     gradient;
            FullMatrix<double> hessian;
            differentiate_node_to_segment(
                face.segment, c.xi, c.on_segment, positions,
                [&](const auto &ad) -> typename std::decay_t<decltype(ad)>::Number {
                  using Number          = typename std::decay_t<decltype(ad)>::Number;
                  const Number pressure = multiplier - epsilon * ad.gap;
                  return w * pressure * pressure / (2 * epsilon);
                },
                with_matrix, gradient, hessian);
            distribute(hessian, gradient, dofs, with_matrix);
          }
      }

      void distribute(const FullMatrix<double> &local_matrix, const Vector<double> &local_rhs,
                      const std::vector<types::global_dof_index> &dofs, const bool with_matrix)
      {
        if (with_matrix)
          constraints_.distribute_local_to_global(local_matrix, local_rhs, dofs, matrix_, rhs_);
        else
          constraints_.distribute_local_to_global(local_rhs, dofs, rhs_);
      }

      std::string gather_first_error(const std::string &mine) const
      {
        const auto all = Utilities::MPI::all_gather(comm_, mine);
        for (const auto &message : all)
          if (!message.empty())
            return message;
        return "invalid state";
      }

      // -------------------------------------------------------------- Newton
      NewtonReport<Evaluation> newton()
      {
        return newton_with_line_search<Evaluation>(
            solution_, s_.newton_tolerance * force_scale_, s_.max_newton,
            [this](const Vector<double> &u, const bool with_matrix) {
              return assemble(u, with_matrix);
            },
            [this](double) {
              const TimerOutput::Scope scope(timer_, "linear solve (MUMPS)");
              linear_solver_.solve(matrix_, update_, rhs_);
              return std::make_pair(Vector<double>(update_), -(rhs_ * update_));
            });
      }

      /// Uzawa loop at one cut-line displacement; the point is measured
      /// with the multipliers of its last Newton solve.
      bool solve_load_state(const double delta, ContactCurvePoint &point, std::string &reason)
      {
        double last_force = NAN;
        for (unsigned k = 0; k < s_.max_uzawa; ++k)
          {
            const NewtonReport<Evaluation> newton_report = newton();
            point.newton_iterations += newton_report.iterations;
            if (!newton_report.converged)
              {
                reason = newton_report.reason;
                return false;
              }
            point.uzawa_iterations = k + 1;
            measure(delta, newton_report.state, point);
            // Settled: the contact force stopped changing and the remaining
            // penetration is a small fraction of the contact element size.
            const double change = std::abs(point.force_traction_N - last_force);
            if (change <= s_.force_tolerance * std::abs(point.force_traction_N) &&
                point.max_penetration_mm <= s_.penetration_tolerance * contact_element_size_)
              return true;
            last_force = point.force_traction_N;
            update_multipliers();
          }
        reason = "augmented-Lagrangian multipliers did not settle in " +
                 std::to_string(s_.max_uzawa) + " updates";
        return false;
      }

      /// lambda <- p(g) at every contact node this rank owns.
      void update_multipliers()
      {
        for (unsigned k = 0; k < boundaries_[pass_.slave].nodes.size(); ++k)
          if (boundaries_[pass_.slave].nodes[k].owned)
            pass_.multiplier[k] = pass_.penalty.pressure(
                node_contact(pass_, boundaries_[pass_.slave].nodes[k], solution_).gap,
                pass_.multiplier[k]);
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

      // ------------------------------------------------------ load stepping
      /// Sub-steps from the current overlap to `target`; returns a failure
      /// message (empty on success).  A failed sub-step restores the state.
      std::string advance_to(const double target, const double spacing, ContactCurvePoint &point)
      {
        const double smallest = spacing / std::pow(2.0, s_.max_step_cuts);
        while (std::abs(target - delta_) > 1e-12 * spacing)
          {
            const double         direction = target > delta_ ? 1.0 : -1.0;
            const double         increment = direction * std::min(step_, std::abs(target - delta_));
            const double         next      = delta_ + increment;
            const Vector<double> saved_solution        = solution_;
            const std::vector<double> saved_multiplier = pass_.multiplier;
            predict(next);
            ContactCurvePoint attempt;
            std::string       reason;
            if (solve_load_state(next, attempt, reason))
              {
                previous_       = saved_solution;
                last_increment_ = increment;
                delta_          = next;
                attempt.newton_iterations += point.newton_iterations;
                attempt.substeps = point.substeps + 1;
                point            = attempt;
                if (attempt.newton_iterations <= 6 * attempt.substeps)
                  step_ = std::min(spacing, 1.5 * step_);
                continue;
              }
            solution_        = saved_solution;
            pass_.multiplier = saved_multiplier;
            step_ *= 0.5;
            point.newton_iterations += attempt.newton_iterations;
            if (step_ < smallest)
              {
                std::ostringstream out;
                out << "contact cell: no convergence from overlap " << delta_ << " mm to " << next
                    << " mm after " << s_.max_step_cuts << " step halvings (last: " << reason
                    << ")";
                return out.str();
              }
          }
        delta_ = target; // no round-off drift between reported overlaps
        return "";
      }

      /// Predictor: extrapolate the last increment (the first step
      /// compresses body 0 uniformly, which keeps its contact point in place).
      void predict(const double next)
      {
        if (last_increment_ != 0)
          {
            const double   ratio     = (next - delta_) / last_increment_;
            Vector<double> increment = solution_;
            increment -= previous_;
            solution_.add(ratio, increment);
          }
        else
          for (unsigned dof = 0; dof < solution_.size(); ++dof)
            if (component_[dof] == 1 && body_of_dof_[dof] == 0)
              solution_[dof] = -next * support_point_[dof][1] / s_.radius;
        for (unsigned dof = 0; dof < solution_.size(); ++dof)
          if (cut_body_[dof] >= 0)
            solution_[dof] = cut_body_[dof] == 0 ? -next : 0.0;
      }

      // -------------------------------------------------------------- output
      void write_output(const unsigned index, const double delta)
      {
        if (s_.output_folder.empty() || !s_.write_vtu)
          return;
        const TimerOutput::Scope scope(timer_, "output");
        const DeformedOutput     output{
            dof_handler_,
            s_.degree,
            cell_quadrature_,
            solution_,
            [this](const unsigned body) -> const NeoHookean     &{ return materials_[body]; },
            lambda3_};
        const std::string record =
            write_deformed_vtu(output, s_.output_folder, "cell", index, comm_);
        records_.emplace_back(delta, record);
      }

      void write_pvd() const
      {
        if (rank_ != 0 || records_.empty())
          return;
        std::ostringstream out;
        DataOutBase::write_pvd_record(out, records_);
        write_file_atomically(s_.output_folder / "cell.pvd", out.str());
      }

      const ContactCellSettings    &s_;
      const CurveObserver          &observer_;
      const MPI_Comm                comm_;
      const unsigned                rank_;
      const std::vector<NeoHookean> materials_; ///< per body (material id)

      parallel::shared::Triangulation<2> triangulation_;
      const FESystem<2>                  fe_;
      const MappingQ<2>                  mapping_;
      DoFHandler<2>                      dof_handler_;
      const QGauss<2>                    cell_quadrature_;
      IndexSet                           owned_;
      std::vector<Point<2>>              support_point_; ///< reference position per dof
      std::vector<unsigned>              component_, body_of_dof_;
      std::vector<int>                   cut_body_; ///< body whose cut line holds the y dof, or -1
      std::array<BodyBoundary, 2>        boundaries_; ///< per body: arc faces and nodes
      std::vector<types::global_dof_index> arc_dofs_;
      ContactPass                          pass_;
      AffineConstraints<double>            constraints_;

      PETScWrappers::MPI::SparseMatrix matrix_;
      DirectSolver               linear_solver_{comm_, true}; ///< the tangent: a Hessian, symmetric
      PETScWrappers::MPI::Vector rhs_, update_;
      Vector<double>             solution_, previous_; ///< whole vectors on every rank

      std::vector<double> lambda3_; ///< plane-stress guess per cell quadrature point
      double              force_scale_          = 1;
      double              contact_element_size_ = 1; ///< node spacing at the arc [mm]

      double delta_ = 0, step_ = 0, last_increment_ = 0;

      std::vector<std::pair<double, std::string>> records_;
      std::ostringstream                          timer_stream_;
      TimerOutput                                 timer_;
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
    if (!settings.output_folder.empty())
      {
        std::error_code error;
        std::filesystem::create_directories(settings.output_folder, error);
        if (error)
          throw InputError(settings.output_folder.string(), "cannot create the output folder",
                           "a writable path");
      }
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
