// Least-squares fit of the contact law f = k1 d + k2 d^alpha to a curve.
//
// For a fixed alpha the law is linear in (k1, k2): the best k >= 0 is a 2x2
// non-negative least-squares problem solved in closed form (the normal
// equations, else the best one-term solution).  NLopt then searches alpha
// alone on [alpha_min, alpha_max]: a global pass (DIRECT-L) and a local
// polish (Nelder-Mead).  The residual is weighted by 1/f (relative error,
// the default: small-overlap forces matter for the DEM) or not (absolute).
// Points with zero force carry no relative error and are left out then.
//
// Reported quality: RMS and max relative error over the fitted range.  The
// fit runs in nondimensional variables (d / d_max, f / f_max), so it is the
// same in any units; a fit with no repulsion, or worse than the stated rms
// bound, is refused with InputError instead of returned.
#pragma once

#include "fit/contact_law.h"
#include "fit/contact_table.h"
#include "fit/curve.h"

#include <optional>
#include <string>

namespace softcrystal
{
  enum class FitWeights
  {
    relative,
    absolute
  };

  std::string to_string(FitWeights weights);

  struct ContactFitOptions
  {
    std::optional<double> delta_min_mm; ///< default: the curve's first point
    std::optional<double> delta_max_mm; ///< default: its last point
    FitWeights            weights   = FitWeights::relative;
    double                alpha_min = 1.0;
    double                alpha_max = 8.0;
    /// A fit worse than this (rms relative error) is refused, not returned:
    /// FE contact curves fit within 0.6-1.7 % (results/default).
    double max_rms_rel_error = 0.05;
  };

  struct ContactFit
  {
    PowerLawContact law{1, 0, 1}; ///< set by fit_contact_law
    double          rms_rel_error = 0;
    double          max_rel_error = 0;
    double          delta_min_mm  = 0; ///< the range actually fitted
    double          delta_max_mm  = 0;
    std::size_t     points        = 0;
    int             evaluations   = 0; ///< objective evaluations (NLopt)
    FitWeights      weights       = FitWeights::relative;
  };

  /// Throws InputError for fewer than 4 points in range or bad data.
  ContactFit fit_contact_law(const ForceOverlapCurve &curve, const ContactFitOptions &options = {});

  /// k1 >= 0, k2 >= 0 minimising sum w_i^2 (k1 d_i + k2 d_i^alpha - f_i)^2.
  struct LinearCoefficients
  {
    double k1 = 0, k2 = 0, residual = 0;
  };
  LinearCoefficients best_coefficients(const std::vector<double> &d, const std::vector<double> &f,
                                       const std::vector<double> &w, double alpha);

  /// The one-line summary `k1=... k2=... alpha=... rms_rel_error=...`.
  std::string summary_line(const ContactFit &fit);
} // namespace softcrystal
