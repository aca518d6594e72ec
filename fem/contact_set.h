// The contact of the FE problems, written once: which slave nodes may touch
// which master (candidates, found by a broad phase), the narrow phase (the
// gap of a slave node to the master surface or a rigid obstacle), the
// contact part of the potential with its residual and tangent, and the
// augmented-Lagrangian state between solves (multipliers lambda and
// friction's frozen pressures, per slave node).
//
// Per pressed slave node k of weight w_k (node p_k > 0) the potential gets
//
//   w_k psi(g_k; lambda_k)                      (augmented_penalty.h)
//   + w_k mu p*_k (sqrt(s_k^2 + eps^2) - eps)   (regularised_coulomb.h; p*_k frozen)
//
// against a rigid obstacle in closed form (n, dn/dx from the obstacle),
// against a rigid disk with dofs (the FE crystal's much stiffer disks: its
// centre c and rotation theta are unknowns, g = |x - c| - r exact, the
// slip t . (dx - dc) - r dtheta) by AD over the node and the disk's three
// dofs (two rigid disks: one point contact between their surfaces, the
// slip the relative motion of their surface points), against a deformable master by node-to-segment AD (node_to_segment_ad.h)
// over the master's surface: its FE faces (an open arc: the contact cell's
// quarter disks) or the C1 spline through its boundary loop (closed bodies:
// the FE crystal).  The Uzawa update is lambda <- p(g); friction's pressure
// follows the current one until it moves by less than a tolerance.
//
// Active set: by default each evaluation decides which nodes press
// (p(x) > 0).  Frozen (freeze_active_set), the nodes of the set are held
// bilaterally (augmented_penalty.h) for a whole Newton solve: they cannot
// leave it from one iteration to the next (many bodies: some node always
// does); the others still press by the unilateral law, so a node that
// closes is caught at once (left free, the predicted motion pushed nodes
// deep into their neighbours, and the next solve started 18 N/mm out of
// balance).  Between solves update_active_set drops the nodes that pull
// and adds those that press, each by more than the smoothing pressure x0
// (the hysteresis that keeps a node at the edge of a contact from
// flipping forever); the state is settled when none had to be dropped.
// Lengths mm, pressures MPa, energies per unit thickness.
#pragma once

#include "fem/augmented_penalty.h"
#include "fem/body_boundary.h"
#include "fem/fe_bodies.h"
#include "fem/regularised_coulomb.h"
#include "fem/rigid_obstacle.h"

#include <deal.II/base/tensor.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <mpi.h>

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <tuple>
#include <vector>

namespace softcrystal
{
  /// A slave body's nodes against a master body (master >= 0) or a rigid
  /// obstacle (master = -1 - obstacle index), and the master faces near them.
  struct ContactCandidate
  {
    unsigned              slave  = 0;
    int                   master = -1;
    std::vector<unsigned> nodes, faces; ///< indices into the bodies' BodyBoundary, ascending
    AugmentedPenalty      penalty;
    RegularisedCoulomb    friction;

    bool     against_obstacle() const { return master < 0; }
    unsigned obstacle() const { return unsigned(-1 - master); }
  };

  /// A rigid disk as a contact master: a body with no mesh, its centre
  /// moved by two dofs and turned by a third.
  struct RigidDisk
  {
    dealii::Point<2>                               centre; ///< reference [mm]
    double                                         radius = 0;
    std::array<dealii::types::global_dof_index, 3> dofs{}; ///< x, y [mm], rotation [rad]

    /// The current centre at displacements u.
    std::array<double, 2> centre_at(const dealii::Vector<double> &u) const
    {
      return {centre[0] + u[dofs[0]], centre[1] + u[dofs[1]]};
    }
  };

  /// The gap of one slave node at the current displacements.
  struct NodeContact
  {
    double                gap = INFINITY;
    dealii::Tensor<1, 2>  normal;
    dealii::Tensor<2, 2>  normal_derivative; ///< dn/dx (obstacles)
    int                   segment    = -1;   ///< master face or loop segment (-1: none)
    double                xi         = 0;
    bool                  on_segment = true;
    std::array<double, 2> x{};
  };

