// The normal contact law of the DEM, fitted to FE force-overlap curves:
//
//   energy    phi(d) = k1 d^2 / 2 + k2 d^(alpha+1) / (alpha+1)     [N mm]
//   force     f(d)   = dphi/dd = k1 d + k2 d^alpha                  [N]
//   stiffness kn(d)  = df/dd   = k1 + alpha k2 d^(alpha-1)          [N/mm]
//
// for overlap d >= 0 in mm (all three are exactly zero for d <= 0).  k1 in
// N/mm, k2 in N/mm^alpha, alpha >= 1.  Energy is the primitive: force and
// stiffness are its derivatives, written out here once, and the DEM, the
// minimiser, the fit and the analyses all call this one type.
//
// The contact-law concept.  A law is a small value type with only its
// parameters and these members (HOOMD-blue's evaluator idea: the loop, the
// virial and the book-keeping are written once, in dem/, for every law):
//   energy(d), force(d), stiffness(d)      phi, f = phi', kn = f'  (0 for d <= 0)
//   response(d), force_and_stiffness(d)    the same, sharing one evaluation
//   onset_stiffness()                      lim kn(d), d -> 0+ (the time step)
//   parameter_names(), parameters(),       its table-row fields, and the law
//   from_parameters(values)                  built back from them (validated)
//   describe()                             one line for provenance and reports
// is_contact_law<Law> checks the members at compile time; the generic test
// driver (tests/unit/test_contact_laws.cc) checks their physics for every
// law and every case in tests/data/laws/.
#pragma once

#include "common/errors.h"

#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

namespace softcrystal
{
  /// Force and tangent stiffness together (one power term for both).
  struct ForceAndStiffness
  {
    double force     = 0; ///< N
    double stiffness = 0; ///< N/mm
  };

  /// Energy, force and stiffness together (one power term for all three).
  struct ContactResponse
  {
    double energy    = 0; ///< N mm
    double force     = 0; ///< N
    double stiffness = 0; ///< N/mm
  };

  class PowerLawContact
  {
  public:
    PowerLawContact(const double k1, const double k2, const double alpha)
      : k1_(k1)
      , k2_(k2)
      , alpha_(alpha)
    {
      require(k1, "k1", k1 >= 0, ">= 0 and finite");
      require(k2, "k2", k2 >= 0, ">= 0 and finite");
      require(alpha, "alpha", alpha >= 1, ">= 1 and finite");
    }

    double k1() const { return k1_; }
    double k2() const { return k2_; }
    double alpha() const { return alpha_; }

    /// Whether the law pushes at all: k1 > 0 or k2 > 0.  A law of k1 = k2 = 0
    /// is a valid number triple but no contact; the table refuses it.
    bool repels() const { return k1_ > 0 || k2_ > 0; }

    /// The table row's columns of this law, in order.
    static std::array<const char *, 3> parameter_names() { return {"k1", "k2", "alpha"}; }
    std::array<double, 3>              parameters() const { return {k1_, k2_, alpha_}; }
    static PowerLawContact             from_parameters(const std::array<double, 3> &values)
    {
      return PowerLawContact(values[0], values[1], values[2]);
    }

    /// "f = k1 d + k2 d^alpha, k1 = 1.3458 N/mm, k2 = 0.1264 N/mm^alpha, alpha = 2.9792"
    std::string describe() const
    {
      return "f = k1 d + k2 d^alpha, k1 = " + short_string(k1_) +
             " N/mm, k2 = " + short_string(k2_) + " N/mm^alpha, alpha = " + short_string(alpha_);
    }

    /// phi(d) [N mm]: the elastic energy stored in the contact.
    double energy(const double overlap) const
    {
      if (!(overlap > 0))
        return 0;
      return 0.5 * k1_ * overlap * overlap + power_term(overlap) * overlap * overlap / (alpha_ + 1);
    }

    /// f(d) = dphi/dd [N], repulsive for d > 0.
    double force(const double overlap) const
    {
      if (!(overlap > 0))
        return 0;
      return k1_ * overlap + power_term(overlap) * overlap;
    }

    /// kn(d) = df/dd [N/mm]: sets the time step and the tangential spring.
    double stiffness(const double overlap) const
    {
      if (!(overlap > 0))
        return 0;
      return k1_ + alpha_ * power_term(overlap);
    }

    /// The stiffness a contact opens with, lim kn(d) as d -> 0+: k1, or
    /// k1 + k2 for alpha = 1 (no power term to evaluate).
    double onset_stiffness() const { return alpha_ > 1 ? k1_ : k1_ + k2_; }

    /// force() and stiffness() with one power term, for the DEM's inner loop.
    ForceAndStiffness force_and_stiffness(const double overlap) const
    {
      if (!(overlap > 0))
        return {};
      const double power = power_term(overlap);
      return {k1_ * overlap + power * overlap, k1_ + alpha_ * power};
    }

    /// energy(), force() and stiffness() with one power term.
    ContactResponse response(const double overlap) const
    {
      if (!(overlap > 0))
        return {};
      const double power = power_term(overlap);
      const double d2    = overlap * overlap;
      return {0.5 * k1_ * d2 + power * d2 / (alpha_ + 1), k1_ * overlap + power * overlap,
              k1_ + alpha_ * power};
    }

  private:
    /// k2 d^(alpha - 1), the one transcendental of the law.  exp2(log2)
    /// is some 25 % faster than pow() here and within 4e-15 of it; every
    /// method uses it, so force stays the exact derivative of energy.
    double power_term(const double overlap) const
    {
      return k2_ * std::exp2((alpha_ - 1) * std::log2(overlap));
    }

    static void require(const double value, const std::string &name, const bool ok,
                        const std::string &allowed)
    {
      if (!ok || !std::isfinite(value))
        throw InputError("contact law", name + " = " + short_string(value), allowed);
    }

    double k1_;
    double k2_;
    double alpha_;
  };

  /// Whether Law has the members of the contact-law concept (see the top).
  template <class Law, class = void>
  struct is_contact_law : std::false_type
  {
  };

  template <class Law>
  struct is_contact_law<
      Law, std::void_t<decltype(std::declval<const Law &>().energy(1.0)),
                       decltype(std::declval<const Law &>().force(1.0)),
                       decltype(std::declval<const Law &>().stiffness(1.0)),
                       decltype(std::declval<const Law &>().response(1.0).energy),
                       decltype(std::declval<const Law &>().force_and_stiffness(1.0).stiffness),
                       decltype(std::declval<const Law &>().onset_stiffness()),
                       decltype(Law::parameter_names()),
                       decltype(Law::from_parameters(std::declval<const Law &>().parameters())),
                       decltype(std::declval<const Law &>().describe())>> : std::true_type
  {
  };

  static_assert(is_contact_law<PowerLawContact>::value, "PowerLawContact is a contact law");
} // namespace softcrystal
