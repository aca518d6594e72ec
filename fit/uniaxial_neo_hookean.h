// Homogeneous uniaxial stress of the compressible neo-Hookean solid
//   W = c1 (Ibar1 - 3) + K/2 (J - 1)^2,
//   sigma = (2 c1 / J) dev(Bbar) + K (J - 1) I,  Bbar = J^(-2/3) F F^T,
// with F = diag(lambda, mu, mu): the lateral stretch mu solves
//   sigma22 = (2 c1 / 3) J^(-5/3) (mu^2 - lambda^2) + K (J - 1) = 0,  J = lambda mu^2,
// exactly (safeguarded Newton on a bracket), and the axial stresses follow:
//   sigma11 = 2 c1 J^(-5/3) (lambda^2 - mu^2)   (Cauchy)
//   P11     = sigma11 mu^2                       (nominal, per reference area)
// Units: those of c1 and K (MPa here).  Used by `softcrystal calibrate` and
// as the exact reference of the FE material tests.
#pragma once

#include "common/errors.h"

#include <cmath>

namespace softcrystal
{
  struct UniaxialState
  {
    double lateral_stretch = 1; ///< mu
    double cauchy_stress   = 0; ///< sigma11
    double nominal_stress  = 0; ///< P11
  };

  inline UniaxialState uniaxial_stress_state(const double c1, const double K, const double stretch)
  {
    if (!(stretch > 0) || !std::isfinite(stretch))
      throw InputError("uniaxial test", "stretch = " + short_string(stretch), "> 0");
    const double lambda         = stretch;
    const auto   lateral_stress = [&](double mu) {
      const double J = lambda * mu * mu;
      return (2 * c1 / 3) * std::pow(J, -5.0 / 3.0) * (mu * mu - lambda * lambda) + K * (J - 1);
    };
    // sigma22 -> -inf as mu -> 0 and -> +inf as mu -> inf: bracket the root.
    double lo = 1.0 / std::sqrt(lambda), hi = lo;
    while (lateral_stress(lo) > 0)
      lo *= 0.5;
    while (lateral_stress(hi) < 0)
      hi *= 2;
    double mu = 0.5 * (lo + hi);
    for (int iteration = 0; iteration < 200; ++iteration)
      {
        const double g = lateral_stress(mu);
        if (g > 0)
          hi = mu;
        else
          lo = mu;
        const double h     = 1e-7 * mu;
        const double slope = (lateral_stress(mu + h) - lateral_stress(mu - h)) / (2 * h);
        double       next  = mu - g / slope;
        if (!(next > lo && next < hi))
          next = 0.5 * (lo + hi);
        if (std::abs(next - mu) <= 1e-15 * mu || hi - lo <= 1e-15 * mu)
          {
            mu = next;
            break;
          }
        mu = next;
      }
    const double J     = lambda * mu * mu;
    const double sigma = 2 * c1 * std::pow(J, -5.0 / 3.0) * (lambda * lambda - mu * mu);
    return {mu, sigma, sigma * mu * mu};
  }
} // namespace softcrystal
