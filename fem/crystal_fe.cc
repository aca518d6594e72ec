// The FE crystal (see crystal_fe.h).
//
// The algorithm (run()):
//   mesh every disk (one Gmsh mesh per species, placed and rotated);
//   for each reported strain: sub-step the top wall towards it;
//     per sub-step: broad phase (bounding boxes + margin) -> candidate
//       contacts, sparsity rebuilt when they change; predict u; Uzawa over
//       Newton (energy line search) with the pseudo-viscous term about
//       the sub-step's start u_n; a contact the broad phase missed
//       (penetration outside the candidates) re-solves the sub-step;
//       a failed Newton, an inverted element or a strain energy that grew
//       by more than the top wall's work (a spurious state) halves the
//       sub-step; the next sub-step extrapolates the last one's motion;
//     measure wall forces, energies, centroids; VTU at snapshot strains.
#include "fem/crystal_fe.h"

#include "fem/augmented_penalty.h"
#include "fem/body_boundary.h"
#include "common/errors.h"
#include "common/files.h"
#include "common/load_path.h"
#include "fem/deformed_output.h"
#include "fem/direct_solver.h"
#include "geometry/domain.h"
#include "fem/elastic_cell.h"
#include "meshes/disk_mesh.h"
#include "fem/neo_hookean.h"
#include "fem/newton.h"
#include "fem/node_to_segment.h"
#include "fem/node_to_segment_ad.h"
#include "fem/regularised_coulomb.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/differentiation/ad.h>
#include <deal.II/distributed/shared_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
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
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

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

    /// A slave body against a master body (master >= 0) or wall (-1 - w):
    /// the slave nodes and master faces the broad phase found close.
    struct Candidate
    {
      unsigned              slave  = 0;
      int                   master = -1;
      std::vector<unsigned> nodes, faces;
      AugmentedPenalty      penalty;
      RegularisedCoulomb    friction;

      bool against_wall() const { return master < 0; }
      int  wall() const { return -1 - master; }
    };

    struct NodeContact
    {
      double                gap = INFINITY;
      Tensor<1, 2>          normal;
      int                   face = -1; ///< the master loop's spline segment (-1: none, or a wall)
      double                xi   = 0;
      bool                  on_segment = true;
      std::array<double, 2> x{};
    };

    /// The material law of a species (of the other one if it is absent:
    /// then no cell uses it, but the array is complete).
    NeoHookean law_of(const FeCrystalSettings &s, const Species species)
    {
      const Material &m =
          s.crystal.count(species) > 0 ? s.materials[int(species)] : s.materials[1 - int(species)];
      return NeoHookean(m.c1, m.bulk_modulus, s.plane);
    }

    class CrystalProblem
    {
    public:
      CrystalProblem(const FeCrystalSettings &settings, const CrystalObserver &observer,
                     const MPI_Comm comm)
        : s_(settings)
        , observer_(observer)
        , comm_(comm)
        , rank_(Utilities::MPI::this_mpi_process(comm_))
        , n_bodies_(settings.crystal.disks.size())
        , materials_{law_of(settings, Species::large), law_of(settings, Species::small)}
        , walls_(Domain::box(settings.crystal.box))
        , triangulation_(comm_)
        , fe_(FE_Q<2>(QGaussLobatto<1>(settings.degree + 1)), 2)
        , mapping_(settings.degree)
        , dof_handler_(triangulation_)
        , cell_quadrature_(settings.degree + 1)
        , timer_(timer_stream_, TimerOutput::never, TimerOutput::wall_times)
      {
      }

      FeCrystalResult run()
      {
        const auto start = std::chrono::steady_clock::now();
        make_mesh();
        setup_system();
        FeCrystalResult result;
        result.dofs  = dof_handler_.n_dofs();
        result.cells = triangulation_.n_active_cells();

        const double        height = s_.crystal.box.height;
        std::vector<double> targets; // top-wall displacements
        const LoadPath      path{s_.max_strain, s_.unload, s_.snapshot_step};
        const unsigned      n_loading = path.increments(s_.strain_step);
        for (unsigned k = 1; k <= n_loading; ++k)
          targets.push_back(k * s_.max_strain / n_loading * height);
        if (s_.unload)
          for (unsigned k = n_loading; k-- > 0;)
            targets.push_back(k * s_.max_strain / n_loading * height);
        const double spacing = s_.max_strain / n_loading * height;

        FeCrystalState state;
        state.label = "initial";
        measure(assemble(solution_, false), state);
        report(state, 0.0, result);

        step_ = 0.5 * spacing;
        for (std::size_t k = 0; k < targets.size(); ++k)
          {
            state                     = FeCrystalState();
            state.loading             = k < n_loading;
            const std::string failure = advance_to(targets[k], spacing, state);
            if (!failure.empty())
              {
                result.failure = failure;
                write_vtu("last_good"); // the last converged state
                break;
              }
            const double strain = displacement_ / height;
            if (state.loading)
              state.label = path.label_at(strain, 1e-6 * s_.snapshot_step);
            if (!state.loading && k + 1 == targets.size())
              state.label = "unloaded";
            report(state, double(k + 1) / targets.size(), result);
          }
        {
          const TimerOutput::Scope scope(timer_, "output");
          write_pvd();
        }
        timer_.print_summary();
        result.timing = timer_stream_.str();
        result.wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return result;
      }

    private:
      // ---------------------------------------------------------------- setup
      void make_mesh()
      {
        const TimerOutput::Scope scope(timer_, "mesh (Gmsh, read)");
        const double             smallest = s_.crystal.smallest_radius();
        // Per species two meshes: lattice neighbours of one species (the
        // identical disks that meet in the pattern) alternate between them,
        // the second a little coarser, so that slave nodes do not march over
        // master nodes in step (the contact cell's identical-disk rule).
        std::array<std::array<std::string, 2>, 2> files; // [species][parity]
        for (unsigned species = 0; species < 2; ++species)
          for (unsigned parity = 0; parity < 2; ++parity)
            {
              if (s_.crystal.count(Species(species)) == 0)
                continue;
              std::filesystem::path file;
              if (rank_ == 0)
                {
                  const double coarsening = parity == 0 ? 1.0 : s_.neighbour_mesh_coarsening;
                  FullDiskMeshSettings mesh;
                  mesh.radius            = s_.crystal.radius[species];
                  mesh.boundary_size     = coarsening * s_.boundary_size * smallest / mesh.radius;
                  mesh.centre_size       = std::max(s_.centre_size, mesh.boundary_size);
                  const std::string name = std::string(species == 0 ? "large" : "small") +
                                           (parity == 0 ? "" : "_coarser") + ".msh";
                  file =
                      s_.output_folder.empty()
                          ? std::filesystem::temp_directory_path() /
                                ("softcrystal_crystal_" + std::to_string(::getpid()) + "_" + name)
                          : s_.output_folder / name;
                  write_full_disk_mesh(mesh, file);
                }
              files[species][parity] = Utilities::MPI::broadcast(comm_, file.string(), 0);
            }
        const double                 a = s_.crystal.lattice_constant;
        std::vector<CrystalBodyMesh> bodies;
        for (unsigned b = 0; b < n_bodies_; ++b)
          {
            const Disk  &disk     = s_.crystal.disks[b];
            const double shift    = disk.species == Species::large ? 0.0 : 0.5 * a;
            const long   i        = std::lround((disk.x - s_.crystal.radius[0] - shift) / a),
                       j          = std::lround((disk.y - s_.crystal.radius[0] - shift) / a);
            const unsigned parity = a > 0 ? unsigned(std::abs(i + j) % 2) : 0;
            bodies.push_back(
                {files[int(disk.species)][parity], Point<2>(disk.x, disk.y), b * golden_angle});
          }
        read_crystal_mesh(bodies, triangulation_);
        MPI_Barrier(comm_);
        if (rank_ == 0 && s_.output_folder.empty())
          for (const auto &species : files)
            for (const auto &file : species)
              if (!file.empty())
                std::filesystem::remove(file);
        triangulation_.refine_global(s_.refinements);
      }

      const Material &material_of(const unsigned body) const
      {
        return s_.materials[int(s_.crystal.disks[body].species)];
      }

      void setup_system()
      {
        const TimerOutput::Scope scope(timer_, "setup");
        dof_handler_.distribute_dofs(fe_);
        owned_               = dof_handler_.locally_owned_dofs();
        const unsigned n     = dof_handler_.n_dofs();
        DofTable       table = make_dof_table(dof_handler_, mapping_);
        support_point_       = std::move(table.support_point);
        component_           = std::move(table.component);
        body_of_dof_         = std::move(table.body);
        std::vector<Point<2>> centres;
        for (const auto &disk : s_.crystal.disks)
          centres.emplace_back(disk.x, disk.y);
        boundaries_ = collect_body_boundaries(
            dof_handler_, mapping_, s_.degree, support_point_, owned_,
            [](const DoFHandler<2>::active_cell_iterator &cell, unsigned) {
              return int(cell->material_id());
            },
            centres);
        for (unsigned b = 0; b < n_bodies_; ++b)
          if (!boundaries_[b].loop.closed())
            throw NumericalError("FE crystal: the boundary of disk " + std::to_string(b) +
                                 " is not one closed curve (mesh)");
        constraints_.clear();
        constraints_.close(); // the walls and the stabilisation hold the bodies
        make_rotation_gauges();

        soft_modulus_ = INFINITY;
        for (unsigned b = 0; b < n_bodies_; ++b)
          soft_modulus_ = std::min(soft_modulus_, plane_modulus(material_of(b), s_.plane));
        const double r = s_.crystal.smallest_radius();
        viscosity_     = s_.stabilisation * soft_modulus_ / (r * r);
        residual_tolerance_ =
            s_.newton_tolerance * soft_modulus_ * r * std::sqrt(double(n_bodies_));
        smallest_spacing_ = INFINITY;
        for (const auto &b : boundaries_)
          smallest_spacing_ = std::min(smallest_spacing_, b.node_spacing);

        rhs_.reinit(owned_, comm_);
        update_.reinit(owned_, comm_);
        solution_.reinit(n);
        step_motion_.reinit(n);
        reference_.reinit(n);
        start_.reinit(n);
        slip_start_.reinit(n);
        lambda3_.assign(triangulation_.n_active_cells() * cell_quadrature_.size(), 1.0);
      }

      /// The rotation of a disk, theta = sum_k (X_k - X_c) x u_k / (4 R^2)
      /// over four rim nodes, is its only zero-stiffness mode in
      /// frictionless contact, and its linearisation (not a rigid rotation:
      /// it stretches the disk by theta^2 R / 2) is what a Newton step
      /// would take huge; k/2 (theta - theta_n)^2 with k = rotation
      /// stabilisation x E' R^2 holds it.
      void make_rotation_gauges()
      {
        rotation_gauges_.assign(n_bodies_, RotationGauge());
        for (unsigned b = 0; b < n_bodies_; ++b)
          {
            const Disk    &disk  = s_.crystal.disks[b];
            RotationGauge &gauge = rotation_gauges_[b];
            for (unsigned q = 0; q < 4; ++q)
              {
                const double        angle = q * M_PI / 2;
                const Point<2>      target(disk.x + disk.radius * std::cos(angle),
                                           disk.y + disk.radius * std::sin(angle));
                const BoundaryNode *nearest = nullptr;
                for (const auto &node : boundaries_[b].nodes)
                  if (!nearest || support_point_[node.x_dof].distance(target) <
                                      support_point_[nearest->x_dof].distance(target))
                    nearest = &node;
                const Point<2> &X           = support_point_[nearest->x_dof];
                const double    scale       = 4 * disk.radius * disk.radius;
                gauge.dofs[2 * q]           = nearest->x_dof;
                gauge.dofs[2 * q + 1]       = nearest->y_dof;
                gauge.derivative[2 * q]     = -(X[1] - disk.y) / scale;
                gauge.derivative[2 * q + 1] = (X[0] - disk.x) / scale;
                if (q == 0)
                  gauge.owned = nearest->owned;
              }
            gauge.stiffness = s_.rotation_stabilisation * plane_modulus(material_of(b), s_.plane) *
                              disk.radius * disk.radius;
          }
      }

      /// The matrix's pattern: the cells' couplings plus those of every
      /// candidate slave node with its candidate master faces.
      void make_sparsity()
      {
        const TimerOutput::Scope scope(timer_, "setup (contact sparsity)");
        const unsigned           n = dof_handler_.n_dofs();
        DynamicSparsityPattern   dsp(n, n);
        DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
        for (const auto &c : candidates_)
          {
            if (c.against_wall())
              continue;
            std::vector<types::global_dof_index> master;
            const BodyBoundary                  &surface = boundaries_[c.master];
            for (const unsigned f : c.faces)
              for (const unsigned segment : surface.loop.segments_of_face[f])
                {
                  // A segment's control points span two faces (cells):
                  // they couple among themselves too.
                  const auto control = spline_nodes(surface, segment, support_point_, solution_);
                  master.insert(master.end(), control.dofs.begin(), control.dofs.end());
                  for (const auto i : control.dofs)
                    if (owned_.is_element(i))
                      for (const auto j : control.dofs)
                        dsp.add(i, j);
                }
            for (const unsigned k : c.nodes)
              {
                const BoundaryNode &node = boundaries_[c.slave].nodes[k];
                if (!node.owned)
                  continue;
                for (const auto dof : {node.x_dof, node.y_dof})
                  for (const auto m : master)
                    {
                      dsp.add(dof, m);
                      dsp.add(m, dof);
                    }
              }
          }
        for (const auto &gauge : rotation_gauges_)
          if (gauge.owned)
            for (const auto i : gauge.dofs)
              for (const auto j : gauge.dofs)
                dsp.add(i, j);
        SparsityTools::distribute_sparsity_pattern(dsp, owned_, comm_, complete_index_set(n));
        matrix_.reinit(owned_, owned_, dsp, comm_);
        linear_solver_.pattern_changed();
      }

      // ---------------------------------------------------------- broad phase
      struct BoundingBox
      {
        double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
        void   add(const std::array<double, 2> &x)
        {
          xmin = std::min(xmin, x[0]);
          xmax = std::max(xmax, x[0]);
          ymin = std::min(ymin, x[1]);
          ymax = std::max(ymax, x[1]);
        }
        bool contains(const std::array<double, 2> &x, const double margin) const
        {
          return x[0] >= xmin - margin && x[0] <= xmax + margin && x[1] >= ymin - margin &&
                 x[1] <= ymax + margin;
        }
        bool overlaps(const BoundingBox &o, const double margin) const
        {
          return xmin - margin <= o.xmax && o.xmin - margin <= xmax && ymin - margin <= o.ymax &&
                 o.ymin - margin <= ymax;
        }
      };

      std::array<double, 2> position(const BoundaryNode &node, const Vector<double> &u) const
      {
        return current_position(support_point_, node.x_dof, node.y_dof, u);
      }

      double wall_gap(const int w, const std::array<double, 2> &x) const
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

      AugmentedPenalty penalty_of(const unsigned slave) const
      {
        const double modulus = plane_modulus(material_of(slave), s_.plane);
        return {s_.penalty_factor * modulus / boundaries_[slave].node_spacing,
                s_.contact_smoothing * modulus};
      }

      RegularisedCoulomb friction_of(const unsigned slave) const
      {
        return {s_.friction, s_.friction_slip_scale * boundaries_[slave].node_spacing};
      }

      /// Candidate contacts at u (every rank finds the same list).
      std::vector<Candidate> broad_phase(const Vector<double> &u) const
      {
        const double             margin = s_.broad_phase_margin * s_.crystal.smallest_radius();
        std::vector<BoundingBox> box(n_bodies_);
        for (unsigned b = 0; b < n_bodies_; ++b)
          for (const auto &node : boundaries_[b].nodes)
            box[b].add(position(node, u));
        std::vector<Candidate> found;
        for (unsigned a = 0; a < n_bodies_; ++a)
          for (unsigned b = a + 1; b < n_bodies_; ++b)
            {
              if (!box[a].overlaps(box[b], margin))
                continue;
              Candidate c;
              c.slave           = is_slave_of(a, b) ? a : b;
              c.master          = c.slave == a ? b : a;
              const auto &slave = boundaries_[c.slave], &master = boundaries_[c.master];
              for (unsigned k = 0; k < slave.nodes.size(); ++k)
                if (box[c.master].contains(position(slave.nodes[k], u), margin))
                  c.nodes.push_back(k);
              for (unsigned f = 0; f < master.faces.size(); ++f)
                {
                  const auto &face = master.faces[f];
                  bool        near = false;
                  for (unsigned m = 0; m < face.x_dof.size() && !near; ++m)
                    near = box[c.slave].contains(
                        current_position(support_point_, face.x_dof[m], face.y_dof[m], u), margin);
                  if (near)
                    c.faces.push_back(f);
                }
              if (c.nodes.empty() || c.faces.empty())
                continue;
              c.penalty  = penalty_of(c.slave);
              c.friction = friction_of(c.slave);
              found.push_back(std::move(c));
            }
        for (unsigned b = 0; b < n_bodies_; ++b)
          for (int w = 0; w < 4; ++w)
            {
              Candidate c;
              c.slave  = b;
              c.master = -1 - w;
              for (unsigned k = 0; k < boundaries_[b].nodes.size(); ++k)
                if (wall_gap(w, position(boundaries_[b].nodes[k], u)) < margin)
                  c.nodes.push_back(k);
              if (c.nodes.empty())
                continue;
              c.penalty  = penalty_of(b);
              c.friction = friction_of(b);
              found.push_back(std::move(c));
            }
        return found;
      }

      /// Whether `wider` holds every node and face of `narrower` (as a set of couplings).
      static bool covers(const std::vector<Candidate> &wider,
                         const std::vector<Candidate> &narrower)
      {
        std::map<std::pair<unsigned, int>, const Candidate *> index;
        for (const auto &c : wider)
          index[{c.slave, c.master}] = &c;
        for (const auto &c : narrower)
          {
            const auto it = index.find({c.slave, c.master});
            if (it == index.end())
              return false;
            const auto &w = *it->second;
            if (!std::includes(w.nodes.begin(), w.nodes.end(), c.nodes.begin(), c.nodes.end()) ||
                !std::includes(w.faces.begin(), w.faces.end(), c.faces.begin(), c.faces.end()))
              return false;
          }
        return true;
      }

      /// New candidates at u; the sparsity is rebuilt only if they need it.
      void update_candidates(const Vector<double> &u)
      {
        const TimerOutput::Scope scope(timer_, "broad phase");
        std::vector<Candidate>   found   = broad_phase(u);
        const bool               rebuild = !pattern_ready_ || !covers(pattern_candidates_, found);
        candidates_                      = std::move(found);
        if (rebuild)
          {
            pattern_candidates_ = candidates_;
            pattern_ready_      = true;
            make_sparsity();
          }
      }

      // ------------------------------------------------------- narrow phase
      NodeContact node_contact(const Candidate &c, const BoundaryNode &node,
                               const Vector<double> &u) const
      {
        NodeContact contact;
        contact.x = position(node, u);
        if (c.against_wall())
          {
            const Wall &wall  = walls_.walls[c.wall()];
            contact.gap       = wall_gap(c.wall(), contact.x);
            contact.normal[0] = wall.nx;
            contact.normal[1] = wall.ny;
            return contact;
          }
        // The closest master segment (those the node projects onto inside
        // first) of the smooth surface over the candidate faces; segments
        // whose start node is far are skipped cheaply.
        const BodyBoundary &master = boundaries_[c.master];
        const double        reach  = 4 * master.node_spacing * s_.degree;
        Projection          best;
        for (const unsigned f : c.faces)
          for (const unsigned segment : master.loop.segments_of_face[f])
            {
              const SplineNodes control = spline_nodes(master, segment, support_point_, u);
              const double dx = control.x[1][0] - contact.x[0], dy = control.x[1][1] - contact.x[1];
              if (dx * dx + dy * dy > reach * reach)
                continue;
              const Projection p = project(master.loop.segment, contact.x, control.x);
              if (p.better_than(best))
                {
                  best         = p;
                  contact.face = int(segment);
                }
            }
        if (contact.face < 0)
          return contact;
        contact.xi         = best.xi;
        contact.on_segment = best.on_segment;
        double n[2];
        contact.gap       = segment_gap(master.loop.segment, contact.xi, contact.x,
                                        spline_nodes(master, contact.face, support_point_, u).x, n);
        contact.normal[0] = n[0];
        contact.normal[1] = n[1];
        return contact;
      }

      using MultiplierKey = std::tuple<unsigned, unsigned, int>; ///< slave body, node, master
      static double held(const std::map<MultiplierKey, double> &values, const MultiplierKey &key)
      {
        const auto it = values.find(key);
        return it == values.end() ? 0.0 : it->second;
      }
      double multiplier(const Candidate &c, const unsigned k) const
      {
        return held(multipliers_, {c.slave, k, c.master});
      }

      /// The pressure friction sees: frozen at the last outer iteration.
      double slip_pressure(const Candidate &c, const unsigned k) const
      {
        return held(slip_pressures_, {c.slave, k, c.master});
      }

      // ------------------------------------------------------------ assembly
      Evaluation assemble(const Vector<double> &u, const bool with_matrix)
      {
        const TimerOutput::Scope scope(timer_, with_matrix ? "assembly" : "assembly (residual)");
        if (with_matrix)
          matrix_ = 0;
        rhs_ = 0;
        Evaluation                           e;
        FEValues<2>                          values(mapping_, fe_, cell_quadrature_,
                                                    update_values | update_gradients | update_JxW_values);
        const FEValuesExtractors::Vector     displacement(0);
        const unsigned                       n_dofs = fe_.n_dofs_per_cell();
        const unsigned                       n_q    = cell_quadrature_.size();
        FullMatrix<double>                   cell_matrix(n_dofs, n_dofs);
        Vector<double>                       cell_rhs(n_dofs);
        std::vector<types::global_dof_index> dofs(n_dofs);
        std::vector<Tensor<1, 2>>            increment(n_q);
        Vector<double>                       du(u);
        du -= reference_;
        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            if (!cell->is_locally_owned() || !e.valid)
              continue;
            values.reinit(cell);
            cell->get_dof_indices(dofs);
            cell_matrix = 0;
            cell_rhs    = 0;
            try
              {
                e.strain_energy += assemble_elastic_cell(
                    values, materials_[int(s_.crystal.disks[cell->material_id()].species)], u,
                    &lambda3_[cell->active_cell_index() * n_q], with_matrix, cell_matrix, cell_rhs);
              }
            catch (const NumericalError &error)
              {
                e.valid = false;
                e.error = std::string(error.what()) + " (disk " +
                          std::to_string(cell->material_id()) + ")";
                continue;
              }
            // Pseudo-viscous term c/2 |u - u_n|^2 (a consistent mass matrix).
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
            distribute(cell_matrix, cell_rhs, dofs, with_matrix);
          }
        for (const auto &gauge : rotation_gauges_)
          {
            if (!gauge.owned || !e.valid)
              continue;
            // About the step's start, not the prediction: frictionless
            // disks have no rotational stiffness, so an extrapolated
            // rotation would keep turning them step after step.
            double rotation = 0;
            for (unsigned i = 0; i < 8; ++i)
              rotation += gauge.derivative[i] * (u[gauge.dofs[i]] - start_[gauge.dofs[i]]);
            e.viscous_energy += 0.5 * gauge.stiffness * rotation * rotation;
            const std::vector<types::global_dof_index> dofs(gauge.dofs.begin(), gauge.dofs.end());
            Vector<double>                             local_rhs(8);
            FullMatrix<double>                         local_matrix(8, 8);
            for (unsigned i = 0; i < 8; ++i)
              {
                local_rhs(i) = -gauge.stiffness * rotation * gauge.derivative[i];
                for (unsigned j = 0; j < 8; ++j)
                  local_matrix(i, j) = gauge.stiffness * gauge.derivative[i] * gauge.derivative[j];
              }
            distribute(local_matrix, local_rhs, dofs, with_matrix);
          }
        if (e.valid)
          {
            const TimerOutput::Scope contact_scope(timer_, "assembly: contact part");
            assemble_contact(u, with_matrix, e);
          }
        if (with_matrix)
          matrix_.compress(VectorOperation::add);
        rhs_.compress(VectorOperation::add);
        e.valid = Utilities::MPI::min(e.valid ? 1 : 0, comm_) == 1;
        if (!e.valid)
          {
            for (const auto &message : Utilities::MPI::all_gather(comm_, e.error))
              if (!message.empty())
                {
                  e.error = message;
                  break;
                }
            return e;
          }
        closed_.resize(candidates_.size(), 0);
        Utilities::MPI::max(closed_, comm_, closed_);
        e.pairs           = std::count(closed_.begin(), closed_.end(), 1);
        e.residual_norm   = rhs_.l2_norm();
        e.strain_energy   = Utilities::MPI::sum(e.strain_energy, comm_);
        e.contact_energy  = Utilities::MPI::sum(e.contact_energy, comm_);
        e.viscous_energy  = Utilities::MPI::sum(e.viscous_energy, comm_);
        e.friction_energy = Utilities::MPI::sum(e.friction_energy, comm_);
        for (auto &f : e.wall_force)
          f = Utilities::MPI::sum(f, comm_);
        e.side_friction = Utilities::MPI::sum(e.side_friction, comm_);
        e.penetration   = Utilities::MPI::max(e.penetration, comm_);
        e.active        = Utilities::MPI::sum(e.active, comm_);
        if (!std::isfinite(e.potential()) || !std::isfinite(e.residual_norm))
          {
            e.valid = false;
            e.error = "non-finite energy or residual";
          }
        return e;
      }

      void assemble_contact(const Vector<double> &u, const bool with_matrix, Evaluation &e)
      {
        std::vector<int> &closed = closed_;
        closed.assign(candidates_.size(), 0);
        for (unsigned index = 0; index < candidates_.size(); ++index)
          for (const unsigned k : candidates_[index].nodes)
            {
              const Candidate    &c    = candidates_[index];
              const BoundaryNode &node = boundaries_[c.slave].nodes[k];
              if (!node.owned)
                continue;
              const NodeContact contact = node_contact(c, node, u);
              const double      lambda  = multiplier(c, k);
              const double      p       = c.penalty.pressure(contact.gap, lambda);
              if (p <= 0)
                continue;
              const double w = node.weight;
              closed[index]  = 1;
              e.contact_energy += w * c.penalty.potential(contact.gap, lambda);
              e.penetration = std::max(e.penetration, -contact.gap);
              ++e.active;
              if (c.against_wall())
                {
                  e.wall_force[c.wall()] += p * w;
                  const std::vector<types::global_dof_index> dofs = {node.x_dof, node.y_dof};
                  Vector<double>                             local_rhs(2);
                  FullMatrix<double>                         local_matrix(2, 2);
                  for (unsigned i = 0; i < 2; ++i)
                    {
                      local_rhs(i) = p * contact.normal[i] * w;
                      for (unsigned j = 0; j < 2; ++j)
                        local_matrix(i, j) = c.penalty.stiffness(contact.gap, lambda) *
                                             contact.normal[i] * contact.normal[j] * w;
                    }
                  const double friction_pressure = slip_pressure(c, k);
                  if (c.friction.active() && friction_pressure > 0)
                    {
                      // The wall does not move along itself: the slip is the node's.
                      const std::array<double, 2> start = position(node, slip_start_);
                      const double tangent[2]           = {-contact.normal[1], contact.normal[0]};
                      const double slip                 = (contact.x[0] - start[0]) * tangent[0] +
                                          (contact.x[1] - start[1]) * tangent[1];
                      e.friction_energy +=
                          w * c.friction.dissipation_potential(slip, friction_pressure);
                      const double traction  = c.friction.traction(slip, friction_pressure),
                                   stiffness = c.friction.stiffness(slip, friction_pressure);
                      if (c.wall() < 2)
                        e.side_friction += traction * tangent[1] * w;
                      for (unsigned i = 0; i < 2; ++i)
                        {
                          local_rhs(i) += traction * tangent[i] * w;
                          for (unsigned j = 0; j < 2; ++j)
                            local_matrix(i, j) += stiffness * tangent[i] * tangent[j] * w;
                        }
                    }
                  distribute(local_matrix, local_rhs, dofs, with_matrix);
                  continue;
                }
              // Node-to-segment by AD: the slave node, then the segment's control points.
              const BodyBoundary &master  = boundaries_[c.master];
              const SplineNodes   control = spline_nodes(master, contact.face, support_point_, u);
              std::vector<types::global_dof_index> dofs      = {node.x_dof, node.y_dof};
              std::vector<double>                  positions = {contact.x[0], contact.x[1]};
              dofs.insert(dofs.end(), control.dofs.begin(), control.dofs.end());
              for (const auto &x : control.x)
                positions.insert(positions.end(), x.begin(), x.end());
              const double       friction_pressure = slip_pressure(c, k);
              const bool         with_friction     = c.friction.active() && friction_pressure > 0;
              const double       trial_at_gap      = c.penalty.trial(contact.gap, lambda);
              Vector<double>     gradient;
              FullMatrix<double> hessian;
              differentiate_node_to_segment(
                  master.loop.segment, contact.xi, contact.on_segment, positions,
                  [&](const auto &ad) -> typename std::decay_t<decltype(ad)>::Number {
                    using Number        = typename std::decay_t<decltype(ad)>::Number;
                    const Number trial  = lambda - c.penalty.epsilon * ad.gap;
                    Number       energy = w * c.penalty.potential_of_trial(trial, trial_at_gap);
                    if (with_friction)
                      {
                        const Number slip = segment_slip(
                            master.loop.segment, ad.xi, ad.slave, ad.nodes,
                            position(node, slip_start_),
                            spline_nodes(master, contact.face, support_point_, slip_start_).x);
                        const Number friction =
                            w * c.friction.dissipation_potential(slip, friction_pressure);
                        e.friction_energy +=
                            Differentiation::AD::ADNumberTraits<Number>::get_scalar_value(friction);
                        energy += friction;
                      }
                    return energy;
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

      // ------------------------------------------------------ Newton, Uzawa
      NewtonReport<Evaluation> newton()
      {
        shift_ = 0;
        return newton_with_line_search<Evaluation>(
            solution_, std::max(residual_tolerance_, s_.equilibrium_tolerance * last_top_force_),
            s_.max_newton,
            [this](const Vector<double> &u, const bool with_matrix) {
              return assemble(u, with_matrix);
            },
            [this](const double previous_alpha) { return shifted_newton_step(previous_alpha); });
      }

      /// The Newton step of the tangent shifted by mu diag(K) (Levenberg-
      /// Marquardt): past a buckling-like instability the tangent is
      /// indefinite and its plain step climbs to a saddle or throws a disk
      /// across its neighbours.  mu grows (x 4) while the line search cuts
      /// the step or the step is no descent direction, and falls (/ 4, to
      /// 0) while full steps are taken, so Newton ends quadratic and the
      /// equilibrium (the residual) is untouched: only the path to it.
      std::pair<Vector<double>, double> shifted_newton_step(const double previous_alpha)
      {
        if (previous_alpha < 1)
          shift_ = std::max(s_.newton_shift, 4 * shift_);
        else
          shift_ = shift_ > 4 * s_.newton_shift ? shift_ / 4 : 0.0;
        std::map<types::global_dof_index, double> diagonal;
        double                                    applied = 0;
        for (unsigned attempt = 0;; ++attempt)
          {
            if (shift_ != applied)
              {
                if (diagonal.empty())
                  for (const auto i : owned_)
                    diagonal[i] = std::abs(matrix_.diag_element(i));
                for (const auto &[i, d] : diagonal)
                  matrix_.add(i, i, (shift_ - applied) * d);
                matrix_.compress(VectorOperation::add);
                applied = shift_;
              }
            {
              const TimerOutput::Scope scope(timer_, "linear solve (MUMPS)");
              linear_solver_.solve(matrix_, update_, rhs_);
            }
            const double slope = -(rhs_ * update_);
            if (slope < 0 || attempt == s_.max_shift_increases)
              return std::make_pair(Vector<double>(update_), slope);
            shift_ = std::max(s_.newton_shift, 10 * shift_);
          }
      }

      /// Uzawa over Newton at the current wall position; the state is
      /// measured with the multipliers of the last Newton solve.
      bool solve_load_state(FeCrystalState &state, Evaluation &settled, std::string &reason)
      {
        for (unsigned k = 0; k < s_.max_uzawa; ++k)
          {
            const NewtonReport<Evaluation> newton_report = newton();
            state.newton_iterations += newton_report.iterations;
            if (!newton_report.converged)
              {
                reason = newton_report.reason;
                return false;
              }
            state.uzawa_iterations += 1;
            settled = newton_report.state;
            // Settled when no node penetrates more than the tolerance: the
            // multipliers then only move the penetration, not the forces;
            // with friction also when its frozen pressure is the current one.
            const bool penetration_settled =
                settled.penetration <= s_.penetration_tolerance * smallest_spacing_;
            if (penetration_settled && s_.friction <= 0)
              return true; // frictionless: no pass over the nodes needed
            const auto pressures = contact_pressures();
            if (update_slip_pressures(pressures) && penetration_settled)
              return true;
            update_multipliers(pressures);
          }
        reason = "the state did not settle (multipliers, stabilisation) in " +
                 std::to_string(s_.max_uzawa) + " outer iterations";
        return false;
      }

      /// The contact pressure of every owned candidate node at the current
      /// solution and multipliers (0: open).
      std::map<MultiplierKey, double> contact_pressures() const
      {
        std::map<MultiplierKey, double> pressures;
        for (const auto &c : candidates_)
          for (const unsigned k : c.nodes)
            {
              const BoundaryNode &node = boundaries_[c.slave].nodes[k];
              if (node.owned)
                pressures[{c.slave, k, c.master}] =
                    c.penalty.pressure(node_contact(c, node, solution_).gap, multiplier(c, k));
            }
        return pressures;
      }

      /// Uzawa: lambda <- the current pressure.
      void update_multipliers(const std::map<MultiplierKey, double> &pressures)
      {
        for (const auto &[key, p] : pressures)
          if (p > 0)
            multipliers_[key] = p;
          else
            multipliers_.erase(key);
      }

      /// Friction's pressure <- the current pressure; whether none moved by
      /// more than the tolerance x the largest (all ranks agree).
      bool update_slip_pressures(const std::map<MultiplierKey, double> &pressures)
      {
        if (s_.friction <= 0)
          return true;
        double                          change = 0, largest = 0;
        std::map<MultiplierKey, double> updated;
        for (const auto &[key, p] : pressures)
          {
            change  = std::max(change, std::abs(p - held(slip_pressures_, key)));
            largest = std::max(largest, p);
            if (p > 0)
              updated[key] = p;
          }
        for (const auto &[key, p] : slip_pressures_) // contacts that left the candidates
          if (!pressures.count(key))
            change = std::max(change, p);
        slip_pressures_ = std::move(updated);
        change          = Utilities::MPI::max(change, comm_);
        largest         = Utilities::MPI::max(largest, comm_);
        return change <= s_.friction_pressure_tolerance * largest;
      }

      /// Any penetrating slave node the candidates missed (all ranks agree)?
      bool missed_contact()
      {
        const std::vector<Candidate> now = broad_phase(solution_);
        return Utilities::MPI::max(covers(candidates_, now) ? 0 : 1, comm_) == 1 && [&] {
          std::set<std::tuple<unsigned, unsigned, int>> known;
          for (const auto &c : candidates_)
            for (const unsigned k : c.nodes)
              known.insert({c.slave, k, c.master});
          int missed = 0;
          for (const auto &c : now)
            for (const unsigned k : c.nodes)
              if (!known.count({c.slave, k, c.master}) &&
                  node_contact(c, boundaries_[c.slave].nodes[k], solution_).gap < 0)
                missed = 1;
          return Utilities::MPI::max(missed, comm_) == 1;
        }();
      }

      // ------------------------------------------------------ load stepping
      /// What a failed solve must give back: the displacements, the contact
      /// multipliers, friction's frozen pressures, the plane-stress state.
      struct Checkpoint
      {
        Vector<double>                  solution;
        std::map<MultiplierKey, double> multipliers, slip_pressures;
        std::vector<double>             lambda3;
      };
      Checkpoint checkpoint() const { return {solution_, multipliers_, slip_pressures_, lambda3_}; }
      void       restore(const Checkpoint &saved)
      {
        solution_       = saved.solution;
        multipliers_    = saved.multipliers;
        slip_pressures_ = saved.slip_pressures;
        lambda3_        = saved.lambda3;
      }

      /// Uzawa over Newton, then again while the contact search finds a
      /// penetrating node the candidates missed.
      bool solve_with_contact_search(FeCrystalState &attempt, Evaluation &settled,
                                     std::string &reason)
      {
        bool ok = solve_load_state(attempt, settled, reason);
        for (unsigned redo = 0; ok && redo < 3 && missed_contact(); ++redo)
          {
            update_candidates(solution_);
            ok = solve_load_state(attempt, settled, reason);
          }
        return ok;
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

      std::string advance_to(const double target, const double spacing, FeCrystalState &state)
      {
        const double smallest = spacing / std::pow(2.0, s_.max_step_cuts);
        while (std::abs(target - displacement_) > 1e-12 * spacing)
          {
            const double direction = target > displacement_ ? 1.0 : -1.0;
            const double increment = direction * std::min(step_, std::abs(target - displacement_));
            const double next      = displacement_ + increment;
            const Checkpoint saved = checkpoint();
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
            const bool     may_raise   = direction > 0 || step_ < 2 * smallest;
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
            state.newton_iterations += attempt.newton_iterations;
            state.uzawa_iterations += attempt.uzawa_iterations;
            const double force = settled.wall_force[3];
            const double work  = work_of(settled);
            if (trace_newton())
              std::fprintf(stderr,
                           "sub-step strain %.6f -> %.6f: %s (%u Newton, %u outer, from %s, "
                           "stabilisation x %g)%s%s\n",
                           displacement_ / s_.crystal.box.height, next / s_.crystal.box.height,
                           ok ? "converged" : "cut", attempt.newton_iterations,
                           attempt.uzawa_iterations, prediction_used_.c_str(),
                           std::pow(s_.snap_stabilisation_factor, snap_level), ok ? "" : ": ",
                           ok ? "" : reason.c_str());
            if (ok)
              {
                step_motion_ = solution_;
                step_motion_ -= saved.solution;
                last_increment_ = increment;
                wall_work_ += work;
                last_top_force_ = force;
                dissipated_ += dissipation;
                friction_work_ += settled.friction_energy;
                displacement_ = next;
                ++state.substeps;
                state.snap_substeps += snap_level > 0;
                last_settled_ = settled;
                if (attempt.newton_iterations <= 6 * attempt.uzawa_iterations)
                  step_ = std::min(spacing, 1.5 * step_);
                continue;
              }
            restore(saved);
            set_top_wall(displacement_);
            step_ *= 0.5;
            if (step_ < smallest)
              {
                std::ostringstream out;
                out << "FE crystal: no convergence from strain "
                    << displacement_ / s_.crystal.box.height << " to "
                    << next / s_.crystal.box.height << " after " << s_.max_step_cuts
                    << " step halvings (last: " << reason << ")";
                return out.str();
              }
          }
        displacement_ = target;
        set_top_wall(target);
        // Relax the reported state: the stabilisation pulled towards the
        // predicted motion; each more solve about the converged state
        // leaves only a fraction c / (c + k) of its force.  Repeated until
        // the vertical forces of the walls balance: top = bottom + the side
        // walls' friction (zero when frictionless).
        // The first relaxation solve takes a tenth of the stabilisation,
        // the others a hundredth: a nearly free mode of stiffness k (a disk
        // held by fresh, soft contacts) keeps c / (c + k) of its viscous
        // force per solve, so a smaller c releases more of it; c stays
        // > 0, which keeps a rattler's tangent regular (a thousandth left
        // Newton without convergence in 30 iterations at every state of
        // the 143-disk crystal).
        const double stepping_viscosity = viscosity_;
        for (unsigned relaxation_solve = 0; relaxation_solve < s_.max_relaxations;
             ++relaxation_solve)
          {
            viscosity_ = stepping_viscosity *
                         std::pow(s_.relaxation_stabilisation, std::min(relaxation_solve + 1, 2u));
            reference_ = solution_;
            start_     = solution_;
            FeCrystalState   relaxation;
            Evaluation       settled;
            std::string      reason;
            const Checkpoint saved   = checkpoint();
            const bool       relaxed = solve_load_state(relaxation, settled, reason);
            state.newton_iterations += relaxation.newton_iterations; // a failed solve's too
            state.uzawa_iterations += relaxation.uzawa_iterations;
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
            if (std::abs(bottom + settled.side_friction - top) <=
                s_.balance_tolerance * std::abs(top))
              break;
          }
        viscosity_ = stepping_viscosity;
        reference_ = solution_;
        start_     = solution_;
        measure(last_settled_, state);
        return "";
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
        if (last_increment_ == 0)
          {
            const double height = s_.crystal.box.height;
            for (unsigned dof = 0; dof < solution_.size(); ++dof)
              if (component_[dof] == 1)
                solution_[dof] = -next * s_.crystal.disks[body_of_dof_[dof]].y / height;
            prediction_used_ = "disks moved with the affine compression";
            return;
          }
        const TimerOutput::Scope     scope(timer_, "prediction");
        const Vector<double>         start = solution_;
        const std::vector<Candidate> kept  = candidates_;
        const double                 ratio = (next - displacement_) / last_increment_;
        Vector<double>               best;
        double                       best_potential = std::numeric_limits<double>::infinity();
        const auto                   consider       = [&](const std::string &name) {
          reference_         = solution_;
          candidates_        = broad_phase(solution_);
          const Evaluation e = assemble(solution_, false);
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
            solution_.add(scale * ratio, step_motion_);
            consider("extrapolation x " + short_string(scale));
          }
        solution_           = start;
        const double height = s_.crystal.box.height - displacement_;
        for (unsigned dof = 0; dof < solution_.size(); ++dof)
          if (component_[dof] == 1)
            solution_[dof] -=
                (next - displacement_) * (support_point_[dof][1] + start[dof]) / height;
        consider("homogeneous compression");
        candidates_ = kept;
        solution_   = best.size() ? best : start;
      }

      // ------------------------------------------------------------ measure
      void measure(const Evaluation &e, FeCrystalState &state)
      {
        const double t           = s_.crystal.thickness;
        state.strain             = displacement_ / s_.crystal.box.height;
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
        std::vector<double>              moment_x(n_bodies_), moment_y(n_bodies_), area(n_bodies_);
        FEValues<2>                      values(mapping_, fe_, cell_quadrature_,
                                                update_values | update_gradients | update_quadrature_points |
                                                    update_JxW_values);
        const FEValuesExtractors::Vector displacement(0);
        std::vector<Tensor<1, 2>>        u(cell_quadrature_.size());
        std::vector<Tensor<2, 2>>        grad(cell_quadrature_.size());
        for (const auto &cell : dof_handler_.active_cell_iterators())
          {
            if (!cell->is_locally_owned())
              continue;
            values.reinit(cell);
            values[displacement].get_function_values(solution_, u);
            values[displacement].get_function_gradients(solution_, grad);
            const unsigned b = cell->material_id();
            for (unsigned q = 0; q < cell_quadrature_.size(); ++q)
              {
                const double da = determinant(unit_symmetric_tensor<2>() + grad[q]) * values.JxW(q);
                moment_x[b] += (values.quadrature_point(q)[0] + u[q][0]) * da;
                moment_y[b] += (values.quadrature_point(q)[1] + u[q][1]) * da;
                area[b] += da;
              }
          }
        Utilities::MPI::sum(moment_x, comm_, moment_x);
        Utilities::MPI::sum(moment_y, comm_, moment_y);
        Utilities::MPI::sum(area, comm_, area);
        state.centroid_x.resize(n_bodies_);
        state.centroid_y.resize(n_bodies_);
        for (unsigned b = 0; b < n_bodies_; ++b)
          {
            state.centroid_x[b] = moment_x[b] / area[b];
            state.centroid_y[b] = moment_y[b] / area[b];
          }
      }

      // -------------------------------------------------------------- output
      void report(FeCrystalState &state, const double done, FeCrystalResult &result)
      {
        state.dofs = dof_handler_.n_dofs();
        if (!state.label.empty())
          write_vtu(state.label);
        result.states.push_back(state);
        if (observer_ && rank_ == 0)
          observer_(state, done);
      }

      void write_vtu(const std::string &label)
      {
        if (s_.output_folder.empty() || !s_.write_vtu)
          return;
        const TimerOutput::Scope scope(timer_, "output");
        const DeformedOutput     output{dof_handler_,
                                    s_.degree,
                                    cell_quadrature_,
                                    solution_,
                                    [this](const unsigned body) -> const NeoHookean     &{
                                      return materials_[int(s_.crystal.disks[body].species)];
                                    },
                                    lambda3_};
        const std::string        record =
            write_deformed_vtu(output, s_.output_folder, "crystal_" + label, 0, comm_);
        records_.emplace_back(displacement_ / s_.crystal.box.height, record);
      }

      void write_pvd() const
      {
        if (rank_ != 0 || records_.empty())
          return;
        std::ostringstream out;
        DataOutBase::write_pvd_record(out, records_);
        write_file_atomically(s_.output_folder / "crystal.pvd", out.str());
      }

      const FeCrystalSettings        &s_;
      const CrystalObserver          &observer_;
      const MPI_Comm                  comm_;
      const unsigned                  rank_;
      const unsigned                  n_bodies_;
      const std::array<NeoHookean, 2> materials_; ///< per Species
      Domain                          walls_;

      parallel::shared::Triangulation<2> triangulation_;
      const FESystem<2>                  fe_;
      const MappingQ<2>                  mapping_;
      DoFHandler<2>                      dof_handler_;
      const QGauss<2>                    cell_quadrature_;
      IndexSet                           owned_;
      std::vector<Point<2>>              support_point_;
      std::vector<unsigned>              component_, body_of_dof_;
      std::vector<BodyBoundary>          boundaries_;
      /// Per body: four rim nodes (at 0, 90, 180, 270 degrees) whose mean
      /// tangential displacement / R measures its rotation, and dtheta/du.
      struct RotationGauge
      {
        std::array<types::global_dof_index, 8> dofs{};
        std::array<double, 8>                  derivative{};
        double                                 stiffness = 0; ///< k [N mm / rad^2 per mm]
        bool                                   owned     = false;
      };
      std::vector<RotationGauge> rotation_gauges_;
      AffineConstraints<double>  constraints_;

      std::vector<Candidate>          candidates_, pattern_candidates_;
      bool                            pattern_ready_ = false;
      std::map<MultiplierKey, double> multipliers_; ///< this rank's slave nodes [MPa]
      std::map<MultiplierKey, double>
          slip_pressures_; ///< friction's frozen pressure, this rank's nodes [MPa]

      PETScWrappers::MPI::SparseMatrix matrix_;
      PETScWrappers::MPI::Vector       rhs_, update_;
      DirectSolver                     linear_solver_{comm_, true};
      Vector<double> solution_, step_motion_, reference_, start_; ///< whole vectors on every rank
      // slip_start_: the last sub-step's start; friction's slip is measured
      // from it through the relaxation solves (they belong to that step: a
      // slip reset there would drop a sliding contact's traction)
      Vector<double> slip_start_;
      // step_motion_: the last converged sub-step's displacement change

      std::vector<double> lambda3_;
      double              shift_ = 0;       ///< Levenberg-Marquardt mu of the current Newton solve
      std::vector<int>    closed_;          ///< per candidate: a node of it in contact (this rank)
      std::string         prediction_used_; ///< for the trace
      unsigned            snap_start_level_ =
          0; ///< the stabilisation level the next sub-step starts at (pass_snap)
      double     soft_modulus_ = 1, viscosity_ = 0, residual_tolerance_ = 1, smallest_spacing_ = 1;
      double     displacement_ = 0, step_ = 0, last_increment_ = 0;
      double     wall_work_ = 0, last_top_force_ = 0, dissipated_ = 0, friction_work_ = 0;
      Evaluation last_settled_;

      std::vector<std::pair<double, std::string>> records_;
      std::ostringstream                          timer_stream_;
      TimerOutput                                 timer_;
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
      require(s.centre_size > 0 && s.centre_size <= 1,
              "centre size = " + short_string(s.centre_size),
              "0 < centre size <= 1 (of the radius)");
      require(s.refinements <= 3, "refinements = " + std::to_string(s.refinements), "0 to 3");
      require(s.stabilisation >= 0 && s.stabilisation < 1,
              "stabilisation = " + short_string(s.stabilisation), "0 <= stabilisation < 1");
      require(s.penalty_factor > 0, "penalty factor = " + short_string(s.penalty_factor), "> 0");
      require(s.snap_stabilisation_factor > 1,
              "snap stabilisation factor = " + short_string(s.snap_stabilisation_factor), "> 1");
      require(s.friction >= 0 && s.friction <= 10, "friction = " + short_string(s.friction),
              "0 <= mu <= 10");
      require(s.friction_slip_scale > 0,
              "friction slip scale = " + short_string(s.friction_slip_scale), "> 0");
      require(s.energy_balance_tolerance >= 0,
              "energy balance tolerance = " + short_string(s.energy_balance_tolerance), ">= 0");
      require(s.broad_phase_margin > 0,
              "broad phase margin = " + short_string(s.broad_phase_margin), "> 0");
    }
  } // namespace

  FeCrystalResult run_fe_crystal(const FeCrystalSettings &settings, const CrystalObserver &observer,
                                 const MPI_Comm comm)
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
    CrystalProblem problem(settings, observer, comm);
    return problem.run();
  }
} // namespace softcrystal
