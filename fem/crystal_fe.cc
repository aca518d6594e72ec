// The FE crystal (see crystal_fe.h).
//
// The algorithm (run()):
//   mesh every disk (one Gmsh mesh per species and parity, or per disk
//   with graded rims; placed and rotated);
//   for each reported strain: sub-step the top wall towards it
//   (load_stepper.h);
//     per sub-step: broad phase (bounding boxes + margin) -> candidate
//       contacts, sparsity rebuilt when they change; predict u; Uzawa over
//       Newton (load_state_solve.h, energy line search) with the
//       pseudo-viscous term about the sub-step's start u_n; a contact the
//       broad phase missed (penetration outside the candidates) re-solves
//       the sub-step; a failed Newton, an inverted element or a strain
//       energy that grew by more than the top wall's work (a spurious
//       state) halves the sub-step; the next sub-step extrapolates the last
//       one's motion;
//     relax the reported state; measure wall forces, energies, centroids;
//     VTU at snapshot strains.
// The discretisation is fe_bodies.h, the contact contact_set.h (spline
// master surfaces, the walls as rigid obstacles); this file holds the
// crystal's mesh, its stabilisation terms, its continuation through snaps
// and its measurements.
#include "fem/crystal_fe.h"

#include "common/errors.h"
#include "common/load_path.h"
#include "fem/body_boundary.h"
#include "fem/contact_set.h"
#include "fem/deformed_output.h"
#include "fem/elastic_cell.h"
#include "fem/fe_bodies.h"
#include "fem/levenberg_marquardt.h"
#include "fem/load_state_solve.h"
#include "fem/load_stepper.h"
#include "fem/neo_hookean.h"
#include "fem/newton.h"
#include "fem/rotation_gauge.h"
#include "geometry/domain.h"
#include "meshes/disk_mesh.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    using namespace dealii;

    /// The golden angle [rad]: mesh k is rotated by k times it, so that no
    /// two disks' meshes (and no mesh and the lattice) line up.
    const double golden_angle = M_PI * (3 - std::sqrt(5.0));

    struct Evaluation
    {
      bool                  valid = true;
      std::string           error;
      double                strain_energy   = 0; ///< per unit thickness
      double                contact_energy  = 0;
      double                viscous_energy  = 0; ///< c/2 integral |u - u_n|^2
      double                friction_energy = 0; ///< sum w D(slip): the step's frictional work
      double                residual_norm   = 0;
      std::array<double, 4> wall_force{}; ///< per wall, pressing on it, per unit thickness
      double   side_friction = 0; ///< upward friction force of the side walls on the crystal
      double   penetration   = 0;
      unsigned active        = 0; ///< slave nodes in contact
      unsigned pairs         = 0; ///< candidate contacts with a node in contact

      double potential() const
      {
        return strain_energy + contact_energy + viscous_energy + friction_energy;
      }
    };

    /// The material law of a species (of the other one if it is absent:
    /// then no cell uses it, but the array is complete).
    NeoHookean law_of(const FeCrystalSettings &s, const Species species)
    {
      const Material &m =
          s.crystal.count(species) > 0 ? s.materials[int(species)] : s.materials[1 - int(species)];
      return NeoHookean(m.c1, m.bulk_modulus, s.plane);
    }

    /// Whether the disks of `species` are taken rigid: the other species
    /// is present and of another material, and 3 E_other / E_this (the
    /// estimated force error of a rigid partner) is below the limit.
    bool rigid_species(const FeCrystalSettings &s, const Species species)
    {
      const Species other = species == Species::large ? Species::small : Species::large;
      if (s.crystal.count(species) == 0 || s.crystal.count(other) == 0)
        return false;
      return taken_rigid(s.materials[int(other)], s.materials[int(species)], s.rigid_disk_limit);
    }

    /// The top-wall displacement between reported states [mm].
    double reported_spacing(const FeCrystalSettings &s)
    {
      const LoadPath path{s.max_strain, s.unload, s.snapshot_step};
      return s.max_strain / path.increments(s.strain_step) * s.crystal.box.height;
    }

    class CrystalProblem
    {
    public:
      CrystalProblem(const FeCrystalSettings &settings, const CrystalObserver &observer,
                     const MPI_Comm comm)
        : s_(settings)
        , observer_(observer)
        , n_bodies_(settings.crystal.disks.size())
        , materials_{law_of(settings, Species::large), law_of(settings, Species::small)}
        , rigid_species_{rigid_species(settings, Species::large),
                         rigid_species(settings, Species::small)}
        , walls_(Domain::box(settings.crystal.box))
        , bodies_(comm, settings.degree)
        , contact_(boundaries_, bodies_.dofs, MasterSurface::spline_loop, settings.degree,
                   [this](const unsigned w, const std::array<double, 2> &x) {
                     const Wall            &wall = walls_.walls[w];
                     RigidObstacle::Contact c;
                     c.gap       = wall_gap(w, x);
                     c.normal[0] = wall.nx;
                     c.normal[1] = wall.ny;
                     return c;
                   })
        , stepper_(reported_spacing(settings), settings.max_step_cuts)
        , newton_step_(settings.newton_shift, settings.max_shift_increases)
      {
      }

      FeCrystalResult run()
      {
        const auto start = std::chrono::steady_clock::now();
        make_mesh();
        setup_system();
        FeCrystalResult result;
        result.dofs  = bodies_.n_dofs();
        result.cells = bodies_.triangulation.n_active_cells();

        const double        height = s_.crystal.box.height;
        std::vector<double> targets; // top-wall displacements
        const LoadPath      path{s_.max_strain, s_.unload, s_.snapshot_step};
        const unsigned      n_loading = path.increments(s_.strain_step);
        for (unsigned k = 1; k <= n_loading; ++k)
          targets.push_back(k * s_.max_strain / n_loading * height);
        if (s_.unload)
          for (unsigned k = n_loading; k-- > 0;)
            targets.push_back(k * s_.max_strain / n_loading * height);

        FeCrystalState state;
        state.label = "initial";
        measure(assemble(solution_, false), state);
        report(state, 0.0, result);

        for (std::size_t k = 0; k < targets.size(); ++k)
          {
            state_                    = FeCrystalState();
            state_.loading            = k < n_loading;
            const std::string failure = advance_to(targets[k]);
            if (!failure.empty())
              {
                result.failure = failure;
                write_vtu("last_good"); // the last converged state
                break;
              }
            const double strain = stepper_.position() / height;
            if (state_.loading)
              state_.label = path.label_at(strain, 1e-6 * s_.snapshot_step);
            if (!state_.loading && k + 1 == targets.size())
              state_.label = "unloaded";
            report(state_, double(k + 1) / targets.size(), result);
          }
        bodies_.write_pvd(s_.output_folder, "crystal.pvd");
        if (bodies_.rank() == 0)
          write_pvd(s_.output_folder, "rigid_disks.pvd", rigid_records_);
        result.timing = bodies_.timing();
        result.wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return result;
      }

      // ------------------------------------------- the stepper's policy
      /// What a failed solve must give back: the displacements, the contact
      /// multipliers and friction's frozen pressures, the plane-stress state.
      struct Checkpoint
      {
        Vector<double>      solution;
        ContactSet::State   contact;
        std::vector<double> lambda3;
      };
      Checkpoint checkpoint() const { return {solution_, contact_.state(), bodies_.lambda3}; }
      void       undo_substep(const Checkpoint &saved)
      {
        restore(saved);
        set_top_wall(stepper_.position());
      }
      const Vector<double> &solution() const { return solution_; }
      std::string failure(const double from, const double to, const std::string &reason) const
      {
        std::ostringstream out;
        out << "FE crystal: no convergence from strain " << from / s_.crystal.box.height << " to "
            << to / s_.crystal.box.height << " after " << s_.max_step_cuts
            << " step halvings (last: " << reason << ")";
        return out.str();
      }

      /// One sub-step of the top wall to `next`: the contact search, the
      /// prediction, the solve (through a snap if it must), the energy check.
      SubStep try_substep(const double next, const double increment, const Checkpoint &saved)
      {
        const double direction = increment > 0 ? 1.0 : -1.0;
        set_top_wall(next);
        start_      = solution_;
        slip_start_ = solution_;
        predict(next);
        reference_ = solution_; // the stabilisation pulls towards the predicted motion
        const Vector<double> prediction = solution_;
        update_candidates(solution_);
        FeCrystalState attempt;
        Evaluation     settled;
        std::string    reason;
        double         dissipation = 0;
        unsigned       snap_level  = 0;
        // Work of the top wall over the sub-step (trapezoid; negative
        // while unloading) against the growth of the strain energy.
        const auto work_of = [&](const Evaluation &e) {
          return 0.5 * (e.wall_force[3] + last_top_force_) * increment;
        };
        // Through a snap the sub-steps start at the stabilisation the
        // last one needed (one level lower if that one needed no more):
        // each level that fails first costs a whole Newton solve.
        // The snaps of the pattern transformation come while loading.
        // While unloading a sub-step that fails is mostly one where
        // contacts open (no snap: halving passes it), so the raised
        // stabilisation waits there until halving has run out.
        const bool     may_raise   = direction > 0 || stepper_.step() < 2 * stepper_.smallest();
        const unsigned start_level = may_raise ? snap_start_level_ : 0;
        bool ok = start_level == 0 && solve_with_contact_search(attempt, settled, reason) &&
                  energy_balanced(settled, work_of(settled), reason);
        if (ok)
          dissipation = 2 * settled.viscous_energy;
        else if (may_raise)
          ok = pass_snap(saved, prediction, start_level, attempt, settled, reason, dissipation,
                         snap_level) &&
               energy_balanced(settled, work_of(settled), reason);
        snap_start_level_ =
            snap_level == start_level && snap_level > 0 ? snap_level - 1 : snap_level;
        state_.newton_iterations += attempt.newton_iterations;
        state_.uzawa_iterations += attempt.uzawa_iterations;
        if (trace_newton())
          std::fprintf(stderr,
                       "sub-step strain %.6f -> %.6f: %s (%u Newton, %u outer, from %s, "
                       "stabilisation x %g)%s%s\n",
                       stepper_.position() / s_.crystal.box.height, next / s_.crystal.box.height,
                       ok ? "converged" : "cut", attempt.newton_iterations,
                       attempt.uzawa_iterations, prediction_used_.c_str(),
                       std::pow(s_.snap_stabilisation_factor, snap_level), ok ? "" : ": ",
                       ok ? "" : reason.c_str());
        if (!ok)
          return {false, false, reason};
        wall_work_ += work_of(settled);
        last_top_force_ = settled.wall_force[3];
        dissipated_ += dissipation;
        friction_work_ += settled.friction_energy;
        ++state_.substeps;
        state_.snap_substeps += snap_level > 0;
        last_settled_ = settled;
        return {true, attempt.newton_iterations <= 6 * attempt.uzawa_iterations, ""};
      }

    private:
      // ---------------------------------------------------------------- setup
      void make_mesh()
      {
        const TimerOutput::Scope scope(bodies_.timer, "mesh (Gmsh, read)");
        const MPI_Comm           comm = bodies_.comm();
        const double             a    = s_.crystal.lattice_constant;
        // Lattice neighbours of one species (the identical disks that meet in
        // the pattern) alternate between two meshes, the second a little
        // coarser, so that slave nodes do not march over master nodes in step
        // (the contact cell's identical-disk rule).  Uniform rims: one mesh
        // per species and parity.  Graded rims: one mesh per disk, with
        // nodes at its contact points in its rotated frame.
        const auto parity_of = [&](const Disk &disk) {
          const double shift = disk.species == Species::large ? 0.0 : 0.5 * a;
          const long   i     = std::lround((disk.x - s_.crystal.radius[0] - shift) / a),
                     j       = std::lround((disk.y - s_.crystal.radius[0] - shift) / a);
          return a > 0 ? unsigned(std::abs(i + j) % 2) : 0u;
        };
        const bool                                  graded = s_.contact_size > 0;
        std::map<std::string, FullDiskMeshSettings> to_write; // by file name
        std::vector<CrystalBodyMesh>                meshes;
        for (unsigned b = 0; b < n_bodies_; ++b)
          {
            if (is_rigid(b))
              continue;
            const Disk          &disk     = s_.crystal.disks[b];
            const unsigned       parity   = parity_of(disk);
            const double         rotation = b * golden_angle;
            FullDiskMeshSettings mesh     = rim_mesh(disk.species, parity);
            std::string name = std::string(disk.species == Species::large ? "large" : "small") +
                               (parity == 0 ? "" : "_coarser");
            if (graded)
              {
                for (const double angle : contact_angles(b))
                  mesh.contact_angles.push_back(angle - rotation);
                name = "graded_body" + std::to_string(b);
              }
            to_write.emplace(name + ".msh", mesh);
            meshes.push_back({name + ".msh", Point<2>(disk.x, disk.y), rotation, b});
          }
        std::map<std::string, std::string> path_of; // file name -> where it is
        for (const auto &[name, mesh] : to_write)
          {
            std::filesystem::path file;
            if (bodies_.rank() == 0)
              {
                file = FeBodies::mesh_file(s_.output_folder.empty() ? s_.output_folder
                                                                    : s_.output_folder / "meshes",
                                           "softcrystal_crystal", name);
                std::filesystem::create_directories(file.parent_path());
                write_full_disk_mesh(mesh, file);
              }
            path_of[name] = Utilities::MPI::broadcast(comm, file.string(), 0);
          }
        for (CrystalBodyMesh &mesh : meshes)
          mesh.file = path_of.at(mesh.file.string());
        read_crystal_mesh(meshes, bodies_.triangulation);
        MPI_Barrier(comm);
        if (bodies_.rank() == 0 && s_.output_folder.empty())
          for (const auto &[name, file] : path_of)
            std::filesystem::remove(file);
        bodies_.triangulation.refine_global(s_.refinements);
      }

      /// The rim mesh of a species' disks: rims of `boundary size` (graded
      /// rims: `contact size` at the contact points) times the smallest
      /// radius, the coarser parity 13 % coarser.
      FullDiskMeshSettings rim_mesh(const Species species, const unsigned parity) const
      {
        const double         smallest   = s_.crystal.smallest_radius();
        const double         coarsening = parity == 0 ? 1.0 : s_.neighbour_mesh_coarsening;
        FullDiskMeshSettings mesh;
        mesh.radius        = s_.crystal.radius[int(species)];
        mesh.boundary_size = coarsening * s_.boundary_size * smallest / mesh.radius;
        mesh.centre_size   = std::max(s_.centre_size, mesh.boundary_size);
        mesh.contact_size  = coarsening * s_.contact_size * smallest / mesh.radius;
        mesh.grading       = s_.contact_grading;
        return mesh;
      }

      /// Where body b's rim meets the disks and walls within `contact
      /// neighbour gap` in the crystal as built [rad, the crystal's frame]:
      /// the contact points of the lattice, where the graded rims are fine.
      std::vector<double> contact_angles(const unsigned b) const
      {
        const Disk         &disk  = s_.crystal.disks[b];
        const double        reach = s_.contact_neighbour_gap * s_.crystal.smallest_radius();
        std::vector<double> angles;
        for (unsigned other = 0; other < n_bodies_; ++other)
          {
            const double dx = s_.crystal.disks[other].x - disk.x,
                         dy = s_.crystal.disks[other].y - disk.y;
            if (other != b &&
                std::hypot(dx, dy) - disk.radius - s_.crystal.disks[other].radius < reach)
              angles.push_back(std::atan2(dy, dx));
          }
        for (const Wall &wall : walls_.walls) // n points into the box
          if ((disk.x - wall.px) * wall.nx + (disk.y - wall.py) * wall.ny - disk.radius < reach)
            angles.push_back(std::atan2(-wall.ny, -wall.nx));
        return angles;
      }

      const Material &material_of(const unsigned body) const
      {
        return s_.materials[int(s_.crystal.disks[body].species)];
      }
      const NeoHookean &law_of_body(const unsigned body) const
      {
        return materials_[int(s_.crystal.disks[body].species)];
      }
      bool is_rigid(const unsigned body) const
      {
        return rigid_species_[int(s_.crystal.disks[body].species)];
      }

      /// The rigid disks' dofs (x, y, rotation each), after the mesh's.
      std::vector<FeBodies::ExtraDof> rigid_dofs() const
      {
        std::vector<FeBodies::ExtraDof> extra;
        for (unsigned b = 0; b < n_bodies_; ++b)
          if (is_rigid(b))
            for (unsigned component = 0; component < 3; ++component)
              extra.push_back(
                  {Point<2>(s_.crystal.disks[b].x, s_.crystal.disks[b].y), component, b});
        return extra;
      }

      void setup_system()
      {
        const TimerOutput::Scope scope(bodies_.timer, "setup");
        bodies_.distribute_dofs(rigid_dofs());
        const unsigned n = bodies_.n_dofs();
        rigid_disks_.clear();
        for (unsigned dof = bodies_.dof_handler.n_dofs(); dof < n; dof += 3)
          {
            const Disk &disk = s_.crystal.disks[bodies_.dofs.body[dof]];
            rigid_disks_[bodies_.dofs.body[dof]] =
                RigidDisk{Point<2>(disk.x, disk.y), disk.radius, {dof, dof + 1, dof + 2}};
          }
        contact_.set_rigid_disks(rigid_disks_);
        std::vector<Point<2>> centres;
        for (const auto &disk : s_.crystal.disks)
          centres.emplace_back(disk.x, disk.y);
        boundaries_ = collect_body_boundaries(
            bodies_.dof_handler, bodies_.mapping, s_.degree, bodies_.dofs.support_point,
            bodies_.owned,
            [](const DoFHandler<2>::active_cell_iterator &cell, unsigned) {
              return int(cell->material_id());
            },
            centres);
        for (const auto &[b, disk] : rigid_disks_) // one node, at the centre (contact_set.h)
          {
            BoundaryNode centre;
            centre.x_dof         = disk.dofs[0];
            centre.y_dof         = disk.dofs[1];
            centre.weight        = disk.radius;
            centre.owned         = bodies_.owned.is_element(disk.dofs[0]);
            boundaries_[b].nodes = {centre};
          }
        for (unsigned b = 0; b < n_bodies_; ++b)
          if (!is_rigid(b) && !boundaries_[b].loop.closed())
            throw NumericalError("FE crystal: the boundary of disk " + std::to_string(b) +
                                 " is not one closed curve (mesh)");
        bodies_.constraints.clear();
        bodies_.constraints.close(); // the walls and the stabilisation hold the bodies
        make_rotation_gauges();

        soft_modulus_ = INFINITY;
        for (unsigned b = 0; b < n_bodies_; ++b)
          soft_modulus_ = std::min(soft_modulus_, plane_modulus(material_of(b), s_.plane));
        const double r = s_.crystal.smallest_radius();
        viscosity_     = s_.stabilisation * soft_modulus_ / (r * r);
        residual_tolerance_ =
            s_.newton_tolerance * soft_modulus_ * r * std::sqrt(double(n_bodies_));
        smallest_spacing_ = INFINITY;
        for (unsigned b = 0; b < n_bodies_; ++b)
          if (!is_rigid(b))
            smallest_spacing_ = std::min(smallest_spacing_, boundaries_[b].node_spacing);
        for (const auto &[b, disk] : rigid_disks_)
          boundaries_[b].node_spacing = smallest_spacing_;

        solution_.reinit(n);
        reference_.reinit(n);
        start_.reinit(n);
        slip_start_.reinit(n);
      }

      /// Each disk's rotation gauge (rotation_gauge.h), k = rotation
      /// stabilisation x E' R^2.
      void make_rotation_gauges()
      {
        rotation_gauges_.clear();
        for (unsigned b = 0; b < n_bodies_; ++b)
          if (!is_rigid(b))
            {
              const Disk &disk = s_.crystal.disks[b];
              rotation_gauges_.push_back(make_rotation_gauge(
                  boundaries_[b], bodies_.dofs.support_point, Point<2>(disk.x, disk.y), disk.radius,
                  rotation_stiffness(b)));
            }
      }

      /// k of a disk's rotation gauge.
      double rotation_stiffness(const unsigned b) const
      {
        const double R = s_.crystal.disks[b].radius;
        return s_.rotation_stabilisation * plane_modulus(material_of(b), s_.plane) * R * R;
      }

      /// The rigid disks' stabilisation: the pseudo-viscous term of their
      /// rigid motion, c/2 (A |dc|^2 + J dtheta^2) about the reference (J =
      /// A r^2 / 2, the area's polar moment), and the rotation gauge k/2
      /// (theta - theta_n)^2 about the step's start (as a meshed disk's).
      void assemble_rigid_disks(const Vector<double> &u, const bool with_matrix, double &energy)
      {
        for (const auto &[b, disk] : rigid_disks_)
          {
            if (!bodies_.owned.is_element(disk.dofs[0]))
              continue;
            const double                area      = M_PI * disk.radius * disk.radius;
            const std::array<double, 3> stiffness = {viscosity_ * area, viscosity_ * area,
                                                     viscosity_ * area * disk.radius * disk.radius /
                                                         2};
            const std::vector<types::global_dof_index> dofs(disk.dofs.begin(), disk.dofs.end());
            FullMatrix<double>                         local_matrix(3, 3);
            Vector<double>                             local_rhs(3);
            for (unsigned i = 0; i < 3; ++i)
              {
                const double increment = u[dofs[i]] - reference_[dofs[i]];
                energy += 0.5 * stiffness[i] * increment * increment;
                local_rhs(i)       = -stiffness[i] * increment;
                local_matrix(i, i) = stiffness[i];
              }
            const double k = rotation_stiffness(b), rotation = u[dofs[2]] - start_[dofs[2]];
            energy += 0.5 * k * rotation * rotation;
            local_rhs(2) -= k * rotation;
            local_matrix(2, 2) += k;
            bodies_.distribute(local_matrix, local_rhs, dofs, with_matrix);
          }
      }

      /// The matrix's pattern: the cells' couplings plus those of every
      /// candidate slave node with its candidate master segments.
      void make_sparsity()
      {
        const TimerOutput::Scope scope(bodies_.timer, "setup (contact sparsity)");
        const unsigned           n_mesh = bodies_.dof_handler.n_dofs(), n = bodies_.n_dofs();
        DynamicSparsityPattern   cells(n_mesh, n_mesh);
        DoFTools::make_sparsity_pattern(bodies_.dof_handler, cells, bodies_.constraints, false);
        DynamicSparsityPattern dsp(n, n); // the mesh's dofs, then the rigid disks'
        for (unsigned row = 0; row < n_mesh; ++row)
          for (auto entry = cells.begin(row); entry != cells.end(row); ++entry)
            dsp.add(row, entry->column());
        for (unsigned dof = n_mesh; dof < n; ++dof)
          dsp.add(dof, dof);
        contact_.add_couplings(dsp, bodies_.owned, solution_);
        add_rotation_gauge_couplings(rotation_gauges_, dsp);
        bodies_.reinit_matrix(dsp, complete_index_set(n));
      }

      // ------------------------------------------------------------ contact
      double wall_gap(const unsigned w, const std::array<double, 2> &x) const
      {
        const Wall &wall = walls_.walls[w];
        return (x[0] - wall.px) * wall.nx + (x[1] - wall.py) * wall.ny;
      }

      /// Slave of two bodies: the softer; one material: the smaller; identical: the first.
      bool is_slave_of(const unsigned a, const unsigned b) const
      {
        const Material &ma = material_of(a), &mb = material_of(b);
        if (ma.c1 != mb.c1 || ma.bulk_modulus != mb.bulk_modulus)
          return ma.c1 < mb.c1;
        const double ra = s_.crystal.disks[a].radius, rb = s_.crystal.disks[b].radius;
        return ra != rb ? ra < rb : a < b;
      }

      /// Candidate contacts at u (every rank finds the same list).
      std::vector<ContactCandidate> broad_phase(const Vector<double> &u) const
      {
        BroadPhase rule;
        rule.margin      = s_.broad_phase_margin * s_.crystal.smallest_radius();
        rule.obstacles   = walls_.walls.size();
        rule.is_slave_of = [this](unsigned a, unsigned b) { return is_slave_of(a, b); };
        rule.penalty_of  = [this](unsigned slave) {
          // A rigid slave (two rigid disks meet) presses like the softest
          // body: its penalty only sets how far Uzawa starts from the state.
          const double modulus =
              is_rigid(slave) ? soft_modulus_ : plane_modulus(material_of(slave), s_.plane);
          return AugmentedPenalty{s_.penalty_factor * modulus / boundaries_[slave].node_spacing,
                                  s_.contact_smoothing * modulus};
        };
        rule.friction_of = [this](unsigned slave) {
          return RegularisedCoulomb{s_.friction,
                                    s_.friction_slip_scale * boundaries_[slave].node_spacing};
        };
        return contact_.broad_phase(u, rule);
      }

      /// New candidates at u; the sparsity is rebuilt only if they need it.
      void update_candidates(const Vector<double> &u)
      {
        const TimerOutput::Scope scope(bodies_.timer, "broad phase");
        if (contact_.set_candidates(broad_phase(u)))
          make_sparsity();
      }

      // ------------------------------------------------------------ assembly
      Evaluation assemble(const Vector<double> &u, const bool with_matrix)
      {
        const TimerOutput::Scope scope(bodies_.timer,
                                       with_matrix ? "assembly" : "assembly (residual)");
        bodies_.begin_assembly(with_matrix);
        Evaluation                       e;
        const FEValuesExtractors::Vector displacement(0);
        const unsigned                   n_q = bodies_.cell_quadrature.size();
        std::vector<Tensor<1, 2>>        increment(n_q);
        Vector<double>                   du(u);
        du -= reference_;
        const CellsAssembly cells = bodies_.assemble_cells(
            u, with_matrix, update_values | update_gradients | update_JxW_values,
            [this](const unsigned body) -> const NeoHookean & { return law_of_body(body); },
            [&](const FeBodies::Cell &, const FEValues<2>                        &values,
                const std::vector<types::global_dof_index> &, FullMatrix<double> &cell_matrix,
                Vector<double> &cell_rhs) {
              // Pseudo-viscous term c/2 |u - u_n|^2 (a consistent mass matrix).
              const unsigned n_dofs = cell_rhs.size();
              values[displacement].get_function_values(du, increment);
              for (unsigned q = 0; q < n_q; ++q)
                {
                  const double dx = values.JxW(q) * viscosity_;
                  e.viscous_energy += 0.5 * increment[q].norm_square() * dx;
                  for (unsigned i = 0; i < n_dofs; ++i)
                    {
                      const Tensor<1, 2> phi_i = values[displacement].value(i, q);
                      cell_rhs(i) -= increment[q] * phi_i * dx;
                      if (with_matrix)
                        for (unsigned j = 0; j < n_dofs; ++j)
                          cell_matrix(i, j) += phi_i * values[displacement].value(j, q) * dx;
                    }
                }
            },
            true);
        e.strain_energy = cells.strain_energy;
        e.valid         = cells.valid;
        e.error         = cells.error;
        // The gauges about the step's start, not the prediction:
        // frictionless disks have no rotational stiffness, so an
        // extrapolated rotation would keep turning them step after step.
        if (e.valid)
          {
            assemble_rotation_gauges(rotation_gauges_, u, start_, with_matrix, bodies_,
                                     e.viscous_energy);
            assemble_rigid_disks(u, with_matrix, e.viscous_energy);
          }
        ContactSums sums;
        if (e.valid)
          {
            const TimerOutput::Scope contact_scope(bodies_.timer, "assembly: contact part");
            contact_.assemble(u, slip_start_, with_matrix, bodies_, sums,
                              [&](const PressedNode &pressed) {
                                if (!pressed.candidate.against_obstacle())
                                  return;
                                const unsigned wall = pressed.candidate.obstacle();
                                e.wall_force[wall] += pressed.pressure * pressed.weight;
                                // the side walls' friction along their tangent (-n_y, n_x)
                                if (wall < 2 && pressed.tangential_traction != 0)
                                  e.side_friction += pressed.tangential_traction *
                                                     pressed.contact.normal[0] * pressed.weight;
                              });
          }
        e.valid = bodies_.finish_assembly(with_matrix, e.valid, e.error);
        if (!e.valid)
          return e;
        const MPI_Comm   comm   = bodies_.comm();
        std::vector<int> closed = sums.closed;
        closed.resize(contact_.candidates().size(), 0);
        Utilities::MPI::max(closed, comm, closed);
        e.pairs           = std::count(closed.begin(), closed.end(), 1);
        e.residual_norm   = bodies_.rhs.l2_norm();
        e.strain_energy   = Utilities::MPI::sum(e.strain_energy, comm);
        e.contact_energy  = Utilities::MPI::sum(sums.energy, comm);
        e.viscous_energy  = Utilities::MPI::sum(e.viscous_energy, comm);
        e.friction_energy = Utilities::MPI::sum(sums.friction_energy, comm);
        for (auto &f : e.wall_force)
          f = Utilities::MPI::sum(f, comm);
        e.side_friction = Utilities::MPI::sum(e.side_friction, comm);
        e.penetration   = Utilities::MPI::max(sums.penetration, comm);
        e.active        = Utilities::MPI::sum(sums.active, comm);
        return refuse_non_finite(e);
      }

      // ------------------------------------------------------ Newton, Uzawa
      /// `stall_iterations`: newton.h (0: a solve runs to max newton).
      NewtonReport<Evaluation> newton(const unsigned stall_iterations)
      {
        newton_step_.reset();
        return newton_with_line_search<Evaluation>(
            solution_,
            NewtonControl{std::max(residual_tolerance_, s_.equilibrium_tolerance * last_top_force_),
                          s_.max_newton, stall_iterations},
            [this](const Vector<double> &u, const bool with_matrix) {
              return assemble(u, with_matrix);
            },
            [this](const double previous_alpha) { return newton_step_(bodies_, previous_alpha); });
      }

      /// Uzawa over Newton at the current wall position; the state is
      /// measured with the multipliers of the last Newton solve.  Settled
      /// when no node penetrates more than the tolerance (the multipliers
      /// then only move the penetration, not the forces); with friction
      /// also when its frozen pressure is the current one, and with a
      /// frozen active set when that set no longer changes (frozen at the
      /// solve's start, from the prediction).
      bool solve_load_state(FeCrystalState &state, Evaluation &settled, std::string &reason,
                            const unsigned stall_iterations)
      {
        const bool frictionless = s_.friction <= 0;
        if (s_.freeze_active_set)
          contact_.freeze_active_set(solution_);
        const auto report = softcrystal::solve_load_state<Evaluation>(
            s_.max_uzawa, "the state (multipliers, stabilisation)",
            [&] { return newton(stall_iterations); },
            [&](const Evaluation &e) {
              const bool penetration_settled =
                  e.penetration <= s_.penetration_tolerance * smallest_spacing_;
              const bool active_settled = !contact_.active_set_frozen() ||
                                          contact_.update_active_set(solution_, bodies_.comm());
              if (penetration_settled && frictionless && active_settled)
                return true; // no pass over the nodes needed
              const ContactSet::Pressures pressures = contact_.pressures(solution_);
              const bool                  slip_settled =
                  frictionless || contact_.update_slip_pressures(
                                      pressures, s_.friction_pressure_tolerance, bodies_.comm());
              if (slip_settled && penetration_settled && active_settled)
                return true;
              contact_.update_multipliers(pressures);
              return false;
            });
        state.newton_iterations += report.newton_iterations;
        state.uzawa_iterations += report.outer_iterations;
        if (report.outer_iterations > 0)
          settled = report.state;
        reason = report.reason;
        return report.settled;
      }

      /// Any penetrating slave node the candidates missed (all ranks agree)?
      bool missed_contact()
      {
        return contact_.misses_penetration(broad_phase(solution_), solution_, bodies_.comm());
      }

      /// Uzawa over Newton, then again while the contact search finds a
      /// penetrating node the candidates missed.
      bool solve_with_contact_search(FeCrystalState &attempt, Evaluation &settled,
                                     std::string &reason)
      {
        bool ok = solve_load_state(attempt, settled, reason, s_.stall_iterations);
        for (unsigned redo = 0; ok && redo < 3 && missed_contact(); ++redo)
          {
            update_candidates(solution_);
            ok = solve_load_state(attempt, settled, reason, s_.stall_iterations);
          }
        return ok;
      }

      // ------------------------------------------------------ continuation
      void restore(const Checkpoint &saved)
      {
        solution_ = saved.solution;
        contact_.restore(saved.contact);
        bodies_.lambda3 = saved.lambda3;
      }

      /// A sub-step that failed at the stepping stabilisation c: a snap (the
      /// crystal leaves a branch that has ended) or a start too far for
      /// Newton.  Solved from the prediction with c x f^first_level (at
      /// least f), then f times more each time it fails, until it
      /// converges; then c is lowered a level per solve about the state just
      /// reached, each solve a step of pseudo-time down the energy (the snap,
      /// slowed by the viscosity), a level held for one more solve where the
      /// lower fails.  The sub-step is done when a solve at c converges; its
      /// dissipation is the viscous work of all these solves.  Only the
      /// states at c are reported, so the raised stabilisation changes the
      /// path through the snap, not the equilibria reached.
      bool pass_snap(const Checkpoint &saved, const Vector<double> &prediction,
                     const unsigned first_level, FeCrystalState &attempt, Evaluation &settled,
                     std::string &reason, double &dissipation, unsigned &peak_level)
      {
        unsigned     level = first_level > 0 ? first_level - 1 : 0; // raised before the first solve
        const double stepping_viscosity = viscosity_;
        const auto   at_level           = [&](const unsigned l) {
          viscosity_ = stepping_viscosity * std::pow(s_.snap_stabilisation_factor, l);
        };
        const auto give_up = [&](const std::string &why) {
          viscosity_ = stepping_viscosity;
          reason     = level == 0
                           ? why
                           : why + " (stabilisation raised x " +
                             short_string(std::pow(s_.snap_stabilisation_factor, level)) + ")";
          return false;
        };
        bool ok = false;
        while (!ok && level < s_.max_snap_levels)
          {
            at_level(++level);
            restore(saved);
            solution_  = prediction;
            reference_ = prediction;
            update_candidates(solution_);
            ok = solve_with_contact_search(attempt, settled, reason);
          }
        peak_level = level;
        if (!ok)
          return give_up(reason);
        dissipation = 2 * settled.viscous_energy;
        for (unsigned solves = 0; level > 0; ++solves)
          {
            if (solves == s_.max_snap_solves)
              return give_up("the snap did not settle in " + std::to_string(s_.max_snap_solves) +
                             " solves");
            const Checkpoint here = checkpoint();
            reference_            = solution_;
            at_level(level - 1);
            if (solve_with_contact_search(attempt, settled, reason))
              --level;
            else
              {
                restore(here);
                reference_ = solution_;
                at_level(level);
                if (!solve_with_contact_search(attempt, settled, reason))
                  return give_up(reason);
              }
            dissipation += 2 * settled.viscous_energy;
          }
        viscosity_ = stepping_viscosity;
        return true;
      }

      /// Sub-steps to the top-wall displacement `target`, then relaxes the
      /// state reached and measures it into state_; a failure message, or empty.
      std::string advance_to(const double target)
      {
        const std::string failure = stepper_.advance_to(target, *this);
        if (!failure.empty())
          return failure;
        set_top_wall(target);
        relax();
        measure(last_settled_, state_);
        return "";
      }

      /// Relax the reported state: the stabilisation pulled towards the
      /// predicted motion; each more solve about the converged state
      /// leaves only a fraction c / (c + k) of its force.  Repeated until
      /// the vertical forces of the walls balance: top = bottom + the side
      /// walls' friction (zero when frictionless).
      /// The first relaxation solve takes a tenth of the stabilisation,
      /// the others a hundredth: a nearly free mode of stiffness k (a disk
      /// held by fresh, soft contacts) keeps c / (c + k) of its viscous
      /// force per solve, so a smaller c releases more of it; c stays
      /// > 0, which keeps a rattler's tangent regular (a thousandth left
      /// Newton without convergence in 30 iterations at every state of
      /// the 143-disk crystal).  A solve that fails ends the relaxation
      /// (chi053's first state: a hundredth lets a free mode's Newton step
      /// invert an element, and 3 % of its stress stays held; retrying
      /// half-way back released it but cost 4x the Newton iterations to
      /// 5 % and moved the 5 % state by 1.3 %: issue 23's note).
      /// With relaxation_stall > 0 a relaxation
      /// solve that creeps (no lower residual in that many iterations) is given up at once,
      /// like one that runs out of iterations: the state keeps the last
      /// solve that converged.  On chi053 to 5 % the creeping solves were
      /// two thirds of all Newton iterations.
      void relax()
      {
        const double stepping_viscosity = viscosity_;
        for (unsigned relaxation_solve = 0; relaxation_solve < s_.max_relaxations;
             ++relaxation_solve)
          {
            const double factor = // of the stepping stabilisation
                std::pow(s_.relaxation_stabilisation, std::min(relaxation_solve + 1, 2u));
            viscosity_ = stepping_viscosity * factor;
            reference_ = solution_;
            start_     = solution_;
            FeCrystalState   relaxation;
            Evaluation       settled;
            std::string      reason;
            const Checkpoint saved = checkpoint();
            const bool relaxed = solve_load_state(relaxation, settled, reason, s_.relaxation_stall);
            state_.newton_iterations += relaxation.newton_iterations; // a failed solve's too
            state_.uzawa_iterations += relaxation.uzawa_iterations;
            if (trace_newton())
              std::fprintf(stderr, "relaxation solve %u (stabilisation x %g): %s%s\n",
                           relaxation_solve + 1, factor,
                           relaxed ? "converged" : "given up: ", relaxed ? "" : reason.c_str());
            if (!relaxed)
              {
                restore(saved);
                break;
              }
            dissipated_ += 2 * settled.viscous_energy;
            friction_work_ += settled.friction_energy - last_settled_.friction_energy;
            last_settled_    = settled;
            last_top_force_  = settled.wall_force[3]; // the next sub-step's trapezoid starts here
            const double top = settled.wall_force[3], bottom = settled.wall_force[2];
            if (trace_newton())
              std::fprintf(stderr, "relaxation solve %u: walls out of balance by %.3g %%\n",
                           relaxation_solve + 1,
                           100 * (bottom + settled.side_friction - top) / top);
            if (std::abs(bottom + settled.side_friction - top) <=
                s_.balance_tolerance * std::abs(top))
              break;
          }
        viscosity_ = stepping_viscosity;
        reference_ = solution_;
        start_     = solution_;
      }

      /// The wall is the only source of energy: a sub-step whose strain
      /// energy grows by more than the wall's work (the stabilisation only
      /// dissipates) converged to a spurious state - a body folded or pushed
      /// through a neighbour from a bad prediction - and is refused.  The
      /// tolerance covers the trapezoid's error in a step that snaps.
      bool energy_balanced(const Evaluation &settled, const double work, std::string &reason) const
      {
        const double growth  = settled.strain_energy - last_settled_.strain_energy;
        const double allowed = work + s_.energy_balance_tolerance *
                                          (std::abs(work) + 1e-3 * last_settled_.strain_energy);
        if (growth <= allowed)
          return true;
        std::ostringstream out;
        out << "energy from nowhere: the strain energy grew by " << growth
            << " mJ/mm, the top wall did " << work << " mJ/mm";
        reason = out.str();
        return false;
      }

      void set_top_wall(const double displacement)
      {
        walls_.walls[3].py = s_.crystal.box.height - displacement;
      }

      /// Newton's start, from the state of lowest potential among: the
      /// last sub-step's motion extrapolated (not the relaxation solves
      /// after it: their motion is a correction, not a trend, and pushed
      /// disks into each other when extrapolated) in full, by a half and by
      /// a quarter, and the crystal compressed homogeneously by the wall's
      /// increment (every node's height scaled, so that contacts keep their
      /// overlap).  Near an instability a sub-step's motion is mostly disks
      /// sliding along a soft mode; extrapolated in full it started chi053
      /// 6 N/mm out of balance (27 Newton iterations for a 0.005 % strain
      /// sub-step at 8 %), and the stabilisation, pulling towards the
      /// prediction, fed energy into the crystal that the wall never did.
      /// The first step moves the disks rigidly with the affine
      /// compression of their centres (as rigid disks would), so that every
      /// contact starts closed.
      void predict(const double next)
      {
        const DofTable &dofs = bodies_.dofs;
        if (!stepper_.started())
          {
            const double height = s_.crystal.box.height;
            for (unsigned dof = 0; dof < solution_.size(); ++dof)
              if (dofs.component[dof] == 1)
                solution_[dof] = -next * s_.crystal.disks[dofs.body[dof]].y / height;
            prediction_used_ = "disks moved with the affine compression";
            return;
          }
        const TimerOutput::Scope scope(bodies_.timer, "prediction");
        const Vector<double>     start = solution_;
        Vector<double>           best;
        double                   best_potential = std::numeric_limits<double>::infinity();
        const auto               consider       = [&](const std::string &name) {
          reference_                          = solution_;
          std::vector<ContactCandidate> found = broad_phase(solution_);
          contact_.swap_candidates(found); // for this evaluation only
          const Evaluation e = assemble(solution_, false);
          contact_.swap_candidates(found);
          if (e.valid && e.potential() < best_potential)
            {
              best_potential   = e.potential();
              best             = solution_;
              prediction_used_ = name;
            }
        };
        for (const double scale : {1.0, 0.5, 0.25})
          {
            solution_ = start;
            stepper_.extrapolate(solution_, next, scale);
            consider("extrapolation x " + short_string(scale));
          }
        solution_           = start;
        const double from   = stepper_.position();
        const double height = s_.crystal.box.height - from;
        for (unsigned dof = 0; dof < solution_.size(); ++dof)
          if (dofs.component[dof] == 1)
            solution_[dof] -= (next - from) * (dofs.support_point[dof][1] + start[dof]) / height;
        consider("homogeneous compression");
        solution_ = best.size() ? best : start;
      }

      // ------------------------------------------------------------ measure
      void measure(const Evaluation &e, FeCrystalState &state)
      {
        const double t           = s_.crystal.thickness;
        state.strain             = stepper_.position() / s_.crystal.box.height;
        state.top_force_N        = t * e.wall_force[3];
        state.bottom_force_N     = t * e.wall_force[2];
        state.side_force_N       = t * (e.wall_force[0] + e.wall_force[1]);
        state.side_friction_N    = t * e.side_friction;
        state.stress_kPa         = 1e3 * e.wall_force[3] / s_.crystal.box.width;
        state.elastic_energy_mJ  = t * e.strain_energy;
        state.dissipated_mJ      = t * dissipated_;
        state.friction_mJ        = t * friction_work_;
        state.wall_work_mJ       = t * wall_work_;
        state.max_penetration_mm = e.penetration;
        state.contacts           = e.pairs;
        centroids(state);
      }

      /// Deformed centroid of every body: integral (X + u) det F dA / integral det F dA.
      void centroids(FeCrystalState &state) const
      {
        const QGauss<2>                 &quadrature = bodies_.cell_quadrature;
        std::vector<double>              moment_x(n_bodies_), moment_y(n_bodies_), area(n_bodies_);
        FEValues<2>                      values(bodies_.mapping, bodies_.fe, quadrature,
                                                update_values | update_gradients | update_quadrature_points |
                                                    update_JxW_values);
        const FEValuesExtractors::Vector displacement(0);
        std::vector<Tensor<1, 2>>        u(quadrature.size());
        std::vector<Tensor<2, 2>>        grad(quadrature.size());
        for (const auto &cell : bodies_.dof_handler.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            values.reinit(cell);
            values[displacement].get_function_values(solution_, u);
            values[displacement].get_function_gradients(solution_, grad);
            const unsigned b = cell->material_id();
            for (unsigned q = 0; q < quadrature.size(); ++q)
              {
                const double da = determinant(unit_symmetric_tensor<2>() + grad[q]) * values.JxW(q);
                moment_x[b] += (values.quadrature_point(q)[0] + u[q][0]) * da;
                moment_y[b] += (values.quadrature_point(q)[1] + u[q][1]) * da;
                area[b] += da;
              }
          }
        const MPI_Comm comm = bodies_.comm();
        Utilities::MPI::sum(moment_x, comm, moment_x);
        Utilities::MPI::sum(moment_y, comm, moment_y);
        Utilities::MPI::sum(area, comm, area);
        state.centroid_x.resize(n_bodies_);
        state.centroid_y.resize(n_bodies_);
        for (unsigned b = 0; b < n_bodies_; ++b)
          {
            state.centroid_x[b] = moment_x[b] / area[b];
            state.centroid_y[b] = moment_y[b] / area[b];
          }
        for (const auto &[b, disk] : rigid_disks_)
          {
            const std::array<double, 2> centre = disk.centre_at(solution_);
            state.centroid_x[b]                = centre[0];
            state.centroid_y[b]                = centre[1];
          }
      }

      // -------------------------------------------------------------- output
      void report(FeCrystalState &state, const double done, FeCrystalResult &result)
      {
        state.dofs = bodies_.n_dofs();
        if (!state.label.empty())
          write_vtu(state.label);
        result.states.push_back(state);
        if (observer_ && bodies_.rank() == 0)
          observer_(state, done);
      }

      void write_vtu(const std::string &label)
      {
        if (s_.output_folder.empty() || !s_.write_vtu)
          return;
        const double time = stepper_.position() / s_.crystal.box.height;
        bodies_.write_vtu(
            s_.output_folder, "crystal_" + label, 0, time, solution_,
            [this](const unsigned body) -> const NeoHookean & { return law_of_body(body); });
        if (rigid_disks_.empty() || bodies_.rank() != 0)
          return;
        std::vector<DrawnRigidDisk> drawn;
        for (const auto &[b, disk] : rigid_disks_)
          {
            const std::array<double, 2> centre = disk.centre_at(solution_);
            drawn.push_back({centre[0], centre[1], disk.radius, solution_[disk.dofs[2]], b});
          }
        rigid_records_.emplace_back(
            time, write_rigid_disks_vtp(drawn, s_.output_folder, "rigid_disks_" + label));
      }

      const FeCrystalSettings        &s_;
      const CrystalObserver          &observer_;
      const unsigned                  n_bodies_;
      const std::array<NeoHookean, 2> materials_;     ///< per Species
      const std::array<bool, 2>       rigid_species_; ///< per Species: rigid disks, not meshed
      std::map<unsigned, RigidDisk>   rigid_disks_;   ///< by body
      std::vector<std::pair<double, std::string>> rigid_records_; ///< their VTP files, by strain
      Domain                                      walls_;

      FeBodies                   bodies_;
      std::vector<BodyBoundary>  boundaries_;
      ContactSet                 contact_;
      LoadStepper                stepper_;
      LevenbergMarquardtStep     newton_step_;
      std::vector<RotationGauge> rotation_gauges_;

      Vector<double> solution_, reference_, start_; ///< whole vectors on every rank
      // slip_start_: the last sub-step's start; friction's slip is measured
      // from it through the relaxation solves (they belong to that step: a
      // slip reset there would drop a sliding contact's traction)
      Vector<double> slip_start_;

      std::string prediction_used_; ///< for the trace
      unsigned    snap_start_level_ =
          0; ///< the stabilisation level the next sub-step starts at (pass_snap)
      double     soft_modulus_ = 1, viscosity_ = 0, residual_tolerance_ = 1, smallest_spacing_ = 1;
      double     wall_work_ = 0, last_top_force_ = 0, dissipated_ = 0, friction_work_ = 0;
      Evaluation last_settled_;
      FeCrystalState state_; ///< the state being reached
    };

    void validate(const FeCrystalSettings &s)
    {
      const auto require = [](bool ok, const std::string &what, const std::string &allowed) {
        if (!ok)
          throw InputError("FE crystal", what, allowed);
      };
      require(!s.crystal.disks.empty(), "no disks", "a crystal with at least one disk");
      for (unsigned species = 0; species < 2; ++species)
        if (s.crystal.count(Species(species)) > 0)
          s.materials[species].validate("FE crystal/" + s.materials[species].name);
      require(!s.crystal.periodic_x && !s.crystal.periodic_y, "a periodic crystal",
              "a crystal in its box of walls (Crystal/periodic = none): the FE crystal has no "
              "periodic constraints");
      require(s.max_strain > 0 && s.max_strain < 0.6, "max strain = " + short_string(s.max_strain),
              "0 < max strain < 0.6");
      require(s.strain_step > 0 && s.strain_step <= s.max_strain,
              "strain step = " + short_string(s.strain_step), "0 < strain step <= max strain");
      require(s.snapshot_step > 0, "snapshot step = " + short_string(s.snapshot_step), "> 0");
      require(s.degree >= 1 && s.degree <= 3, "degree = " + std::to_string(s.degree), "1 to 3");
      require(s.boundary_size > 0.01 && s.boundary_size <= 1,
              "boundary size = " + short_string(s.boundary_size),
              "0.01 to 1 (of the smallest radius)");
      require(s.contact_size == 0 || (s.contact_size > 0.005 && s.contact_size <= s.boundary_size),
              "contact size = " + short_string(s.contact_size),
              "0 (uniform rims) or 0.005 to the boundary size " + short_string(s.boundary_size));
      require(s.contact_grading > 0 && s.contact_grading <= 1,
              "contact grading = " + short_string(s.contact_grading), "0 < grading <= 1");
      require(s.contact_neighbour_gap > 0 && s.contact_neighbour_gap <= 2,
              "contact neighbour gap = " + short_string(s.contact_neighbour_gap),
              "0 < gap <= 2 (of the smallest radius)");
      require(s.centre_size > 0 && s.centre_size <= 1,
              "centre size = " + short_string(s.centre_size),
              "0 < centre size <= 1 (of the radius)");
      require(s.refinements <= 3, "refinements = " + std::to_string(s.refinements), "0 to 3");
      require(s.stabilisation >= 0 && s.stabilisation < 1,
              "stabilisation = " + short_string(s.stabilisation), "0 <= stabilisation < 1");
      require(s.penalty_factor > 0, "penalty factor = " + short_string(s.penalty_factor), "> 0");
      require(s.contact_smoothing >= 0 && s.contact_smoothing <= 0.1,
              "contact smoothing = " + short_string(s.contact_smoothing), "0 to 0.1");
      require(s.snap_stabilisation_factor > 1,
              "snap stabilisation factor = " + short_string(s.snap_stabilisation_factor), "> 1");
      require(s.friction >= 0 && s.friction <= 10, "friction = " + short_string(s.friction),
              "0 <= mu <= 10");
      require(s.friction_slip_scale > 0,
              "friction slip scale = " + short_string(s.friction_slip_scale), "> 0");
      require(s.energy_balance_tolerance >= 0,
              "energy balance tolerance = " + short_string(s.energy_balance_tolerance), ">= 0");
      require(s.rigid_disk_limit >= 0 && s.rigid_disk_limit < 1,
              "rigid disk limit = " + short_string(s.rigid_disk_limit), "0 <= limit < 1");
      require(s.relaxation_stabilisation > 0 && s.relaxation_stabilisation <= 1,
              "relaxation stabilisation = " + short_string(s.relaxation_stabilisation),
              "0 < factor <= 1");
      require(s.broad_phase_margin > 0,
              "broad phase margin = " + short_string(s.broad_phase_margin), "> 0");
    }
  } // namespace

  FeCrystalResult run_fe_crystal(const FeCrystalSettings &settings, const CrystalObserver &observer,
                                 const MPI_Comm comm)
  {
    validate(settings);
    FeBodies::create_output_folder(settings.output_folder);
    CrystalProblem problem(settings, observer, comm);
    return problem.run();
  }
} // namespace softcrystal