  /// How a master body's surface is represented.
  enum class MasterSurface
  {
    faces,      ///< each FE face its own Lagrange segment (open arcs)
    spline_loop ///< the C1 spline through the closed boundary loop
  };

  /// A pressed slave node, for the problem's measurements.
  struct PressedNode
  {
    const ContactCandidate &candidate;
    unsigned                candidate_index;
    const NodeContact      &contact;
    double                  pressure = 0; ///< p [MPa]
    double                  weight   = 0; ///< w [mm]
    /// Against an obstacle with friction: the friction traction along the
    /// tangent (-n_y, n_x) [MPa]; else 0.
    double tangential_traction = 0;
  };

  /// The contact part of one assembly on this rank.
  struct ContactSums
  {
    double           energy          = 0; ///< sum w psi
    double           friction_energy = 0; ///< sum w D(slip)
    double           penetration     = 0; ///< largest -g of a pressed node
    unsigned         active          = 0; ///< pressed nodes
    std::vector<int> closed;              ///< per candidate: 1 if a node of it is pressed
  };

  /// What the broad phase needs from the problem.
  struct BroadPhase
  {
    double                                            margin    = 0; ///< [mm]
    unsigned                                          obstacles = 0;
    std::function<bool(unsigned a, unsigned b)>       is_slave_of;
    std::function<AugmentedPenalty(unsigned slave)>   penalty_of;
    std::function<RegularisedCoulomb(unsigned slave)> friction_of;
  };

  class ContactSet
  {
  public:
    using Key       = std::tuple<unsigned, unsigned, int>; ///< slave body, node, master
    using Pressures = std::map<Key, double>;
    /// An obstacle's gap, normal and curvature at a current point.
    using ObstacleAt =
        std::function<RigidObstacle::Contact(unsigned obstacle, const std::array<double, 2> &x)>;

    /// What a failed solve must give back.
    struct State
    {
      Pressures     multipliers, slip_pressures;
      bool          frozen = false;
      std::set<Key> active;
    };

    ContactSet(const std::vector<BodyBoundary> &boundaries, const DofTable &dofs,
               MasterSurface surface, unsigned degree, ObstacleAt obstacle_at);

    const std::vector<ContactCandidate> &candidates() const { return candidates_; }

    /// The bodies that are rigid disks: masters of every deformable body;
    /// two of them meet at one point, the first (lower index) the slave,
    /// its boundary one node at its centre (its gap is then less its
    /// radius).  A rigid disk that comes within the broad phase's margin
    /// of an obstacle is a NumericalError (not modelled).
    void set_rigid_disks(std::map<unsigned, RigidDisk> disks) { rigid_disks_ = std::move(disks); }
    /// The rigid disk of body b, or none.
    const RigidDisk *rigid_disk(unsigned body) const;

    /// Replaces the candidates; whether the matrix needs a new pattern
    /// (they hold a coupling the last pattern did not).
    bool set_candidates(std::vector<ContactCandidate> found);
    /// Replaces them for an evaluation only (the pattern is kept).
    void swap_candidates(std::vector<ContactCandidate> &other) { candidates_.swap(other); }

    /// Candidates at u: body pairs whose bounding boxes (plus the margin)
    /// overlap, and bodies within the margin of an obstacle (every rank
    /// finds the same list).
    std::vector<ContactCandidate> broad_phase(const dealii::Vector<double> &u,
                                              const BroadPhase             &rule) const;

    NodeContact node_contact(const ContactCandidate &c, const BoundaryNode &node,
                             const dealii::Vector<double> &u) const;

    /// The contact part of Pi at u into the system (this rank's slave
    /// nodes), friction's slip measured from `slip_start`; `pressed` is
    /// told of every pressed node.
    void assemble(const dealii::Vector<double> &u, const dealii::Vector<double> &slip_start,
                  bool with_matrix, FeBodies &system, ContactSums &sums,
                  const std::function<void(const PressedNode &)> &pressed) const;

    /// The couplings of the candidates' slave nodes with their master
    /// segments' control points (spline_loop surfaces).
    void add_couplings(dealii::DynamicSparsityPattern &pattern, const dealii::IndexSet &owned,
                       const dealii::Vector<double> &u) const;

