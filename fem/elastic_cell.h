// The elastic part of a cell's residual and tangent (step-44 style), shared
// by the FE problems:
//
//   cell_rhs_i    -= integral P(F) : grad phi_i dA
//   cell_matrix_ij += integral grad phi_i : A(F) : grad phi_j dA,   F = I + grad u
//
// P and A = dP/dF from the neo-Hookean value type (plane stress: lambda3 per
// quadrature point, updated in place).  Returns the cell's integral of W
// [mJ/mm per unit thickness]; throws NumericalError for an inverted element.
#pragma once

#include "common/material.h"
#include "fem/neo_hookean.h"

#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <vector>

namespace softcrystal
{
  /// E' = E (plane stress) or E / (1 - nu^2) (plane strain) [MPa].
  inline double plane_modulus(const Material &m, const Plane plane)
  {
    const double nu = m.poisson_ratio();
    return m.youngs_modulus() / (plane == Plane::strain ? 1 - nu * nu : 1.0);
  }

  /// `values` reinit'ed on the cell; `lambda3` points at its quadrature
  /// points' stored stretches.  Adds into cell_matrix (if with_matrix) and
  /// cell_rhs.
  inline double assemble_elastic_cell(const dealii::FEValues<2> &values, const NeoHookean &material,
                                      const dealii::Vector<double> &u, double *lambda3,
                                      const bool                  with_matrix,
                                      dealii::FullMatrix<double> &cell_matrix,
                                      dealii::Vector<double>     &cell_rhs)
  {
    using namespace dealii;
    const FEValuesExtractors::Vector displacement(0);
    const unsigned                   n_dofs = values.get_fe().n_dofs_per_cell();
    const unsigned                   n_q    = values.n_quadrature_points;
    std::vector<Tensor<2, 2>>        gradients(n_q), shape_gradients(n_dofs),
        tangent_times_gradient(n_dofs);
    values[displacement].get_function_gradients(u, gradients);
    double energy = 0;
    for (unsigned q = 0; q < n_q; ++q)
      {
        const Tensor<2, 2>     F = unit_symmetric_tensor<2>() + gradients[q];
        const MaterialResponse r = material.response(F, lambda3[q]);
        lambda3[q]               = r.lambda3;
        const double dx          = values.JxW(q);
        energy += r.energy * dx;
        for (unsigned i = 0; i < n_dofs; ++i)
          {
            shape_gradients[i] = values[displacement].gradient(i, q);
            cell_rhs(i) -= scalar_product(r.piola, shape_gradients[i]) * dx;
          }
        if (!with_matrix)
          continue;
        for (unsigned j = 0; j < n_dofs; ++j)
          tangent_times_gradient[j] = double_contract<2, 0, 3, 1>(r.tangent, shape_gradients[j]);
        for (unsigned i = 0; i < n_dofs; ++i)
          for (unsigned j = 0; j < n_dofs; ++j)
            cell_matrix(i, j) += scalar_product(shape_gradients[i], tangent_times_gradient[j]) * dx;
      }
    return energy;
  }
} // namespace softcrystal
