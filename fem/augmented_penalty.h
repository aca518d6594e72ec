// Frictionless normal contact by a penalty with augmented-Lagrangian
// (Uzawa) multipliers, at one contact quadrature point.
//
//   gap g [mm] (negative = penetration), multiplier lambda >= 0 [MPa],
//   penalty epsilon [MPa/mm]:
//     pressure   p(g)   = max(0, lambda - epsilon g)              [MPa]
//     potential  psi(g) = p(g)^2 / (2 epsilon)  (so dpsi/dg = -p)  [mJ/mm^2]
//     stiffness  -dp/dg = epsilon where p > 0, else 0
//   Uzawa update after each converged solve: lambda <- p(g).
//
// The converged multipliers are the exact contact pressures of the
// discrete problem; the penalty only sets how fast the updates converge,
// which is why the user never chooses it (contact_cell.cc scales it with
// the material stiffness and the element size).
#pragma once

#include <algorithm>

namespace softcrystal
{
  struct AugmentedPenalty
  {
    double epsilon = 0; ///< penalty [MPa/mm]

    double pressure(const double gap, const double multiplier) const
    {
      return std::max(0.0, multiplier - epsilon * gap);
    }
    double stiffness(const double gap, const double multiplier) const
    {
      return pressure(gap, multiplier) > 0 ? epsilon : 0.0;
    }
    double potential(const double gap, const double multiplier) const
    {
      const double p = pressure(gap, multiplier);
      return p * p / (2 * epsilon);
    }
  };
} // namespace softcrystal
