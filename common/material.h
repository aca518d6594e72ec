// A compressible neo-Hookean material as the scene defines it (MPa, t/mm^3):
//
//   W = c1 (Ibar1 - 3) + K/2 (J - 1)^2,   G = 2 c1,
//   E = 9 K G / (3 K + G),   nu = (3 K - 2 G) / (2 (3 K + G))
//
// E and nu are the small-strain values implied by c1 and K; they feed the
// analytic checks (2D contact formula) and the DEM's mass.  A material named
// "rigid" stands for a rigid body (FE only).
#pragma once

#include "common/errors.h"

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

    bool same_law_as(const Material &other) const
    {
      return c1 == other.c1 && bulk_modulus == other.bulk_modulus;
    }

    /// Throws InputError naming `where`/<parameter> if a value is unusable.
    void validate(const std::string &where) const
    {
      // The ranges of real solids, from aerogel to osmium, from soft gels to
      // diamond: outside them a value is a typo or a unit slip, and the
      // masses, stiffnesses and time steps derived from it overflow.
      const auto within = [&](double value, const char *parameter, const double lo, const double hi,
                              const char *unit) {
        if (!(value >= lo && value <= hi))
          throw InputError(where + "/" + parameter, "= " + short_string(value),
                           short_string(lo) + " to " + short_string(hi) + " " + unit +
                               ", must be set");
      };
      within(c1, "c1", 1e-6, 1e6, "MPa");
      within(bulk_modulus, "K", 1e-6, 1e7, "MPa");
      within(density, "density", 1e-13, 1e-7, "t/mm^3");
    }
  };

  /// The estimated force error of taking `hard` rigid against `soft`, 3
  /// E_soft / E_hard (the stiffer body's share of a contact's compliance).
  inline double rigid_partner_error(const Material &soft, const Material &hard)
  {
    return 3 * soft.youngs_modulus() / hard.youngs_modulus();
  }

  /// Whether `hard` is taken rigid against `soft` (the contact table
  /// stage's rule, and the FE crystal's): another law, whose error is
  /// below `limit`.
  inline bool taken_rigid(const Material &soft, const Material &hard, const double limit)
  {
    return !soft.same_law_as(hard) && rigid_partner_error(soft, hard) < limit;
  }
} // namespace softcrystal
