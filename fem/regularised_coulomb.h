// Regularised Coulomb friction of one contact node over one load step, as
// a dissipation potential so that the FE crystal's Newton keeps minimising
// one scalar (energy line search, symmetric tangent).
//
// Over a step the node slips by s [mm] along the contact tangent (its
// motion relative to the master point it sits on, since the step's start).
// With the contact pressure p [MPa] frozen at its value from the last outer
// (Uzawa) iteration - Tresca friction per iteration, Coulomb at the fixed
// point p = p(u) - the frictional work per unit contact length is
//
//   D(s) = mu p (sqrt(s^2 + eps^2) - eps),     traction t(s) = -dD/ds = -mu p s / sqrt(s^2 + eps^2),
//
// the smoothed |s|: sliding (|s| >> eps) at |t| = mu p against the slip,
// a viscous-like stick below the slip scale eps [mm] (no tangential spring
// carried between steps).  D(s) is also the work the traction dissipates
// along a monotone slip 0 -> s.
#pragma once

#include <cmath>

namespace softcrystal
{
  struct RegularisedCoulomb
  {
    double coefficient = 0; ///< mu
    double slip_scale  = 1; ///< eps [mm]

    bool active() const { return coefficient > 0; }

    /// D(s) for the AD energy (Number: double or an AD type).
    template <typename Number>
    Number dissipation_potential(const Number &slip, const double pressure) const
    {
      using std::sqrt;
      return coefficient * pressure * (sqrt(slip * slip + slip_scale * slip_scale) - slip_scale);
    }

    /// t(s) = -dD/ds [MPa]: opposes the slip, |t| < mu p.
    double traction(const double slip, const double pressure) const
    {
      return -coefficient * pressure * slip / std::sqrt(slip * slip + slip_scale * slip_scale);
    }

    /// d^2 D / ds^2 [MPa/mm].
    double stiffness(const double slip, const double pressure) const
    {
      const double root = std::sqrt(slip * slip + slip_scale * slip_scale);
      return coefficient * pressure * slip_scale * slip_scale / (root * root * root);
    }
  };
} // namespace softcrystal
