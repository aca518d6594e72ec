// Frictionless normal contact by a penalty with augmented-Lagrangian
// (Uzawa) multipliers, at one contact quadrature point.
//
//   gap g [mm] (negative = penetration), multiplier lambda >= 0 [MPa],
//   penalty epsilon [MPa/mm], trial pressure x = lambda - epsilon g:
//     pressure   p(g)   = max(0, x)                                [MPa]
//     potential  psi(g) = Phi(x) / epsilon, Phi' = p (dpsi/dg = -p) [mJ/mm^2]
//     stiffness  -dp/dg = epsilon p'(x)
//   Uzawa update after each converged solve: lambda <- p(g).
//
// With a smoothing pressure x0 > 0 the kink at x = 0 is rounded:
// p = x^2 / (2 x0) for 0 < x < x0, x - x0 / 2 above, so the pressure is
// C1 and the potential C2; Newton then sees no jump in the tangent when a
// node enters or leaves contact (many bodies: some node always does).
// The converged state penetrates by x0 / (2 epsilon) where pressed.
//
// Bilateral (a node of a frozen active set, contact_set.h): p = x of
// either sign, stiffness epsilon, potential x^2 / (2 epsilon), no
// smoothing: inside one Newton solve the node is held to the surface,
// glued if it pulls, so the potential is smooth while the set is fixed;
// the set is corrected between solves.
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
    double epsilon   = 0; ///< penalty [MPa/mm]
    double smoothing = 0; ///< x0 [MPa]; 0: the exact max(0, x)
    bool   bilateral = false;

    /// The same penalty, bilateral (a node of a frozen active set).
    AugmentedPenalty held_to_surface() const { return {epsilon, 0.0, true}; }

    double trial(const double gap, const double multiplier) const
    {
      return multiplier - epsilon * gap;
    }

    double pressure(const double gap, const double multiplier) const
    {
      const double x = trial(gap, multiplier);
      if (bilateral)
        return x;
      if (x <= 0)
        return 0;
      return x < smoothing ? x * x / (2 * smoothing) : x - smoothing / 2;
    }
    double stiffness(const double gap, const double multiplier) const
    {
      const double x = trial(gap, multiplier);
      if (bilateral)
        return epsilon;
      if (x <= 0)
        return 0;
      return x < smoothing ? epsilon * x / smoothing : epsilon;
    }
    double potential(const double gap, const double multiplier) const
    {
      return potential_of_trial(trial(gap, multiplier), trial(gap, multiplier));
    }
    /// Phi(x) / epsilon for any number type (AD), the branch taken from
    /// the value `x_value` of x.
    template <typename Number>
    Number potential_of_trial(const Number &x, const double x_value) const
    {
      if (bilateral)
        return x * x / (2 * epsilon);
      if (x_value <= 0)
        return Number(0.0);
      if (x_value < smoothing)
        return x * x * x / (6 * smoothing * epsilon);
      return (x * x / 2 - smoothing * x / 2 + smoothing * smoothing / 6) / epsilon;
    }
    /// w Phi(x) / epsilon, the energy of a node of weight w [mm] (any
    /// number type); unsmoothed, w x^2 / (2 epsilon).
    template <typename Number>
    Number weighted_potential_of_trial(const double w, const Number &x, const double x_value) const
    {
      if (smoothing == 0 && !bilateral)
        return x_value <= 0 ? Number(0.0) : w * x * x / (2 * epsilon);
      return w * potential_of_trial(x, x_value);
    }
  };
} // namespace softcrystal
