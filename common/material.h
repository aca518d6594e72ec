// A compressible neo-Hookean material as the scene defines it (MPa, t/mm^3):
//
//   W = c1 (Ibar1 - 3) + K/2 (J - 1)^2,   G = 2 c1,
//   E = 9 K G / (3 K + G),   nu = (3 K - 2 G) / (2 (3 K + G))
//
// E and nu are the small-strain values implied by c1 and K; they feed the
// analytic checks (2D contact formula) and the DEM's mass.  A material named
// "rigid" stands for a rigid body (FE only).
#pragma once

#include "errors.h"

#include <cmath>
#include <string>

namespace softcrystal
{
  struct Material
  {
    std::string name;
    double      c1           = 0; ///< MPa
    double      bulk_modulus = 0; ///< K, MPa
    double      density      = 0; ///< t/mm^3 (1050 kg/m^3 = 1.05e-9)

    double shear_modulus() const { return 2 * c1; }
    double youngs_modulus() const
    {
      const double G = shear_modulus();
      return 9 * bulk_modulus * G / (3 * bulk_modulus + G);
    }
    double poisson_ratio() const
    {
      const double G = shear_modulus();
      return (3 * bulk_modulus - 2 * G) / (2 * (3 * bulk_modulus + G));
    }

    /// Throws InputError naming `where`/<parameter> if a value is unusable.
    void validate(const std::string &where) const
    {
      const auto positive = [&](double value, const char *parameter,
                                const char *unit) {
        if (!(value > 0) || !std::isfinite(value))
          throw InputError(where + "/" + parameter,
                           "= " + short_string(value),
                           std::string("> 0 ") + unit + ", must be set");
      };
      positive(c1, "c1", "MPa");
      positive(bulk_modulus, "K", "MPa");
      positive(density, "density", "t/mm^3");
    }
  };
} // namespace softcrystal
