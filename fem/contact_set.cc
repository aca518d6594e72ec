// The contact of the FE problems (see contact_set.h).
#include "fem/contact_set.h"

#include "common/errors.h"
#include "fem/node_to_segment.h"
#include "fem/node_to_segment_ad.h"

#include <deal.II/base/mpi.h>
#include <deal.II/differentiation/ad.h>
#include <deal.II/lac/full_matrix.h>

#include <algorithm>
#include <set>

namespace softcrystal
{
  using namespace dealii;

  namespace
  {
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

    /// A master segment's nodes: their dofs (x, y of each) and current positions.
    struct MasterPoints
    {
      std::vector<types::global_dof_index> dofs;
      std::vector<std::array<double, 2>>   x;
    };

    double held(const ContactSet::Pressures &values, const ContactSet::Key &key)
    {
      const auto it = values.find(key);
      return it == values.end() ? 0.0 : it->second;
    }
  } // namespace

  ContactSet::ContactSet(const std::vector<BodyBoundary> &boundaries, const DofTable &dofs,
                         const MasterSurface surface, const unsigned degree, ObstacleAt obstacle_at)
    : boundaries_(boundaries)
    , support_point_(dofs.support_point)
    , surface_(surface)
    , degree_(degree)
    , obstacle_at_(std::move(obstacle_at))
  {
  }

  const RigidDisk *ContactSet::rigid_disk(const unsigned body) const
  {
    const auto it = rigid_disks_.find(body);
    return it == rigid_disks_.end() ? nullptr : &it->second;
  }

  // ------------------------------------------------------------ candidates
  bool ContactSet::set_candidates(std::vector<ContactCandidate> found)
  {
    const bool rebuild = !pattern_ready_ || !covers(pattern_candidates_, found);
    candidates_        = std::move(found);
    if (rebuild)
      {
        pattern_candidates_ = candidates_;
        pattern_ready_      = true;
      }
    return rebuild;
  }

