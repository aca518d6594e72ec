// The FE multi-contact cell (see multi_contact_cell.h).
//
// The algorithm, per reported overlap (run()):
//   sub-step the moving indenters' overlap towards it (load_stepper.h);
//   for each sub-step
//     predict u by extrapolating the last increment (the first moves each
//       deformable indenter rigidly), its cut placed exactly,
//     Uzawa (load_state_solve.h): Newton at fixed multipliers, then
//            lambda <- p(g), until no indenter's force changes;
//     a failed Newton or an inverted element halves the sub-step;
//   measure each indenter's force and write the state.
// The potential, at fixed multipliers and per unit thickness:
//   Pi(u) = integral W(F) dA + sum_k integral_rim psi(g_k(u)) dS,
// g_k the gap of a rim point to indenter k at the current overlap (to a
// deformable indenter: of the slave body's node to the master's arc), and
// the strain energy of every body.
#include "fem/multi_contact_cell.h"

#include "common/errors.h"
#include "fem/body_boundary.h"
#include "fem/contact_checkpoint.h"
#include "fem/contact_set.h"
#include "fem/elastic_cell.h"
#include "fem/fe_bodies.h"
#include "fem/levenberg_marquardt.h"
#include "fem/load_state_solve.h"
#include "fem/load_stepper.h"
#include "fem/neo_hookean.h"
#include "fem/newton.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    using namespace dealii;

    /// Angular distance in [0, pi].
    double angle_between(const double a, const double b)
    {
      return std::abs(std::remainder(a - b, 2 * M_PI));
    }

    /// Where a deformable indenter may touch the disk, seen from the disk's
    /// centre: the contact arc of a pair pressed to 0.5 R spans less than
    /// 45 degrees either side; 80 leaves room for the bulge.
    constexpr double near_angle = 80 * M_PI / 180;

    struct Evaluation
    {
      bool                      valid = true;
      std::string               error;
      double                    strain_energy  = 0; ///< per unit thickness
      double                    contact_energy = 0;
      double                    residual_norm  = 0;
      double                    penetration    = 0;
      std::vector<Tensor<1, 2>> force; ///< on the disk from each indenter, per unit thickness

      double potential() const { return strain_energy + contact_energy; }
    };

    /// Indenter k's frame: origin at its surface point nearest the disk
    /// centre, y towards the centre, so that RigidObstacle (the cell's
    /// counter-body below a disk whose contact point is the origin)
    /// describes it unchanged.
    struct IndenterFrame
    {
      Tensor<1, 2> origin, x_axis, y_axis;

      IndenterFrame(const double angle, const double distance)
      {
        const Tensor<1, 2> e{{std::cos(angle), std::sin(angle)}};
        origin = distance * e;
        y_axis = -e;
        x_axis = Tensor<1, 2>{{-e[1], e[0]}};
      }
      RigidObstacle::Contact at(const RigidObstacle &shape, const std::array<double, 2> &x) const
      {
        const Tensor<1, 2>           d{{x[0] - origin[0], x[1] - origin[1]}};
        const RigidObstacle::Contact local = shape.at(Point<2>(d * x_axis, d * y_axis));
        RigidObstacle::Contact       world;
        world.gap                  = local.gap;
        world.normal               = local.normal[0] * x_axis + local.normal[1] * y_axis;
        const Tensor<1, 2> axes[2] = {x_axis, y_axis};
        for (unsigned a = 0; a < 2; ++a)
          for (unsigned b = 0; b < 2; ++b)
            world.normal_derivative +=
                local.normal_derivative[a][b] * outer_product(axes[a], axes[b]);
        return world;
      }
    };

    class MultiContactCellProblem
    {
    public:
      MultiContactCellProblem(const MultiContactCellSettings &settings,
                              const MultiContactObserver     &observer)
        : s_(settings)
        , observer_(observer)
        , body_of_indenter_(indenter_bodies(settings))
        , materials_(body_materials(settings))
        , bodies_(MPI_COMM_WORLD, settings.degree)
        , contact_(boundaries_, bodies_.dofs, master_surface(settings), settings.degree,
                   [this](const unsigned k, const std::array<double, 2> &x) {
                     return frames_[k].at(s_.indenters[k].shape, x);
                   })
        , stepper_(settings.delta_max / settings.points, settings.max_step_cuts)
        , newton_step_(settings.newton_shift, settings.max_shift_increases)
      {
      }

      /// Rigid indenters need no master surface; a deformable one meets the
      /// disk's closed rim as the C1 spline (the FE crystal's): on the FE
      /// faces a slave node at a kink between two finds no equilibrium (the
      /// residual stalls at the jump), and two soft faces flip it there.
      static MasterSurface master_surface(const MultiContactCellSettings &s)
      {
        return std::any_of(s.indenters.begin(), s.indenters.end(),
                           [](const Indenter &k) { return k.deformable(); })
                   ? MasterSurface::spline_loop
                   : MasterSurface::faces;
      }

      /// Body 0 is the disk; the deformable indenters follow in their order
      /// (the materials, the meshes, the boundaries), the rigid ones have -1.
      static std::vector<int> indenter_bodies(const MultiContactCellSettings &s)
      {
        std::vector<int> bodies;
        int              next = 1;
        for (const Indenter &indenter : s.indenters)
          bodies.push_back(indenter.deformable() ? next++ : -1);
        return bodies;
      }

      static std::vector<NeoHookean> body_materials(const MultiContactCellSettings &s)
      {
        std::vector<NeoHookean> materials = {NeoHookean(s.body.c1, s.body.bulk_modulus, s.plane)};
        for (const Indenter &indenter : s.indenters)
          if (indenter.deformable())
            materials.emplace_back(indenter.material->c1, indenter.material->bulk_modulus, s.plane);
        return materials;
      }

      MultiContactCurve run()
      {
        const auto start = std::chrono::steady_clock::now();
        make_mesh();
        setup_system();
        MultiContactCurve curve;
        curve.dofs  = bodies_.dof_handler.n_dofs();
        curve.cells = bodies_.triangulation.n_active_cells();
        for (unsigned k = 1; k <= s_.points; ++k)
          {
            point_                    = MultiContactPoint();
            const std::string failure = stepper_.advance_to(k * s_.delta_max / s_.points, *this);
            if (!failure.empty())
              {
                curve.failure = failure;
                break;
              }
            curve.points.push_back(point_);
            write_output(k, point_.overlap_mm);
            if (observer_ && bodies_.rank() == 0)
              observer_(point_, double(k) / s_.points);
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
        if (stepper_.started())
          stepper_.extrapolate(solution_, next);
        else
          move_deformable_indenters_rigidly(next);
        place_indenters(next);
        place_cuts(next);
        MultiContactPoint attempt;
        std::string       reason;
        const bool        converged = solve_load_state(attempt, reason);
        return record_attempt(point_, attempt, converged, reason);
      }

      std::string failure(const double from, const double to, const std::string &reason) const
      {
        std::ostringstream out;
        out << "multi-contact cell: no convergence from overlap " << from << " mm to " << to
            << " mm after " << s_.max_step_cuts << " step halvings (last: " << reason << ")";
        return out.str();
      }

    private:
      /// The moving indenters at `overlap` (held ones at 0): their frames,
      /// which every rim node's gap is measured in.
      void place_indenters(const double overlap)
      {
        overlap_ = overlap;
        frames_.clear();
        for (const Indenter &indenter : s_.indenters)
          frames_.emplace_back(indenter.angle, s_.radius - (indenter.held ? 0.0 : overlap));
      }

      /// The unit vector from the disk's centre towards indenter k.
      Tensor<1, 2> direction(const unsigned k) const
      {
        return Tensor<1, 2>{{std::cos(s_.indenters[k].angle), std::sin(s_.indenters[k].angle)}};
      }
      double overlap_of(const unsigned k, const double overlap) const
      {
        return s_.indenters[k].held ? 0.0 : overlap;
      }

      void make_mesh()
      {
        const TimerOutput::Scope scope(bodies_.timer, "mesh (Gmsh, read)");
        FullDiskMeshSettings     mesh = s_.mesh;
        mesh.radius                   = s_.radius;
        mesh.pin_points               = true;
        mesh.contact_angles.clear();
        for (const Indenter &indenter : s_.indenters)
          mesh.contact_angles.push_back(indenter.angle);
        std::vector<std::filesystem::path> files;
        std::vector<PlacedHalfDisk>        halves;
        if (bodies_.rank() == 0)
          {
            files.push_back(FeBodies::mesh_file(s_.output_folder, "softcrystal_multi", "mesh.msh"));
            write_full_disk_mesh(mesh, files.back());
          }
        for (unsigned k = 0; k < s_.indenters.size(); ++k)
          if (body_of_indenter_[k] >= 0) // in body order: body k is halves[k - 1]
            {
              const double     r = s_.indenters[k].shape.radius, R = s_.radius;
              DiskMeshSettings half;
              half.radius  = r;
              half.quarter = false;
              // The full disk's mesh asks Gmsh for twice its sizes (subdivision
              // halves the edges), the half disk's for its own: the same
              // element sizes in mm are twice the disk's relative sizes.
              const double to_half = 2 * R / r;
              const double finer   = to_half / s_.indenter_mesh_refinement;
              half.contact_size    = finer * s_.mesh.contact_size;
              half.far_size        = std::max(to_half * s_.mesh.centre_size, half.contact_size);
              // Its arc nodes are the slaves: finer than the disk's rim all
              // along it, where the contact spreads.
              half.arc_size = std::min(finer * s_.mesh.boundary_size, half.far_size);
              half.grading  = s_.mesh.grading * R / r;
              std::filesystem::path file;
              if (bodies_.rank() == 0)
                {
                  file = FeBodies::mesh_file(s_.output_folder, "softcrystal_multi",
                                             "mesh_indenter_" + std::to_string(k) + ".msh");
                  write_disk_mesh(half, file);
                  files.push_back(file);
                }
              const Point<2> contact_point(s_.radius * direction(k));
              halves.push_back({file, r, contact_point, s_.indenters[k].angle});
            }
        const MPI_Comm comm = bodies_.comm();
        const auto     disk = Utilities::MPI::broadcast(
                comm, bodies_.rank() == 0 ? files.front().string() : std::string(), 0);
        for (PlacedHalfDisk &half : halves)
          half.file = Utilities::MPI::broadcast(comm, half.file.string(), 0);
        read_multi_contact_cell_mesh(disk, halves, bodies_.triangulation);
        MPI_Barrier(comm);
        if (bodies_.rank() == 0 && s_.output_folder.empty())
          for (const auto &file : files)
            std::filesystem::remove(file);
        bodies_.triangulation.refine_global(s_.refinements);
      }

      /// The dofs at a mesh vertex (x then y), found by position.
      std::array<types::global_dof_index, 2> dofs_at(const Point<2> &p) const
      {
        std::array<types::global_dof_index, 2> found{};
        std::array<bool, 2>                    seen{};
        const DofTable                        &dofs = bodies_.dofs;
        for (types::global_dof_index i = 0; i < dofs.support_point.size(); ++i)
          if (dofs.support_point[i].distance(p) < 1e-9 * s_.radius)
            {
              found[dofs.component[i]] = i;
              seen[dofs.component[i]]  = true;
            }
        if (!seen[0] || !seen[1])
          throw NumericalError("multi-contact cell: no mesh node at (" + short_string(p[0]) + ", " +
                               short_string(p[1]) + ") mm to pin the disk");
        return found;
      }

      void setup_system()
      {
        const TimerOutput::Scope scope(bodies_.timer, "setup");
        bodies_.distribute_dofs();
        std::vector<Point<2>> centres = {Point<2>()};
        for (unsigned k = 0; k < s_.indenters.size(); ++k)
          if (body_of_indenter_[k] >= 0)
            centres.emplace_back((s_.radius + s_.indenters[k].shape.radius) * direction(k));
        // The pin: the centre fixed, (R/2, 0) held in y (the rigid rotation).
        const auto                 centre      = dofs_at(Point<2>());
        const auto                 pin         = dofs_at(Point<2>(s_.radius / 2, 0));
        AffineConstraints<double> &constraints = bodies_.constraints;
        constraints.clear();
        constraints.add_line(centre[0]);
        constraints.add_line(centre[1]);
        constraints.add_line(pin[1]);
        constrain_cuts(constraints);
        constraints.close();

        boundaries_ = collect_body_boundaries(
            bodies_.dof_handler, bodies_.mapping, s_.degree, bodies_.dofs.support_point,
            bodies_.owned,
            [](const DoFHandler<2>::active_cell_iterator &cell, const unsigned f) {
              const unsigned b = cell->material_id();
              return b == 0 || cell->face(f)->boundary_id() == body_boundary(b, boundary::contact)
                         ? int(b)
                         : -1;
            },
            centres);
        std::vector<ContactCandidate> candidates;
        for (unsigned k = 0; k < s_.indenters.size(); ++k)
          candidates.push_back(candidate(k));
        contact_.set_candidates(candidates);
        place_indenters(0);
        force_scale_     = plane_modulus(s_.body, s_.plane) * s_.radius;
        contact_spacing_ = INFINITY;
        for (const ContactCandidate &c : candidates)
          contact_spacing_ = std::min(contact_spacing_, boundaries_[c.slave].node_spacing);

        solution_.reinit(bodies_.dof_handler.n_dofs());
        IndexSet relevant;
        DoFTools::extract_locally_relevant_dofs(bodies_.dof_handler, relevant);
        DynamicSparsityPattern dsp(relevant);
        DoFTools::make_sparsity_pattern(bodies_.dof_handler, dsp, constraints, false);
        contact_.add_couplings(dsp, bodies_.owned, solution_);
        bodies_.reinit_matrix(dsp, relevant);
      }

      /// Indenter k's contact: every rim node against a rigid one; a
      /// deformable one's arc nodes against the disk's rim within 80
      /// degrees of theta_k, the penalty from the softer of the two.
      ContactCandidate candidate(const unsigned k) const
      {
        const Indenter  &indenter = s_.indenters[k];
        ContactCandidate c;
        double           modulus = plane_modulus(s_.body, s_.plane);
        if (!indenter.deformable())
          {
            c.master = -1 - int(k);
            for (unsigned n = 0; n < boundaries_.front().nodes.size(); ++n)
              c.nodes.push_back(n);
          }
        else
          {
            c.slave  = body_of_indenter_[k];
            c.master = 0;
            for (unsigned n = 0; n < boundaries_[c.slave].nodes.size(); ++n)
              c.nodes.push_back(n);
            const BodyBoundary &rim = boundaries_.front();
            for (unsigned f = 0; f < rim.faces.size(); ++f)
              {
                const Point<2> &x = bodies_.dofs.support_point[rim.faces[f].x_dof.front()];
                if (angle_between(std::atan2(x[1], x[0]), indenter.angle) < near_angle)
                  c.faces.push_back(f);
              }
            modulus = std::min(modulus, plane_modulus(*indenter.material, s_.plane));
          }
        c.penalty.epsilon = s_.penalty_factor * modulus / boundaries_[c.slave].node_spacing;
        return c;
      }

      /// A deformable indenter's cut moves rigidly along e: n . u = -delta
      /// at each of its nodes (the larger component of e dependent, so the
      /// constraint u_d = slope u_i + delta / e_d is well conditioned), and
      /// the node nearest its centre is held across (u = -delta e).  The
      /// constraints are homogeneous (they bind the Newton update);
      /// place_cuts sets the values.
      void constrain_cuts(AffineConstraints<double> &constraints)
      {
        cut_nodes_.clear();
        const DofTable &dofs = bodies_.dofs;
        std::map<std::pair<unsigned, std::array<double, 2>>, std::array<types::global_dof_index, 2>>
                                     nodes; // (body, support point) -> x, y dofs
        std::set<types::boundary_id> cut_ids;
        for (unsigned b = 1; b < materials_.size(); ++b)
          cut_ids.insert(body_boundary(b, boundary::cut));
        const IndexSet cut =
            DoFTools::extract_boundary_dofs(bodies_.dof_handler, ComponentMask(), cut_ids);
        for (const auto dof : cut)
          {
            const Point<2> &x                                          = dofs.support_point[dof];
            nodes[{dofs.body[dof], {x[0], x[1]}}][dofs.component[dof]] = dof;
          }
        for (unsigned k = 0; k < s_.indenters.size(); ++k)
          {
            if (body_of_indenter_[k] < 0)
              continue;
            const Tensor<1, 2> e = direction(k);
            const Point<2>     centre((s_.radius + s_.indenters[k].shape.radius) * e);
            const unsigned     b       = body_of_indenter_[k];
            const unsigned     d       = std::abs(e[1]) >= std::abs(e[0]) ? 1 : 0;
            double             nearest = INFINITY;
            std::size_t        held    = 0;
            const std::size_t  first   = cut_nodes_.size();
            for (const auto &[key, xy] : nodes)
              if (key.first == b)
                {
                  CutNode node;
                  node.indenter         = k;
                  node.dependent        = xy[d];
                  node.independent      = xy[1 - d];
                  node.slope            = -e[1 - d] / e[d];
                  node.per_overlap      = -1 / e[d];
                  const double distance = Point<2>(key.second[0], key.second[1]).distance(centre);
                  if (distance < nearest)
                    {
                      nearest = distance;
                      held    = cut_nodes_.size();
                    }
                  cut_nodes_.push_back(node);
                }
            if (cut_nodes_.size() == first)
              throw NumericalError("multi-contact cell: indenter " +
                                   indenter_label(s_.indenters[k]) + " has no cut nodes");
            // The held node: both components prescribed, u = -delta e.
            CutNode &pinned    = cut_nodes_[held];
            pinned.slope       = 0;
            pinned.per_overlap = -e[d];
            CutNode across     = pinned;
            across.dependent   = pinned.independent;
            across.per_overlap = -e[1 - d];
            cut_nodes_.push_back(across);
          }
        for (const CutNode &node : cut_nodes_)
          {
            constraints.add_line(node.dependent);
            if (node.slope != 0)
              constraints.add_entry(node.dependent, node.independent, node.slope);
          }
      }

      /// The cut nodes at the moving indenters' overlap.
      void place_cuts(const double overlap)
      {
        for (const CutNode &node : cut_nodes_)
          solution_[node.dependent] = node.slope * solution_[node.independent] +
                                      node.per_overlap * overlap_of(node.indenter, overlap);
      }

      /// The first sub-step's predictor: each deformable indenter moved as
      /// a whole by -delta e_k.
      void move_deformable_indenters_rigidly(const double overlap)
      {
        const DofTable &dofs = bodies_.dofs;
        for (unsigned k = 0; k < s_.indenters.size(); ++k)
          if (body_of_indenter_[k] >= 0)
            for (types::global_dof_index i = 0; i < solution_.size(); ++i)
              if (dofs.body[i] == unsigned(body_of_indenter_[k]))
                solution_[i] = -overlap_of(k, overlap) * direction(k)[dofs.component[i]];
      }

      Evaluation assemble(const Vector<double> &u, const bool with_matrix)
      {
        const TimerOutput::Scope scope(bodies_.timer,
                                       with_matrix ? "assembly" : "assembly (residual)");
        bodies_.begin_assembly(with_matrix);
        Evaluation          e;
        const CellsAssembly cells = bodies_.assemble_cells(
            u, with_matrix, update_gradients | update_JxW_values,
            [this](const unsigned body) -> const NeoHookean & { return materials_[body]; }, {},
            false);
        e.strain_energy = cells.strain_energy;
        e.valid         = cells.valid;
        e.error         = cells.error;
        e.force.assign(s_.indenters.size(), Tensor<1, 2>());
        ContactSums sums;
        if (e.valid)
          {
            const TimerOutput::Scope contact_scope(bodies_.timer, "assembly: contact part");
            // The force on the disk: the slave is pushed along the master's normal.
            contact_.assemble(u, u, with_matrix, bodies_, sums, [&](const PressedNode &pressed) {
              e.force[pressed.candidate_index] += (pressed.candidate.slave == 0 ? 1.0 : -1.0) *
                                                  pressed.pressure * pressed.weight *
                                                  pressed.contact.normal;
            });
          }
        e.valid = bodies_.finish_assembly(with_matrix, e.valid, e.error);
        if (!e.valid)
          return e;
        const MPI_Comm comm = bodies_.comm();
        e.residual_norm     = bodies_.rhs.l2_norm();
        e.strain_energy     = Utilities::MPI::sum(e.strain_energy, comm);
        e.contact_energy    = Utilities::MPI::sum(sums.energy, comm);
        e.penetration       = Utilities::MPI::max(sums.penetration, comm);
        for (Tensor<1, 2> &f : e.force)
          f = Utilities::MPI::sum(f, comm);
        return refuse_non_finite(e);
      }

      NewtonReport<Evaluation> newton()
      {
        newton_step_.reset();
        return newton_with_line_search<Evaluation>(
            solution_, s_.newton_tolerance * force_scale_, s_.max_newton,
            [this](const Vector<double> &u, const bool with_matrix) {
              return assemble(u, with_matrix);
            },
            [this](const double previous_alpha) {
              // The cuts' constraints bind the dependent dofs' update.
              auto step = newton_step_(bodies_, previous_alpha);
              bodies_.constraints.distribute(step.first);
              return step;
            });
      }

      /// Uzawa at the current overlap: settled when no indenter's force
      /// changed by more than the tolerance x the largest and no node
      /// penetrates more than a small fraction of the node spacing.
      bool solve_load_state(MultiContactPoint &point, std::string &reason)
      {
        std::vector<double> last;
        const double        spacing = contact_spacing_;
        const auto          report  = softcrystal::solve_load_state<Evaluation>(
            s_.max_uzawa, "the augmented-Lagrangian multipliers", [this] { return newton(); },
            [&](const Evaluation &state) {
              measure(state, point);
              const double largest =
                  *std::max_element(point.force_N.begin(), point.force_N.end(),
                                              [](double a, double b) { return std::abs(a) < std::abs(b); });
              double change = last.empty() ? INFINITY : 0;
              for (std::size_t k = 0; k < last.size(); ++k)
                change = std::max(change, std::abs(point.force_N[k] - last[k]));
              if (change <= s_.force_tolerance * std::abs(largest) &&
                  point.max_penetration_mm <= s_.penetration_tolerance * spacing)
                return true;
              last = point.force_N;
              contact_.update_multipliers(contact_.pressures(solution_));
              return false;
            });
        point.newton_iterations += report.newton_iterations;
        point.uzawa_iterations = report.outer_iterations;
        reason                 = report.reason;
        return report.settled;
      }

      void measure(const Evaluation &e, MultiContactPoint &point) const
      {
        const double t           = s_.thickness;
        point.overlap_mm         = overlap_;
        point.elastic_energy_mJ  = t * e.strain_energy;
        point.max_penetration_mm = e.penetration;
        point.force_N.clear();
        Tensor<1, 2> net;
        for (unsigned k = 0; k < s_.indenters.size(); ++k)
          {
            const double       angle = s_.indenters[k].angle;
            const Tensor<1, 2> inwards{{-std::cos(angle), -std::sin(angle)}};
            point.force_N.push_back(t * (e.force[k] * inwards));
            net += t * e.force[k];
          }
        point.pin_force_N = net.norm();
      }

      void write_output(const unsigned index, const double delta)
      {
        if (s_.output_folder.empty() || !s_.write_vtu)
          return;
        bodies_.write_vtu(
            s_.output_folder, "cell", index, delta, solution_,
            [this](const unsigned body) -> const NeoHookean & { return materials_[body]; });
      }

      const MultiContactCellSettings &s_;
      const MultiContactObserver     &observer_;
      const std::vector<int>          body_of_indenter_; ///< per indenter: its body, or -1 (rigid)
      const std::vector<NeoHookean>   materials_; ///< per body: the disk, the deformable indenters

      FeBodies                  bodies_;
      std::vector<BodyBoundary> boundaries_; ///< the rim, the deformable indenters' arcs
      /// A deformable indenter's cut: u[dependent] = slope u[independent]
      /// + per_overlap x its overlap.
      struct CutNode
      {
        unsigned                indenter  = 0;
        types::global_dof_index dependent = 0, independent = 0;
        double                  slope = 0, per_overlap = 0;
      };
      std::vector<CutNode>       cut_nodes_;
      double                     contact_spacing_ = 1; ///< smallest slave node spacing [mm]
      ContactSet                 contact_;
      LoadStepper                stepper_;
      LevenbergMarquardtStep     newton_step_;
      Vector<double>             solution_;    ///< the whole vector on every rank
      double                     overlap_ = 0; ///< of the moving indenters, being solved
      std::vector<IndenterFrame> frames_;      ///< at overlap_
      double                     force_scale_ = 1;
      MultiContactPoint          point_;
    };

    void validate(const MultiContactCellSettings &s)
    {
      s.body.validate("contact/" + s.body.name);
      const auto require = [](bool ok, const std::string &what, const std::string &allowed) {
        if (!ok)
          throw InputError("contact", what, allowed);
      };
      require(s.radius > 0 && std::isfinite(s.radius), "radius = " + short_string(s.radius) + " mm",
              "> 0");
      require(!s.indenters.empty() && s.indenters.size() <= 12,
              std::to_string(s.indenters.size()) + " indenters", "1 to 12");
      require(std::any_of(s.indenters.begin(), s.indenters.end(),
                          [](const Indenter &k) { return !k.held; }),
              "every indenter held", "at least one moving indenter");
      require(s.delta_max > 0 && s.delta_max <= 0.5 * s.radius,
              "delta-max = " + short_string(s.delta_max) + " mm",
              "0 < delta-max <= 0.5 R = " + short_string(0.5 * s.radius) + " mm");
      for (std::size_t a = 0; a < s.indenters.size(); ++a)
        {
          const Indenter &k = s.indenters[a];
          require(std::isfinite(k.angle), "angle = " + short_string(k.angle), "finite");
          require(k.shape.is_plane() || (k.shape.radius > 0 && std::isfinite(k.shape.radius)),
                  "indenter radius = " + short_string(k.shape.radius) + " mm", "> 0");
          if (k.deformable())
            {
              k.material->validate("contact/" + k.material->name);
              require(std::isfinite(k.shape.radius),
                      "a deformable indenter of radius " + short_string(k.shape.radius),
                      "a finite radius (a deformable wall is not modelled)");
              const double stiffer = k.material->youngs_modulus() / s.body.youngs_modulus();
              require(stiffer <= 1 || taken_rigid(s.body, *k.material, s.rigid_indenter_limit),
                      "a deformable indenter " + short_string(stiffer) + " x stiffer than the disk",
                      "one no stiffer than the disk, or one taken rigid (3 E_disk / E_indenter < " +
                          short_string(s.rigid_indenter_limit) + ")");
            }
          for (std::size_t b = 0; b < a; ++b)
            {
              const Indenter   &other = s.indenters[b];
              const double      apart = angle_between(k.angle, other.angle);
              const std::string what  = "indenters at " + indenter_label(other) + " and " +
                                       indenter_label(k) + " degrees";
              require(apart > 1e-6, what, "one indenter per angle");
              if (k.shape.is_plane() || other.shape.is_plane())
                {
                  require(apart >= M_PI / 2 - 1e-9, what, "walls at least 90 degrees apart");
                  continue;
                }
              // Their centres stay further apart than the sum of their
              // radii at the largest overlap.
              const double reach_k  = s.radius + k.shape.radius - s.delta_max;
              const double reach_o  = s.radius + other.shape.radius - s.delta_max;
              const double distance = std::sqrt(reach_k * reach_k + reach_o * reach_o -
                                                2 * reach_k * reach_o * std::cos(apart));
              require(distance > k.shape.radius + other.shape.radius, what,
                      "rigid disks that do not touch each other at delta-max");
            }
        }
      require(s.thickness > 0, "thickness = " + short_string(s.thickness) + " mm", "> 0");
      require(s.points >= 1 && s.points <= 10000, "points = " + std::to_string(s.points),
              "1 to 10000");
      require(s.degree >= 1 && s.degree <= 4, "degree = " + std::to_string(s.degree), "1 to 4");
      require(s.refinements <= 4, "refinements = " + std::to_string(s.refinements), "0 to 4");
      require(s.penalty_factor > 0, "penalty factor = " + short_string(s.penalty_factor), "> 0");
      require(s.rigid_indenter_limit >= 0 && s.rigid_indenter_limit < 1,
              "rigid indenter limit = " + short_string(s.rigid_indenter_limit), "0 to 1");
    }
  } // namespace

  std::string indenter_label(const Indenter &indenter)
  {
    double degrees = std::fmod(indenter.angle * 180 / M_PI, 360.0);
    if (degrees < 0)
      degrees += 360;
    const double whole = std::round(degrees);
    return std::abs(degrees - whole) < 1e-9 ? std::to_string(int(whole) % 360)
                                            : short_string(degrees);
  }

  MultiContactCurve run_multi_contact_cell(const MultiContactCellSettings &settings,
                                           const MultiContactObserver     &observer)
  {
    validate(settings);
    MultiContactCellSettings run = settings;
    std::vector<unsigned>    rigid_now;
    for (unsigned k = 0; k < run.indenters.size(); ++k)
      if (Indenter &indenter = run.indenters[k];
          indenter.deformable() &&
          taken_rigid(run.body, *indenter.material, run.rigid_indenter_limit))
        {
          indenter.material.reset();
          rigid_now.push_back(k);
        }
    FeBodies::create_output_folder(run.output_folder);
    MultiContactCellProblem problem(run, observer);
    MultiContactCurve       curve = problem.run();
    curve.taken_rigid             = rigid_now;
    return curve;
  }

  std::string multi_contact_csv(const MultiContactCellSettings       &settings,
                                const std::vector<MultiContactPoint> &points)
  {
    std::ostringstream out;
    out << "overlap_mm";
    for (const Indenter &indenter : settings.indenters)
      out << ",force_" << indenter_label(indenter) << "_N";
    out << ",pin_force_N,elastic_energy_mJ,max_penetration_mm,newton_iterations,uzawa_"
           "iterations,substeps\n";
    for (const MultiContactPoint &p : points)
      {
        out << exact_string(p.overlap_mm);
        for (const double f : p.force_N)
          out << ',' << exact_string(f);
        out << ',' << exact_string(p.pin_force_N) << ',' << exact_string(p.elastic_energy_mJ) << ','
            << exact_string(p.max_penetration_mm) << ',' << p.newton_iterations << ','
            << p.uzawa_iterations << ',' << p.substeps << '\n';
      }
    return out.str();
  }
} // namespace softcrystal
