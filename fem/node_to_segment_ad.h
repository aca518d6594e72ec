// The gradient and Hessian of one node-to-segment contact energy by
// automatic differentiation (deal.II's EnergyFunctional helper: Sacado
// DFad<DFad> for the tangent, DFad for the residual alone), shared by the
// pair contact cell and the FE crystal.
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

#include "fem/node_to_segment.h"

#include <deal.II/differentiation/ad.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <type_traits>
#include <vector>

namespace softcrystal
{
  /// The contact's variables in AD numbers of the given kind, for the
  /// caller's energy (a generic callable: it is evaluated with first-order
  /// numbers for the residual alone and second-order ones for the tangent).
  template <dealii::Differentiation::AD::NumberTypes kind>
  struct NodeToSegmentAD
  {
    using Helper = dealii::Differentiation::AD::EnergyFunctional<kind, double>;
    using Number = typename Helper::ad_type;

    std::array<Number, 2>              slave;
    std::vector<std::array<Number, 2>> nodes;
    Number                             xi;
    Number                             gap;
  };

  namespace internal
  {
    template <dealii::Differentiation::AD::NumberTypes kind, typename Segment, typename Energy>
    void differentiate_node_to_segment(const Segment &segment, const double xi,
                                       const bool on_segment, const std::vector<double> &positions,
                                       const Energy &energy, dealii::Vector<double> &force,
                                       dealii::FullMatrix<double> *stiffness)
    {
      using Contact = NodeToSegmentAD<kind>;
      using Number  = typename Contact::Number;
      typename Contact::Helper helper(positions.size());
      helper.register_dof_values(positions);
      const std::vector<Number> &ad = helper.get_sensitive_dof_values();
      Contact                    contact;
      contact.slave = {ad[0], ad[1]};
      for (unsigned m = 1; 2 * m + 1 < ad.size(); ++m)
        contact.nodes.push_back({ad[2 * m], ad[2 * m + 1]});
      contact.xi  = on_segment
                        ? closest_parameter(segment, Number(xi), contact.slave, contact.nodes, 2)
                        : Number(xi);
      contact.gap = segment_gap(segment, contact.xi, contact.slave, contact.nodes);
      helper.register_energy_functional(energy(contact));
      force.reinit(positions.size());
      helper.compute_residual(force);
      force *= -1.0;
      if (stiffness)
        helper.compute_linearization(*stiffness);
    }
  } // namespace internal

  /// `energy(contact)` returns the energy as a `NodeToSegmentAD<kind>::Number`
  /// (typed: a Sacado expression must not outlive its operands).  Without
  /// the matrix (the line search's and the checks' residuals) one level of
  /// forward AD suffices, at about 1/(n + 1) of the nested DFad<DFad>'s
  /// cost for n = positions.size() variables; the stiffness is then zero.
  template <typename Segment, typename Energy>
  void differentiate_node_to_segment(const Segment &segment, const double xi, const bool on_segment,
                                     const std::vector<double> &positions, const Energy &energy,
                                     const bool with_matrix, dealii::Vector<double> &force,
                                     dealii::FullMatrix<double> &stiffness)
  {
    using dealii::Differentiation::AD::NumberTypes;
    stiffness.reinit(positions.size(), positions.size());
    if (with_matrix)
      internal::differentiate_node_to_segment<NumberTypes::sacado_dfad_dfad>(
          segment, xi, on_segment, positions, energy, force, &stiffness);
    else
      internal::differentiate_node_to_segment<NumberTypes::sacado_dfad>(
          segment, xi, on_segment, positions, energy, force, nullptr);
  }
} // namespace softcrystal