  bool ContactSet::covers(const std::vector<ContactCandidate> &wider,
                          const std::vector<ContactCandidate> &narrower)
  {
    std::map<std::pair<unsigned, int>, const ContactCandidate *> index;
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

  std::vector<ContactCandidate> ContactSet::broad_phase(const Vector<double> &u,
                                                        const BroadPhase     &rule) const
  {
    const unsigned n_bodies = boundaries_.size();
    const auto     position = [&](const BoundaryNode &node) {
      return current_position(support_point_, node.x_dof, node.y_dof, u);
    };
    std::vector<BoundingBox> box(n_bodies);
    for (unsigned b = 0; b < n_bodies; ++b)
      for (const auto &node : boundaries_[b].nodes)
        box[b].add(position(node));
    for (const auto &[b, disk] : rigid_disks_)
      {
        const std::array<double, 2> c = disk.centre_at(u);
        box[b].add({c[0] - disk.radius, c[1] - disk.radius});
        box[b].add({c[0] + disk.radius, c[1] + disk.radius});
        for (unsigned o = 0; o < rule.obstacles; ++o)
          if (obstacle_at_(o, c).gap - disk.radius < rule.margin)
            throw NumericalError("contact: rigid disk " + std::to_string(b) +
                                 " comes within the contact margin of wall " + std::to_string(o) +
                                 "; contact between rigid bodies is not modelled");
      }
    std::vector<ContactCandidate> found;
    for (unsigned a = 0; a < n_bodies; ++a)
      for (unsigned b = a + 1; b < n_bodies; ++b)
        {
          if (!box[a].overlaps(box[b], rule.margin))
            continue;
          ContactCandidate c;
          c.slave           = rigid_disk(a) && !rigid_disk(b)           ? b
                              : rigid_disk(b) || rule.is_slave_of(a, b) ? a
                                                                        : b;
          c.master          = c.slave == a ? b : a;
          const auto &slave = boundaries_[c.slave], &master = boundaries_[c.master];
          if (rigid_disk(c.slave)) // two rigid disks: their centres, one point contact
            c.nodes.push_back(0);
          else
            for (unsigned k = 0; k < slave.nodes.size(); ++k)
              if (box[c.master].contains(position(slave.nodes[k]), rule.margin))
                c.nodes.push_back(k);
          if (rigid_disk(c.master))
            {
              if (c.nodes.empty())
                continue;
              c.penalty  = rule.penalty_of(c.slave);
              c.friction = rule.friction_of(c.slave);
              found.push_back(std::move(c));
              continue;
            }
          for (unsigned f = 0; f < master.faces.size(); ++f)
            {
              const auto &face = master.faces[f];
              bool        near = false;
              for (unsigned m = 0; m < face.x_dof.size() && !near; ++m)
                near = box[c.slave].contains(
                    current_position(support_point_, face.x_dof[m], face.y_dof[m], u), rule.margin);
              if (near)
                c.faces.push_back(f);
            }
          if (c.nodes.empty() || c.faces.empty())
            continue;
          c.penalty  = rule.penalty_of(c.slave);
          c.friction = rule.friction_of(c.slave);
          found.push_back(std::move(c));
        }
    for (unsigned b = 0; b < n_bodies; ++b)
      for (unsigned o = 0; o < rule.obstacles && !rigid_disk(b); ++o) // rigid ones: refused above
        {
          ContactCandidate c;
          c.slave  = b;
          c.master = -1 - int(o);
          for (unsigned k = 0; k < boundaries_[b].nodes.size(); ++k)
            if (obstacle_at_(o, position(boundaries_[b].nodes[k])).gap < rule.margin)
              c.nodes.push_back(k);
          if (c.nodes.empty())
            continue;
          c.penalty  = rule.penalty_of(b);
          c.friction = rule.friction_of(b);
          found.push_back(std::move(c));
        }
    return found;
  }

  // ---------------------------------------------------------- narrow phase
  namespace
  {
    /// The segments of master face f: the face itself, or its loop segments.
    std::vector<unsigned> segments_of(const BodyBoundary &master, const MasterSurface surface,
                                      const unsigned face)
    {
      if (surface == MasterSurface::faces)
        return {face};
      return master.loop.segments_of_face[face];
    }

    MasterPoints master_points(const BodyBoundary &master, const MasterSurface surface,
                               const unsigned segment, const std::vector<Point<2>> &support_point,
                               const Vector<double> &u)
    {
      MasterPoints points;
      if (surface == MasterSurface::faces)
        {
          const BoundaryFace &face = master.faces[segment];
          for (unsigned m = 0; m < face.x_dof.size(); ++m)
            {
              points.dofs.push_back(face.x_dof[m]);
              points.dofs.push_back(face.y_dof[m]);
            }
          points.x = current_nodes(support_point, face, u);
          return points;
        }
      const SplineNodes control = spline_nodes(master, segment, support_point, u);
      points.dofs.assign(control.dofs.begin(), control.dofs.end());
      points.x = control.x;
      return points;
    }

    /// Calls f with the shape of `segment` of the master (its own face
    /// segment, or the loop's spline).
    template <typename Function>
    decltype(auto) with_shape(const BodyBoundary &master, const MasterSurface surface,
                              const unsigned segment, Function &&f)
    {
      if (surface == MasterSurface::faces)
        return f(master.faces[segment].segment);
      return f(master.loop.segment);
    }
  } // namespace

  NodeContact ContactSet::node_contact(const ContactCandidate &c, const BoundaryNode &node,
                                       const Vector<double> &u) const
  {
    NodeContact contact;
    contact.x = current_position(support_point_, node.x_dof, node.y_dof, u);
    if (c.against_obstacle())
      {
        const RigidObstacle::Contact o = obstacle_at_(c.obstacle(), contact.x);
        contact.gap                    = o.gap;
        contact.normal                 = o.normal;
        contact.normal_derivative      = o.normal_derivative;
        return contact;
      }
    if (const RigidDisk *disk = rigid_disk(unsigned(c.master)))
      {
        const std::array<double, 2> centre = disk->centre_at(u);
        const Tensor<1, 2>          from{{contact.x[0] - centre[0], contact.x[1] - centre[1]}};
        const double                distance = from.norm();
        const RigidDisk            *slave    = rigid_disk(c.slave); // its node: the centre
        contact.gap    = distance - disk->radius - (slave ? slave->radius : 0.0);
        contact.normal = from / distance; // its derivative: assemble_rigid_disk_node
        return contact;
      }
    // The closest master segment over the candidate faces (those the node
    // projects onto inside first); on a loop, segments whose start node is
    // far (several of its longest faces: a graded rim's faces differ) are
    // skipped cheaply.
    const BodyBoundary &master = boundaries_[c.master];
    const double        reach  = 4 * master.longest_face;
    Projection          best;
    for (const unsigned f : c.faces)
      for (const unsigned segment : segments_of(master, surface_, f))
        {
          const MasterPoints points = master_points(master, surface_, segment, support_point_, u);
          if (surface_ == MasterSurface::spline_loop)
            {
              const double dx = points.x[1][0] - contact.x[0], dy = points.x[1][1] - contact.x[1];
              if (dx * dx + dy * dy > reach * reach)
                continue;
            }
          const Projection p = with_shape(master, surface_, segment, [&](const auto &shape) {
            return project(shape, contact.x, points.x);
          });
          if (p.better_than(best))
            {
              best            = p;
              contact.segment = int(segment);
            }
        }
    if (contact.segment < 0)
      return contact;
    contact.xi         = best.xi;
    contact.on_segment = best.on_segment;
    double             n[2];
    const MasterPoints points = master_points(master, surface_, contact.segment, support_point_, u);
    contact.gap       = with_shape(master, surface_, contact.segment, [&](const auto &shape) {
      return segment_gap(shape, contact.xi, contact.x, points.x, n);
    });
    contact.normal[0] = n[0];
    contact.normal[1] = n[1];
    return contact;
  }

  double ContactSet::multiplier(const ContactCandidate &c, const unsigned k) const
  {
    return held(multipliers_, {c.slave, k, c.master});
  }

  double ContactSet::slip_pressure(const ContactCandidate &c, const unsigned k) const
  {
    return held(slip_pressures_, {c.slave, k, c.master});
  }

  std::optional<AugmentedPenalty> ContactSet::pressing_law(const ContactCandidate &c,
                                                           const unsigned          k,
                                                           const NodeContact      &contact) const
  {
    if (frozen_ && active_.count({c.slave, k, c.master}))
      return c.penalty.held_to_surface();
    if (c.penalty.pressure(contact.gap, multiplier(c, k)) <= 0)
      return std::nullopt;
    return c.penalty;
  }

  // -------------------------------------------------------------- assembly
  void ContactSet::assemble(const Vector<double> &u, const Vector<double> &slip_start,
                            const bool with_matrix, FeBodies &system, ContactSums &sums,
                            const std::function<void(const PressedNode &)> &pressed) const
  {
    sums.closed.assign(candidates_.size(), 0);
    for (unsigned index = 0; index < candidates_.size(); ++index)
      for (const unsigned k : candidates_[index].nodes)
        {
          const ContactCandidate &c    = candidates_[index];
          const BoundaryNode     &node = boundaries_[c.slave].nodes[k];
          if (!node.owned)
            continue;
          const NodeContact                     contact = node_contact(c, node, u);
          const std::optional<AugmentedPenalty> law     = pressing_law(c, k, contact);
          if (!law)
            continue;
          const double lambda = multiplier(c, k);
          const double p      = law->pressure(contact.gap, lambda);
          const double w      = node.weight;
          sums.closed[index]  = 1;
          sums.energy += w * law->potential(contact.gap, lambda);
          sums.penetration = std::max(sums.penetration, -contact.gap);
          ++sums.active;
          double tangential_traction = 0;
          if (c.against_obstacle())
            assemble_obstacle_node(c, k, node, contact, *law, lambda, p, slip_start, with_matrix,
                                   system, sums, tangential_traction);
          else if (rigid_disk(unsigned(c.master)))
            assemble_rigid_disk_node(c, k, node, contact, *law, lambda, u, slip_start, with_matrix,
                                     system, sums);
          else
            assemble_segment_node(c, k, node, contact, *law, lambda, u, slip_start, with_matrix,
                                  system, sums);
          if (pressed)
            pressed({c, index, contact, p, w, tangential_traction});
        }
  }

  void ContactSet::assemble_obstacle_node(const ContactCandidate &c, const unsigned k,
                                          const BoundaryNode &node, const NodeContact &contact,
                                          const AugmentedPenalty &law, const double lambda,
                                          const double p, const Vector<double> &slip_start,
                                          const bool with_matrix, FeBodies &system,
                                          ContactSums &sums, double &tangential_traction) const
  {
    const double                               w    = node.weight;
    const std::vector<types::global_dof_index> dofs = {node.x_dof, node.y_dof};
    Vector<double>                             local_rhs(2);
    FullMatrix<double>                         local_matrix(2, 2);
    const double                               stiffness = law.stiffness(contact.gap, lambda);
    for (unsigned i = 0; i < 2; ++i)
      {
        local_rhs(i) = p * contact.normal[i] * w;
        for (unsigned j = 0; j < 2; ++j)
          local_matrix(i, j) = (stiffness * contact.normal[i] * contact.normal[j] -
                                p * contact.normal_derivative[i][j]) *
                               w;
      }
    const double friction_pressure = slip_pressure(c, k);
    if (c.friction.active() && friction_pressure > 0)
      {
        // The obstacle does not move along itself: the slip is the node's.
        const std::array<double, 2> start =
            current_position(support_point_, node.x_dof, node.y_dof, slip_start);
        const double tangent[2] = {-contact.normal[1], contact.normal[0]};
        const double slip =
            (contact.x[0] - start[0]) * tangent[0] + (contact.x[1] - start[1]) * tangent[1];
        sums.friction_energy += w * c.friction.dissipation_potential(slip, friction_pressure);
        const double traction    = c.friction.traction(slip, friction_pressure),
                     stiffness_t = c.friction.stiffness(slip, friction_pressure);
        tangential_traction      = traction;
        for (unsigned i = 0; i < 2; ++i)
          {
            local_rhs(i) += traction * tangent[i] * w;
            for (unsigned j = 0; j < 2; ++j)
              local_matrix(i, j) += stiffness_t * tangent[i] * tangent[j] * w;
          }
      }
    system.distribute(local_matrix, local_rhs, dofs, with_matrix);
  }

  void ContactSet::assemble_rigid_disk_node(const ContactCandidate &c, const unsigned k,
                                            const BoundaryNode &node, const NodeContact &contact,
                                            const AugmentedPenalty &law, const double lambda,
                                            const Vector<double> &u,
                                            const Vector<double> &slip_start,
                                            const bool with_matrix, FeBodies &system,
                                            ContactSums &sums) const
  {
    // Variables v: the slave node's position x, the disk's centre c and
    // rotation theta (and a rigid slave's rotation: its node is its centre,
    // its surface point r_s n nearer).  In closed form, with d = x - c,
    // rho = |d|, n = d / rho, t = (-n_y, n_x), P = t t^T:
    //   g = rho - r - r_s,          dg/dv = (n, -n, 0, 0),
    //   d2g/dx2 = P / rho (x and c blocks with signs);
    //   s = t . (d - d0) - r dtheta - r_s dtheta_s (d0 at the slip start),
    //   ds/dv = (q, -q, -r, -r_s),  q = t (n . d0) / rho,
    //   d2s/dd2 = [(t . d0) P - (n . d0)(n t^T + t n^T)] / rho^2;
    // residual w p dg/dv + w tau ds/dv, tangent w k_n dg dg^T - w p d2g
    // + w k_t ds ds^T - w tau d2s (tau = -dD/ds, k_t = d2D/ds2).
    const RigidDisk                     &disk   = *rigid_disk(unsigned(c.master));
    const RigidDisk                     *rigid  = rigid_disk(c.slave);
    const std::array<double, 2>          centre = disk.centre_at(u);
    std::vector<types::global_dof_index> dofs = {node.x_dof, node.y_dof, disk.dofs[0], disk.dofs[1],
                                                 disk.dofs[2]};
    if (rigid)
      dofs.push_back(rigid->dofs[2]);
    const unsigned     n_v = dofs.size();
    const double       w   = node.weight;
    const Tensor<1, 2> d{{contact.x[0] - centre[0], contact.x[1] - centre[1]}};
    const double       rho = d.norm();
    const Tensor<1, 2> n   = d / rho;
    const Tensor<1, 2> t{{-n[1], n[0]}};
    const double p = law.pressure(contact.gap, lambda), k_n = law.stiffness(contact.gap, lambda);
    std::vector<double> dg(n_v, 0.0), ds(n_v, 0.0);
    for (unsigned i = 0; i < 2; ++i)
      {
        dg[i]     = n[i];
        dg[2 + i] = -n[i];
      }
    // The (x, c) blocks of a 2 x 2 second derivative: +H, -H, -H, +H.
    const auto add_blocks = [](FullMatrix<double> &m, const Tensor<2, 2> &h, const double f) {
      for (unsigned i = 0; i < 2; ++i)
        for (unsigned j = 0; j < 2; ++j)
          {
            m(i, j) += f * h[i][j];
            m(2 + i, 2 + j) += f * h[i][j];
            m(i, 2 + j) -= f * h[i][j];
            m(2 + i, j) -= f * h[i][j];
          }
    };
    const Tensor<2, 2> projector = outer_product(t, t);
    Vector<double>     rhs(n_v);
    FullMatrix<double> matrix(n_v, n_v);
    for (unsigned i = 0; i < n_v; ++i)
      {
        rhs(i) = w * p * dg[i];
        for (unsigned j = 0; j < n_v; ++j)
          matrix(i, j) = w * k_n * dg[i] * dg[j];
      }
    add_blocks(matrix, projector / rho, -w * p);
    const double friction_pressure = slip_pressure(c, k);
    if (c.friction.active() && friction_pressure > 0)
      {
        const std::array<double, 2> node_start =
            current_position(support_point_, node.x_dof, node.y_dof, slip_start);
        const std::array<double, 2> centre_start = disk.centre_at(slip_start);
        const Tensor<1, 2> d0{{node_start[0] - centre_start[0], node_start[1] - centre_start[1]}};
        const double       slip =
            t * (d - d0) - disk.radius * (u[disk.dofs[2]] - slip_start[disk.dofs[2]]) -
            (rigid ? rigid->radius * (u[rigid->dofs[2]] - slip_start[rigid->dofs[2]]) : 0.0);
        const Tensor<1, 2> q = t * (n * d0) / rho;
        for (unsigned i = 0; i < 2; ++i)
          {
            ds[i]     = q[i];
            ds[2 + i] = -q[i];
          }
        ds[4] = -disk.radius;
        if (rigid)
          ds[5] = -rigid->radius;
        const double tau = c.friction.traction(slip, friction_pressure),
                     k_t = c.friction.stiffness(slip, friction_pressure);
        sums.friction_energy += w * c.friction.dissipation_potential(slip, friction_pressure);
        for (unsigned i = 0; i < n_v; ++i)
          {
            rhs(i) += w * tau * ds[i];
            for (unsigned j = 0; j < n_v; ++j)
              matrix(i, j) += w * k_t * ds[i] * ds[j];
          }
        const Tensor<2, 2> slip_curvature =
            ((t * d0) * projector - (n * d0) * (outer_product(n, t) + outer_product(t, n))) /
            (rho * rho);
        add_blocks(matrix, slip_curvature, -w * tau);
      }
    system.distribute(matrix, rhs, dofs, with_matrix);
  }

  void ContactSet::assemble_segment_node(const ContactCandidate &c, const unsigned k,
                                         const BoundaryNode &node, const NodeContact &contact,
                                         const AugmentedPenalty &law, const double lambda,
                                         const Vector<double> &u, const Vector<double> &slip_start,
                                         const bool with_matrix, FeBodies &system,
                                         ContactSums &sums) const
  {
    // Independent variables: the slave node, then the segment's nodes.
    const BodyBoundary &master = boundaries_[c.master];
    const MasterPoints points = master_points(master, surface_, contact.segment, support_point_, u);
    std::vector<types::global_dof_index> dofs      = {node.x_dof, node.y_dof};
    std::vector<double>                  positions = {contact.x[0], contact.x[1]};
    dofs.insert(dofs.end(), points.dofs.begin(), points.dofs.end());
    for (const auto &x : points.x)
      positions.insert(positions.end(), x.begin(), x.end());
    const double       w                 = node.weight;
    const double       friction_pressure = slip_pressure(c, k);
    const bool         with_friction     = c.friction.active() && friction_pressure > 0;
    const double       trial_at_gap      = law.trial(contact.gap, lambda);
    Vector<double>     gradient;
    FullMatrix<double> hessian;
    with_shape(master, surface_, contact.segment, [&](const auto &shape) {
      differentiate_node_to_segment(
          shape, contact.xi, contact.on_segment, positions,
          [&](const auto &ad) -> typename std::decay_t<decltype(ad)>::Number {
            using Number        = typename std::decay_t<decltype(ad)>::Number;
            const Number trial  = lambda - law.epsilon * ad.gap;
            Number       energy = law.weighted_potential_of_trial(w, trial, trial_at_gap);
            if (with_friction)
              {
                const Number slip = segment_slip(
                    shape, ad.xi, ad.slave, ad.nodes,
                    current_position(support_point_, node.x_dof, node.y_dof, slip_start),
                    master_points(master, surface_, contact.segment, support_point_, slip_start).x);
                const Number friction =
                    w * c.friction.dissipation_potential(slip, friction_pressure);
                sums.friction_energy +=
                    Differentiation::AD::ADNumberTraits<Number>::get_scalar_value(friction);
                energy += friction;
              }
            return energy;
          },
          with_matrix, gradient, hessian);
    });
    system.distribute(hessian, gradient, dofs, with_matrix);
  }

  void ContactSet::add_couplings(DynamicSparsityPattern &pattern, const IndexSet &owned,
                                 const Vector<double> &u) const
  {
    for (const auto &c : candidates_)
      {
        if (c.against_obstacle())
          continue;
        std::vector<types::global_dof_index> master;
        if (const RigidDisk *disk = rigid_disk(unsigned(c.master)))
          {
            master.assign(disk->dofs.begin(), disk->dofs.end());
            for (const auto i : master)
              if (owned.is_element(i))
                for (const auto j : master)
                  pattern.add(i, j);
          }
        const BodyBoundary &surface = boundaries_[c.master];
        for (const unsigned f : c.faces)
          for (const unsigned segment : segments_of(surface, surface_, f))
            {
              // A segment's control points span two faces (cells): they
              // couple among themselves too.
              const MasterPoints control =
                  master_points(surface, surface_, segment, support_point_, u);
              master.insert(master.end(), control.dofs.begin(), control.dofs.end());
              for (const auto i : control.dofs)
                if (owned.is_element(i))
                  for (const auto j : control.dofs)
                    pattern.add(i, j);
            }
        for (const unsigned k : c.nodes)
          {
            const BoundaryNode &node = boundaries_[c.slave].nodes[k];
            if (!node.owned)
              continue;
            std::vector<types::global_dof_index> slave = {node.x_dof, node.y_dof};
            if (const RigidDisk *rigid = rigid_disk(c.slave))
              slave.push_back(rigid->dofs[2]);
            for (const auto dof : slave)
              {
                for (const auto m : master)
                  {
                    pattern.add(dof, m);
                    pattern.add(m, dof);
                  }
                for (const auto other : slave)
                  pattern.add(dof, other);
              }
          }
      }
  }

  // ------------------------------------------------ augmented Lagrangian
  ContactSet::Pressures ContactSet::pressures(const Vector<double> &u) const
  {
    Pressures result;
    for_each_owned_node([&](const ContactCandidate &c, const unsigned k, const BoundaryNode &node) {
      const NodeContact                     contact = node_contact(c, node, u);
      const std::optional<AugmentedPenalty> law     = pressing_law(c, k, contact);
      // a node held to the surface that pulls carries no pressure
      result[{c.slave, k, c.master}] =
          law ? std::max(0.0, law->pressure(contact.gap, multiplier(c, k))) : 0.0;
    });
    return result;
  }

  void ContactSet::freeze_active_set(const Vector<double> &u)
  {
    active_.clear();
    for_each_owned_node([&](const ContactCandidate &c, const unsigned k, const BoundaryNode &node) {
      if (c.penalty.pressure(node_contact(c, node, u).gap, multiplier(c, k)) > 0)
        active_.insert({c.slave, k, c.master});
    });
    frozen_ = true;
  }

  bool ContactSet::update_active_set(const Vector<double> &u, const MPI_Comm comm)
  {
    std::set<Key> updated;
    int           changed = 0;
    for_each_owned_node([&](const ContactCandidate &c, const unsigned k, const BoundaryNode &node) {
      const Key    key = {c.slave, k, c.master};
      const double x   = c.penalty.trial(node_contact(c, node, u).gap, multiplier(c, k));
      const bool   was = active_.count(key) > 0;
      const bool   is  = was ? x >= -c.penalty.smoothing : x > c.penalty.smoothing;
      changed |= int(was && !is); // a node that entered pressed by the unilateral law
                                  // is already solved for
      if (is)
        updated.insert(key);
    });
    active_ = std::move(updated); // nodes that left the candidates leave the set
    return Utilities::MPI::max(changed, comm) == 0;
  }

  void ContactSet::update_multipliers(const Pressures &pressures)
  {
    for (const auto &[key, p] : pressures)
      if (p > 0)
        multipliers_[key] = p;
      else
        multipliers_.erase(key);
  }

  bool ContactSet::update_slip_pressures(const Pressures &pressures, const double tolerance,
                                         const MPI_Comm comm)
  {
    double    change = 0, largest = 0;
    Pressures updated;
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
    change          = Utilities::MPI::max(change, comm);
    largest         = Utilities::MPI::max(largest, comm);
    return change <= tolerance * largest;
  }

  bool ContactSet::misses_penetration(const std::vector<ContactCandidate> &now,
                                      const Vector<double> &u, const MPI_Comm comm) const
  {
    if (Utilities::MPI::max(covers(candidates_, now) ? 0 : 1, comm) == 0)
      return false;
    std::set<Key> known;
    for (const auto &c : candidates_)
      for (const unsigned k : c.nodes)
        known.insert({c.slave, k, c.master});
    int missed = 0;
    for (const auto &c : now)
      for (const unsigned k : c.nodes)
        if (!known.count({c.slave, k, c.master}) &&
            node_contact(c, boundaries_[c.slave].nodes[k], u).gap < 0)
          missed = 1;
    return Utilities::MPI::max(missed, comm) == 1;
  }
} // namespace softcrystal
