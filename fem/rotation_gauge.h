// The rotation gauge of a disk in the FE crystal: its only zero-stiffness
// mode in frictionless contact is its rotation, measured over four rim
// nodes X_k (at 0, 90, 180, 270 degrees from its centre X_c) as
//
//   theta = sum_k (X_k - X_c) x u_k / (4 R^2),
//
// a linear functional of u (not a rigid rotation: its linearisation
// stretches the disk by theta^2 R / 2, which is what makes a free Newton
// step huge).  The stabilisation k/2 (theta - theta_n)^2, k = factor x E' R^2
// [N mm / rad^2 per mm of thickness], about the step's start u_n, holds it.
#pragma once

#include "fem/body_boundary.h"
#include "fem/fe_bodies.h"

#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <vector>

namespace softcrystal
{
  struct RotationGauge
  {
    std::array<dealii::types::global_dof_index, 8> dofs{};        ///< x, y of the four rim nodes
    std::array<double, 8>                          derivative{};  ///< dtheta/du
    double                                         stiffness = 0; ///< k
    bool                                           owned = false; ///< its first node is this rank's

    /// theta - theta_n.
    double rotation(const dealii::Vector<double> &u, const dealii::Vector<double> &start) const;
  };

  /// The gauge of a disk centred at `centre` of radius R: the boundary
  /// nodes nearest its four rim points.
  RotationGauge make_rotation_gauge(const BodyBoundary                  &boundary,
                                    const std::vector<dealii::Point<2>> &support_point,
                                    const dealii::Point<2> &centre, double radius,
                                    double stiffness);

  /// Adds k/2 (theta - theta_n)^2 of every owned gauge to `energy` and its
  /// residual (and tangent) to the system.
  void assemble_rotation_gauges(const std::vector<RotationGauge> &gauges,
                                const dealii::Vector<double>     &u,
                                const dealii::Vector<double> &start, bool with_matrix,
                                FeBodies &system, double &energy);

  /// The couplings of each owned gauge's dofs among themselves.
  void add_rotation_gauge_couplings(const std::vector<RotationGauge> &gauges,
                                    dealii::DynamicSparsityPattern   &pattern);
} // namespace softcrystal