    /// p(g) of every owned candidate node at u and the current multipliers.
    Pressures pressures(const dealii::Vector<double> &u) const;
    /// Uzawa: lambda <- p.
    void update_multipliers(const Pressures &pressures);
    /// Friction's pressure <- p; whether none moved by more than
    /// `tolerance` x the largest (all ranks agree).
    bool update_slip_pressures(const Pressures &pressures, double tolerance, MPI_Comm comm);

    /// Freezes the active set: the owned candidate nodes with p > 0 at u.
    void freeze_active_set(const dealii::Vector<double> &u);
    /// Back to deciding per evaluation.
    void release_active_set() { frozen_ = false; }
    bool active_set_frozen() const { return frozen_; }
    /// Adds the nodes that press, drops those that pull (each beyond the
    /// smoothing pressure); whether none was dropped (all ranks agree).
    bool update_active_set(const dealii::Vector<double> &u, MPI_Comm comm);

    /// A penetrating node of `now` the current candidates do not hold (all ranks agree)?
    bool misses_penetration(const std::vector<ContactCandidate> &now,
                            const dealii::Vector<double> &u, MPI_Comm comm) const;

    State state() const { return {multipliers_, slip_pressures_, frozen_, active_}; }
    void  restore(const State &saved)
    {
      multipliers_    = saved.multipliers;
      slip_pressures_ = saved.slip_pressures;
      frozen_         = saved.frozen;
      active_         = saved.active;
    }

    /// Whether `wider` holds every node and face of `narrower`.
    static bool covers(const std::vector<ContactCandidate> &wider,
                       const std::vector<ContactCandidate> &narrower);

  private:
    double multiplier(const ContactCandidate &c, unsigned k) const;
    /// f(candidate, node index, node) for every candidate slave node this rank owns.
    template <typename F>
    void for_each_owned_node(F &&f) const
    {
      for (const auto &c : candidates_)
        for (const unsigned k : c.nodes)
          if (const BoundaryNode &node = boundaries_[c.slave].nodes[k]; node.owned)
            f(c, k, node);
    }
    /// The law node k of c is pressed with, or none (not pressed) at `contact`.
    std::optional<AugmentedPenalty> pressing_law(const ContactCandidate &c, unsigned k,
                                                 const NodeContact &contact) const;
    double                          slip_pressure(const ContactCandidate &c, unsigned k) const;
    void assemble_obstacle_node(const ContactCandidate &c, unsigned k, const BoundaryNode &node,
                                const NodeContact &contact, const AugmentedPenalty &law,
                                double lambda, double p, const dealii::Vector<double> &slip_start,
                                bool with_matrix, FeBodies &system, ContactSums &sums,
                                double &tangential_traction) const;
    void assemble_rigid_disk_node(const ContactCandidate &c, unsigned k, const BoundaryNode &node,
                                  const NodeContact &contact, const AugmentedPenalty &law,
                                  double lambda, const dealii::Vector<double> &u,
                                  const dealii::Vector<double> &slip_start, bool with_matrix,
                                  FeBodies &system, ContactSums &sums) const;
    void assemble_segment_node(const ContactCandidate &c, unsigned k, const BoundaryNode &node,
                               const NodeContact &contact, const AugmentedPenalty &law,
                               double lambda, const dealii::Vector<double> &u,
                               const dealii::Vector<double> &slip_start, bool with_matrix,
                               FeBodies &system, ContactSums &sums) const;

    const std::vector<BodyBoundary>     &boundaries_;
    const std::vector<dealii::Point<2>> &support_point_;
    const MasterSurface                  surface_;
    const unsigned                       degree_;
    const ObstacleAt                     obstacle_at_;
    std::map<unsigned, RigidDisk>        rigid_disks_; ///< by body
    std::vector<ContactCandidate>        candidates_, pattern_candidates_;
    bool                                 pattern_ready_ = false;
    Pressures                            multipliers_; ///< this rank's slave nodes [MPa]; absent: 0
    Pressures     slip_pressures_; ///< friction's frozen pressure, this rank's nodes [MPa]
    bool          frozen_ = false;
    std::set<Key> active_; ///< the frozen active set, this rank's nodes
  };
} // namespace softcrystal
