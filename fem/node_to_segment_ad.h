// The gradient and Hessian of one node-to-segment contact energy by
// automatic differentiation (deal.II's EnergyFunctional helper, Sacado
// DFad<DFad>), shared by the pair contact cell and the FE crystal.
//
// Independent variables: the slave node's current position, then the
// master segment's nodes (control points), 2 (1 + n) numbers [mm].  The
// closest-point parameter is recomputed from the converged double xi by
// two Newton steps in AD numbers, so its derivative d xi*/du is exact (an
// end point, on_segment = false, stays put); the gap follows
// (node_to_segment.h).  The caller's energy of that contact (penalty,
// friction) [N mm] is differentiated; the outputs are -dE/dx (the nodal
// forces, the residual's sign) and d2E/dx2 [N/mm].
#pragma once

#include "node_to_segment.h"

#include <deal.II/differentiation/ad.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <vector>

namespace softcrystal
{
  /// The contact's variables in AD numbers, for the caller's energy.
  struct NodeToSegmentAD
  {
    using Helper = dealii::Differentiation::AD::EnergyFunctional<
      dealii::Differentiation::AD::NumberTypes::sacado_dfad_dfad, double>;
    using Number = Helper::ad_type;

    std::array<Number, 2>              slave;
    std::vector<std::array<Number, 2>> nodes;
    Number                             xi;
    Number                             gap;
  };

  /// `energy(contact)` returns the energy as a NodeToSegmentAD::Number
  /// (typed: a Sacado expression must not outlive its operands).
  template <typename Segment, typename Energy>
  void differentiate_node_to_segment(const Segment &segment, const double xi, const bool on_segment,
                                     const std::vector<double> &positions, const Energy &energy,
                                     const bool with_matrix, dealii::Vector<double> &force,
                                     dealii::FullMatrix<double> &stiffness)
  {
    using Number = NodeToSegmentAD::Number;
    NodeToSegmentAD::Helper helper(positions.size());
    helper.register_dof_values(positions);
    const std::vector<Number> &ad = helper.get_sensitive_dof_values();
    NodeToSegmentAD contact;
    contact.slave = {ad[0], ad[1]};
    for (unsigned m = 1; 2 * m + 1 < ad.size(); ++m)
      contact.nodes.push_back({ad[2 * m], ad[2 * m + 1]});
    contact.xi  = on_segment ? closest_parameter(segment, Number(xi), contact.slave, contact.nodes, 2) : Number(xi);
    contact.gap = segment_gap(segment, contact.xi, contact.slave, contact.nodes);
    helper.register_energy_functional(energy(contact));
    force.reinit(positions.size());
    helper.compute_residual(force);
    force *= -1.0;
    stiffness.reinit(positions.size(), positions.size());
    if (with_matrix)
      helper.compute_linearization(stiffness);
  }
} // namespace softcrystal
