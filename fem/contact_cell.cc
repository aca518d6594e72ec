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
#include "contact_cell.h"

#include "augmented_penalty.h"
#include "common/errors.h"
#include "common/files.h"
#include "neo_hookean.h"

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

#include <chrono>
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
      double      strain_energy  = 0; ///< integral W dA, per unit thickness, quarter
      double      contact_energy = 0;
      double      residual_norm  = 0; ///< free degrees of freedom
      double      reaction       = 0; ///< cut-line force per unit thickness, quarter
      double      traction       = 0; ///< integral of the pressure, same measure
      double      halfwidth      = 0;
      double      penetration    = 0;
      double      peak_pressure  = 0;

      double potential() const { return strain_energy + contact_energy; }
    };

    class ContactCellProblem
    {
    public:
      ContactCellProblem(const ContactCellSettings &settings, const CurveObserver &observer)
        : s_(settings)
        , observer_(observer)
        , comm_(MPI_COMM_WORLD)
        , rank_(Utilities::MPI::this_mpi_process(comm_))
        , material_(settings.body.c1, settings.body.bulk_modulus, settings.plane)
        , triangulation_(comm_)
        , fe_(FE_Q<2>(settings.degree), 2)
        , mapping_(settings.degree)
        , dof_handler_(triangulation_)
        , cell_quadrature_(settings.degree + 1)
        , face_quadrature_(settings.degree + 1)
        , timer_(timer_stream_, TimerOutput::never, TimerOutput::wall_times)
      {}

      ContactCurve run()
      {
        const auto start = std::chrono::steady_clock::now();
        make_mesh();
        setup_system();
        ContactCurve curve;
        curve.dofs    = dof_handler_.n_dofs();
        curve.cells   = triangulation_.n_active_cells();
        curve.penalty = penalty_.epsilon;

        const double spacing = s_.delta_max / s_.points;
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
      void make_mesh()
      {
        const TimerOutput::Scope scope(timer_, "mesh (Gmsh, read)");
        DiskMeshSettings mesh = s_.mesh;
        mesh.radius           = s_.radius;
        mesh.quarter          = true;
        std::filesystem::path file;
        if (rank_ == 0)
          {
            file = s_.output_folder.empty()
                     ? std::filesystem::temp_directory_path() /
                         ("softcrystal_cell_" + std::to_string(::getpid()) + ".msh")
                     : s_.output_folder / "mesh.msh";
            write_disk_mesh(mesh, file);
          }
        file = Utilities::MPI::broadcast(comm_, file.string(), 0);
        read_disk_mesh(file, s_.radius, triangulation_);
        MPI_Barrier(comm_);
        if (rank_ == 0 && s_.output_folder.empty())
          std::filesystem::remove(file);
        triangulation_.refine_global(s_.refinements);
      }

      void setup_system()
      {
        const TimerOutput::Scope scope(timer_, "setup");
        dof_handler_.distribute_dofs(fe_);
        owned_ = dof_handler_.locally_owned_dofs();
        const unsigned n = dof_handler_.n_dofs();

        // Reference coordinates of every degree of freedom (all cells are
        // present on every rank of a shared triangulation).
        reference_coordinate_.assign(n, 0.0);
        const Quadrature<2> support(fe_.get_unit_support_points());
        FEValues<2>         support_values(mapping_, fe_, support, update_quadrature_points);
        std::vector<types::global_dof_index> dofs(fe_.n_dofs_per_cell());
        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            support_values.reinit(cell);
            cell->get_dof_indices(dofs);
            for (unsigned i = 0; i < dofs.size(); ++i)
              {
                const unsigned component = fe_.system_to_component_index(i).first;
                reference_coordinate_[dofs[i]] = support_values.quadrature_point(i)[component];
              }
          }

        // Dirichlet: u_x = 0 on the symmetry line, u_y prescribed on the cut.
        const ComponentMask x_only = fe_.component_mask(FEValuesExtractors::Scalar(0));
        const ComponentMask y_only = fe_.component_mask(FEValuesExtractors::Scalar(1));
        const IndexSet symmetry_x =
          DoFTools::extract_boundary_dofs(dof_handler_, x_only, {boundary::symmetry});
        cut_y_ = DoFTools::extract_boundary_dofs(dof_handler_, y_only, {boundary::cut});
        is_cut_y_.assign(n, false);
        for (const auto dof : cut_y_)
          is_cut_y_[dof] = true;
        constraints_.clear();
        for (const auto dof : symmetry_x)
          constraints_.add_line(dof);
        for (const auto dof : cut_y_)
          constraints_.add_line(dof);
        constraints_.close();

        // Each rank sees the couplings of its own cells; rows it owns may
        // also receive entries from the other ranks' cells.
        IndexSet relevant;
        DoFTools::extract_locally_relevant_dofs(dof_handler_, relevant);
        DynamicSparsityPattern dsp(relevant);
        DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
        SparsityTools::distribute_sparsity_pattern(dsp, owned_, comm_, relevant);
        matrix_.reinit(owned_, owned_, dsp, comm_);
        rhs_.reinit(owned_, comm_);
        update_.reinit(owned_, comm_);
        solution_.reinit(n);
        previous_.reinit(n);

        lambda3_.assign(triangulation_.n_active_cells() * cell_quadrature_.size(), 1.0);
        face_offset_.assign(triangulation_.n_active_cells() * GeometryInfo<2>::faces_per_cell, -1);
        double smallest_face = INFINITY;
        unsigned offset      = 0;
        for (const auto &cell : triangulation_.active_cell_iterators())
          for (const unsigned f : cell->face_indices())
            if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == boundary::contact)
              {
                smallest_face = std::min(smallest_face, cell->face(f)->measure());
                face_offset_[cell->active_cell_index() * GeometryInfo<2>::faces_per_cell + f] =
                  offset;
                offset += face_quadrature_.size();
              }
        multiplier_.assign(offset, 0.0);
        const double nu = s_.body.poisson_ratio();
        const double modulus =
          s_.body.youngs_modulus() / (s_.plane == Plane::strain ? 1 - nu * nu : 1.0);
        contact_element_size_ = smallest_face / s_.degree;
        penalty_.epsilon      = s_.penalty_factor * modulus / contact_element_size_;
        force_scale_     = modulus * s_.radius;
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
        const auto  flags = update_gradients | update_JxW_values;
        FEValues<2> values(mapping_, fe_, cell_quadrature_, flags);
        FEFaceValues<2> face_values(mapping_, fe_, face_quadrature_,
                                    update_values | update_quadrature_points | update_JxW_values);
        const FEValuesExtractors::Vector displacement(0);
        const unsigned                   n_dofs = fe_.n_dofs_per_cell();
        const unsigned                   n_q    = cell_quadrature_.size();
        FullMatrix<double>               cell_matrix(n_dofs, n_dofs);
        Vector<double>                   cell_rhs(n_dofs);
        std::vector<types::global_dof_index> dofs(n_dofs);
        std::vector<Tensor<2, 2>>        gradients(n_q), shape_gradients(n_dofs),
          tangent_times_gradient(n_dofs);
        std::vector<Tensor<1, 2>> face_displacements(face_quadrature_.size()),
          shape_values(n_dofs);

        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            if (!cell->is_locally_owned() || !e.valid)
              continue;
            values.reinit(cell);
            cell->get_dof_indices(dofs);
            cell_matrix = 0;
            cell_rhs    = 0;
            values[displacement].get_function_gradients(u, gradients);
            for (unsigned q = 0; q < n_q && e.valid; ++q)
              {
                const Tensor<2, 2> F = unit_symmetric_tensor<2>() + gradients[q];
                double &lambda3      = lambda3_[cell->active_cell_index() * n_q + q];
                MaterialResponse r;
                try
                  {
                    r = material_.response(F, lambda3);
                  }
                catch (const NumericalError &error)
                  {
                    e.valid = false;
                    e.error = error.what();
                    break;
                  }
                lambda3         = r.lambda3;
                const double dx = values.JxW(q);
                e.strain_energy += r.energy * dx;
                for (unsigned i = 0; i < n_dofs; ++i)
                  {
                    shape_gradients[i] = values[displacement].gradient(i, q);
                    cell_rhs(i) -= scalar_product(r.piola, shape_gradients[i]) * dx;
                  }
                if (with_matrix)
                  {
                    for (unsigned j = 0; j < n_dofs; ++j)
                      tangent_times_gradient[j] =
                        double_contract<2, 0, 3, 1>(r.tangent, shape_gradients[j]);
                    for (unsigned i = 0; i < n_dofs; ++i)
                      for (unsigned j = 0; j < n_dofs; ++j)
                        cell_matrix(i, j) +=
                          scalar_product(shape_gradients[i], tangent_times_gradient[j]) * dx;
                  }
              }
            if (!e.valid)
              continue;
            for (const unsigned f : cell->face_indices())
              {
                const int offset =
                  face_offset_[cell->active_cell_index() * GeometryInfo<2>::faces_per_cell + f];
                if (offset < 0)
                  continue;
                face_values.reinit(cell, f);
                face_values[displacement].get_function_values(u, face_displacements);
                for (unsigned q = 0; q < face_quadrature_.size(); ++q)
                  {
                    const Point<2> x = face_values.quadrature_point(q) + face_displacements[q];
                    const RigidObstacle::Contact c = s_.obstacle.at(x);
                    const double multiplier = multiplier_[offset + q];
                    const double p          = penalty_.pressure(c.gap, multiplier);
                    const double ds         = face_values.JxW(q);
                    e.contact_energy += penalty_.potential(c.gap, multiplier) * ds;
                    if (p <= 0)
                      continue;
                    e.traction += p * c.normal[1] * ds;
                    e.peak_pressure = std::max(e.peak_pressure, p);
                    e.halfwidth     = std::max(e.halfwidth, std::abs(x[0]));
                    e.penetration   = std::max(e.penetration, -c.gap);
                    for (unsigned i = 0; i < n_dofs; ++i)
                      {
                        shape_values[i] = face_values[displacement].value(i, q);
                        cell_rhs(i) += p * (c.normal * shape_values[i]) * ds;
                      }
                    if (with_matrix)
                      for (unsigned i = 0; i < n_dofs; ++i)
                        for (unsigned j = 0; j < n_dofs; ++j)
                          cell_matrix(i, j) +=
                            (penalty_.stiffness(c.gap, multiplier) * (c.normal * shape_values[i]) *
                               (c.normal * shape_values[j]) -
                             p * (shape_values[i] * (c.normal_derivative * shape_values[j]))) *
                            ds;
                  }
              }
            for (unsigned i = 0; i < n_dofs; ++i)
              if (is_cut_y_[dofs[i]])
                e.reaction += cell_rhs(i);
            if (with_matrix)
              constraints_.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix_, rhs_);
            else
              constraints_.distribute_local_to_global(cell_rhs, dofs, rhs_);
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
        e.residual_norm  = rhs_.l2_norm();
        e.strain_energy  = Utilities::MPI::sum(e.strain_energy, comm_);
        e.contact_energy = Utilities::MPI::sum(e.contact_energy, comm_);
        e.reaction       = Utilities::MPI::sum(e.reaction, comm_);
        e.traction       = Utilities::MPI::sum(e.traction, comm_);
        e.halfwidth      = Utilities::MPI::max(e.halfwidth, comm_);
        e.penetration    = Utilities::MPI::max(e.penetration, comm_);
        e.peak_pressure  = Utilities::MPI::max(e.peak_pressure, comm_);
        if (!std::isfinite(e.potential()) || !std::isfinite(e.residual_norm))
          {
            e.valid = false;
            e.error = "non-finite energy or residual";
          }
        return e;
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
      struct NewtonReport
      {
        bool        converged  = false;
        unsigned    iterations = 0;
        std::string reason;
        Evaluation  state; ///< at the returned solution
      };

      NewtonReport newton()
      {
        NewtonReport report;
        Evaluation   current = assemble(solution_, true);
        const double tolerance = s_.newton_tolerance * force_scale_;
        for (;;)
          {
            if (!current.valid)
              {
                report.reason = current.error;
                return report;
              }
            if (current.residual_norm <= tolerance)
              {
                report.converged = true;
                report.state     = current;
                return report;
              }
            if (report.iterations == s_.max_newton)
              {
                report.reason = "Newton did not converge in " + std::to_string(s_.max_newton) +
                                " iterations (residual " + short_string(current.residual_norm) +
                                " N/mm, tolerance " + short_string(tolerance) + ")";
                return report;
              }
            ++report.iterations;
            {
              const TimerOutput::Scope scope(timer_, "linear solve (MUMPS)");
              SolverControl            control(1, 0);
              PETScWrappers::SparseDirectMUMPS solver(control, comm_);
              solver.solve(matrix_, update_, rhs_);
            }
            const Vector<double> step(update_); // every rank gets the whole update
            // Energy line search (Armijo), accepting also a plain residual
            // decrease: near convergence the potential stops resolving.
            const double slope     = -(rhs_ * update_); // dPi/dalpha at 0
            const double potential = current.potential();
            const double residual  = current.residual_norm;
            const Vector<double> start = solution_;
            double               alpha = 1;
            Evaluation           trial;
            for (unsigned halving = 0;; ++halving)
              {
                solution_ = start;
                solution_.add(alpha, step);
                trial = assemble(solution_, true);
                const bool decrease =
                  trial.valid &&
                  (trial.potential() <= potential + 1e-4 * alpha * std::min(slope, 0.0) ||
                   trial.residual_norm <= (1 - 1e-4 * alpha) * residual);
                if (decrease || halving == 10)
                  break;
                alpha *= 0.5;
              }
            if (!trial.valid)
              {
                report.reason = trial.error;
                solution_     = start;
                return report;
              }
            current = trial;
          }
      }

      /// Uzawa loop at one cut-line displacement; the point is measured
      /// with the multipliers of its last Newton solve.
      bool solve_load_state(const double delta, ContactCurvePoint &point, std::string &reason)
      {
        double last_force = NAN;
        for (unsigned k = 0; k < s_.max_uzawa; ++k)
          {
            const NewtonReport newton_report = newton();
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

      /// lambda <- p(g) at every contact point of this rank.
      void update_multipliers()
      {
        FEFaceValues<2> face_values(mapping_, fe_, face_quadrature_,
                                    update_values | update_quadrature_points);
        const FEValuesExtractors::Vector displacement(0);
        std::vector<Tensor<1, 2>> u(face_quadrature_.size());
        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            for (const unsigned f : cell->face_indices())
              {
                const int offset =
                  face_offset_[cell->active_cell_index() * GeometryInfo<2>::faces_per_cell + f];
                if (offset < 0)
                  continue;
                face_values.reinit(cell, f);
                face_values[displacement].get_function_values(solution_, u);
                for (unsigned q = 0; q < face_quadrature_.size(); ++q)
                  {
                    const double gap =
                      s_.obstacle.at(face_values.quadrature_point(q) + u[q]).gap;
                    double &multiplier = multiplier_[offset + q];
                    multiplier         = penalty_.pressure(gap, multiplier);
                  }
              }
          }
      }

      void measure(const double delta, const Evaluation &e, ContactCurvePoint &point) const
      {
        const double whole = 2 * s_.thickness; // mirror half and thickness
        point.overlap_mm           = delta;
        point.force_N              = whole * e.reaction;
        point.force_traction_N     = whole * e.traction;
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
            const double direction = target > delta_ ? 1.0 : -1.0;
            const double increment =
              direction * std::min(step_, std::abs(target - delta_));
            const double next = delta_ + increment;
            const Vector<double>  saved_solution   = solution_;
            const std::vector<double> saved_multiplier = multiplier_;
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
            solution_   = saved_solution;
            multiplier_ = saved_multiplier;
            step_ *= 0.5;
            point.newton_iterations += attempt.newton_iterations;
            if (step_ < smallest)
              {
                std::ostringstream out;
                out << "contact cell: no convergence from overlap " << delta_ << " mm to "
                    << next << " mm after " << s_.max_step_cuts
                    << " step halvings (last: " << reason << ")";
                return out.str();
              }
          }
        delta_ = target; // no round-off drift between reported overlaps
        return "";
      }

      /// Predictor: extrapolate the last increment (the first step uses a
      /// uniform compression, which keeps the contact point on the wall).
      void predict(const double next)
      {
        if (last_increment_ != 0)
          {
            const double ratio = (next - delta_) / last_increment_;
            Vector<double> increment = solution_;
            increment -= previous_;
            solution_.add(ratio, increment);
          }
        else
          for (unsigned dof = 0; dof < solution_.size(); ++dof)
            if (fe_component(dof) == 1)
              solution_[dof] = -next * reference_coordinate_[dof] / s_.radius;
        for (const auto dof : cut_y_)
          solution_[dof] = -next;
      }

      unsigned fe_component(const unsigned dof) const
      {
        if (component_.empty())
          {
            component_.assign(dof_handler_.n_dofs(), 0);
            std::vector<types::global_dof_index> dofs(fe_.n_dofs_per_cell());
            for (const auto &cell : dof_handler_.active_cell_iterators())
              {
                cell->get_dof_indices(dofs);
                for (unsigned i = 0; i < dofs.size(); ++i)
                  component_[dofs[i]] = fe_.system_to_component_index(i).first;
              }
          }
        return component_[dof];
      }

      // -------------------------------------------------------------- output
      void write_output(const unsigned index, const double delta)
      {
        if (s_.output_folder.empty() || !s_.write_vtu)
          return;
        const TimerOutput::Scope scope(timer_, "output");
        const unsigned n_cells = triangulation_.n_active_cells();
        Vector<float>  sxx(n_cells), syy(n_cells), sxy(n_cells), mises(n_cells), jac(n_cells),
          lambda3(n_cells), rank(n_cells);
        FEValues<2> values(mapping_, fe_, cell_quadrature_, update_gradients | update_JxW_values);
        const FEValuesExtractors::Vector displacement(0);
        std::vector<Tensor<2, 2>>        gradients(cell_quadrature_.size());
        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            values.reinit(cell);
            values[displacement].get_function_gradients(solution_, gradients);
            Tensor<2, 3> sigma;
            double       area = 0, J = 0, stretch = 0;
            for (unsigned q = 0; q < cell_quadrature_.size(); ++q)
              {
                const MaterialResponse r = material_.response(
                  unit_symmetric_tensor<2>() + gradients[q],
                  lambda3_[cell->active_cell_index() * cell_quadrature_.size() + q]);
                sigma += r.cauchy * values.JxW(q);
                J += r.J * values.JxW(q);
                stretch += r.lambda3 * values.JxW(q);
                area += values.JxW(q);
              }
            sigma /= area;
            const unsigned c = cell->active_cell_index();
            sxx[c]           = sigma[0][0];
            syy[c]           = sigma[1][1];
            sxy[c]           = sigma[0][1];
            const Tensor<2, 3> deviator = sigma - trace(sigma) / 3 * unit_symmetric_tensor<3>();
            mises[c]   = std::sqrt(1.5 * scalar_product(deviator, deviator));
            jac[c]     = J / area;
            lambda3[c] = stretch / area;
            rank[c]    = rank_;
          }
        const MappingQEulerian<2, Vector<double>> deformed(s_.degree, dof_handler_, solution_);
        DataOut<2> out;
        out.attach_dof_handler(dof_handler_);
        out.add_data_vector(solution_, std::vector<std::string>(2, "displacement_mm"),
                            DataOut<2>::type_dof_data,
                            std::vector<DataComponentInterpretation::DataComponentInterpretation>(
                              2, DataComponentInterpretation::component_is_part_of_vector));
        out.add_data_vector(sxx, "sigma_xx_MPa");
        out.add_data_vector(syy, "sigma_yy_MPa");
        out.add_data_vector(sxy, "sigma_xy_MPa");
        out.add_data_vector(mises, "von_mises_MPa");
        out.add_data_vector(jac, "J");
        out.add_data_vector(lambda3, "lambda3");
        out.add_data_vector(rank, "mpi_rank");
        out.build_patches(deformed, s_.degree, DataOut<2>::curved_inner_cells);
        const std::string record = out.write_vtu_with_pvtu_record(
          s_.output_folder.string() + "/", "cell", index, comm_, 3);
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

      const ContactCellSettings &s_;
      const CurveObserver       &observer_;
      const MPI_Comm             comm_;
      const unsigned             rank_;
      const NeoHookean           material_;

      parallel::shared::Triangulation<2> triangulation_;
      const FESystem<2>                  fe_;
      const MappingQ<2>                  mapping_;
      DoFHandler<2>                      dof_handler_;
      const QGauss<2>                    cell_quadrature_;
      const QGaussLobatto<1>             face_quadrature_;
      IndexSet                           owned_, cut_y_;
      std::vector<bool>                  is_cut_y_;
      std::vector<double>                reference_coordinate_;
      mutable std::vector<unsigned>      component_;
      AffineConstraints<double>          constraints_;

      PETScWrappers::MPI::SparseMatrix matrix_;
      PETScWrappers::MPI::Vector       rhs_, update_;
      Vector<double>                   solution_, previous_; ///< whole vectors on every rank

      std::vector<double> lambda3_;     ///< plane-stress guess per cell quadrature point
      std::vector<int>    face_offset_; ///< cell face -> first contact point, or -1
      std::vector<double> multiplier_;  ///< contact multipliers [MPa]
      AugmentedPenalty    penalty_;
      double              force_scale_ = 1;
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
      require(s.delta_max > 0 && s.delta_max <= 0.8 * s.radius,
              "delta-max = " + short_string(s.delta_max) + " mm",
              "0 < delta-max <= 0.8 R = " + short_string(0.8 * s.radius) + " mm");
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
            << exact_string(p.force_traction_N) << ',' << exact_string(p.contact_halfwidth_mm)
            << ',' << exact_string(p.max_penetration_mm) << ','
            << exact_string(p.peak_pressure_MPa) << ',' << exact_string(p.elastic_energy_mJ)
            << ',' << p.newton_iterations << ',' << p.uzawa_iterations << ',' << p.substeps
            << '\n';
    }
  } // namespace

  std::string curve_csv(const std::vector<ContactCurvePoint> &points)
  {
    std::ostringstream out;
    out << "overlap_mm,force_N,force_traction_N,contact_halfwidth_mm,max_penetration_mm,"
           "peak_pressure_MPa,elastic_energy_mJ,newton_iterations,uzawa_iterations,substeps\n";
    append_rows(out, points);
    return out.str();
  }
} // namespace softcrystal
