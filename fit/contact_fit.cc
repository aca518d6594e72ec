// The contact-law fit (see contact_fit.h).
#include "fit/contact_fit.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  std::string to_string(const FitWeights weights)
  {
    return weights == FitWeights::relative ? "relative" : "absolute";
  }

  LinearCoefficients best_coefficients(const std::vector<double> &d, const std::vector<double> &f,
                                       const std::vector<double> &w, const double alpha)
  {
    // Normal equations of min |W (A k - f)|^2, A = [d, d^alpha].
    double aa = 0, ab = 0, bb = 0, ay = 0, by = 0, yy = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
      {
        const double a = w[i] * d[i];
        const double b = w[i] * std::pow(d[i], alpha);
        const double y = w[i] * f[i];
        aa += a * a;
        ab += a * b;
        bb += b * b;
        ay += a * y;
        by += b * y;
        yy += y * y;
      }
    const auto residual = [&](double k1, double k2) {
      // |A k - y|^2 expanded; clipped at 0 against round-off.
      return std::max(0.0, yy - 2 * (k1 * ay + k2 * by) + k1 * k1 * aa + 2 * k1 * k2 * ab +
                               k2 * k2 * bb);
    };
    LinearCoefficients best{0, 0, yy};
    const auto         consider = [&](double k1, double k2) {
      const double r = residual(k1, k2);
      if (r < best.residual)
        best = {k1, k2, r};
    };
    const double det = aa * bb - ab * ab;
    if (det > 1e-14 * aa * bb)
      {
        const double k1 = (bb * ay - ab * by) / det;
        const double k2 = (aa * by - ab * ay) / det;
        if (k1 >= 0 && k2 >= 0)
          consider(k1, k2);
      }
    // Boundary solutions of the NNLS problem (one coefficient zero).
    if (aa > 0)
      consider(std::max(0.0, ay / aa), 0);
    if (bb > 0)
      consider(0, std::max(0.0, by / bb));
    return best;
  }

  namespace
  {
    struct FitData
    {
      std::vector<double> d, f, w;
      int                 evaluations = 0;
    };

    double objective(const std::vector<double> &x, std::vector<double> &gradient, void *data)
    {
      (void)gradient; // derivative-free algorithms only
      auto &fit = *static_cast<FitData *>(data);
      ++fit.evaluations;
      return best_coefficients(fit.d, fit.f, fit.w, x[0]).residual;
    }
    /// optimize(), with NLopt's own exceptions turned into the project's:
    /// round-off at the optimum is success, anything else a refused fit.
    void run_nlopt(nlopt::opt &optimiser, std::vector<double> &x, double &best,
                   const std::string &where)
    {
      try
        {
          optimiser.optimize(x, best);
        }
      catch (const nlopt::roundoff_limited &)
        {
          // The search reached the round-off floor: x is as good as it gets.
        }
      catch (const std::exception &e)
        {
          throw InputError(where, std::string("the fit of alpha failed: ") + e.what(),
                           "a curve of finite, positive forces growing with the overlap");
        }
      if (!std::isfinite(x[0]) || !std::isfinite(best))
        throw InputError(where, "the fit of alpha found no finite optimum",
                         "a curve of finite, positive forces growing with the overlap");
    }
  } // namespace

  ContactFit fit_contact_law(const ForceOverlapCurve &curve, const ContactFitOptions &options)
  {
    validate(curve);
    const std::string where = curve.origin;
    if (curve.overlap_mm.empty())
      throw InputError(where, "no points", "at least 4 points");
    const double lo = options.delta_min_mm.value_or(curve.overlap_mm.front());
    const double hi = options.delta_max_mm.value_or(curve.overlap_mm.back());
    if (!(hi > lo))
      throw InputError(where, "fit range [" + short_string(lo) + ", " + short_string(hi) + "] mm",
                       "delta-min < delta-max");
    if (!(options.alpha_min >= 1 && options.alpha_max > options.alpha_min) ||
        !std::isfinite(options.alpha_max))
      throw InputError(where, "alpha bounds", "1 <= alpha_min < alpha_max, finite");
    if (!(options.max_rms_rel_error > 0))
      throw InputError(where, "max rms error " + short_string(options.max_rms_rel_error), "> 0");

    FitData data;
    for (std::size_t i = 0; i < curve.overlap_mm.size(); ++i)
      {
        const double d = curve.overlap_mm[i], f = curve.force_N[i];
        if (d < lo || d > hi || d <= 0)
          continue;
        if (options.weights == FitWeights::relative && !(f > 0))
          continue;
        data.d.push_back(d);
        data.f.push_back(f);
        data.w.push_back(options.weights == FitWeights::relative ? 1.0 / f : 1.0);
      }
    if (data.d.size() < 4)
      throw InputError(where,
                       std::to_string(data.d.size()) + " usable points in the fit range [" +
                           short_string(lo) + ", " + short_string(hi) + "] mm",
                       "at least 4 points with overlap > 0 (and force > 0 for "
                       "relative weights)");
    // Fit in nondimensional variables, d / d_max and f / f_max, so that the
    // fit is the same for a curve in any units (forces of 1e300 or 1e-300
    // N square to inf or 0 otherwise); the law is scaled back below.
    const double overlap_scale = *std::max_element(data.d.begin(), data.d.end());
    const double force_scale   = *std::max_element(data.f.begin(), data.f.end());
    if (!(force_scale > 0) || !std::isfinite(force_scale) || !std::isfinite(overlap_scale))
      throw InputError(where, "largest force in the fit range " + short_string(force_scale) + " N",
                       "a finite, positive (repulsive) force");
    for (std::size_t i = 0; i < data.d.size(); ++i)
      {
        data.d[i] /= overlap_scale;
        data.f[i] /= force_scale;
        data.w[i] = options.weights == FitWeights::relative ? 1.0 / data.f[i] : 1.0;
      }

    std::vector<double> alpha = {0.5 * (options.alpha_min + options.alpha_max)};
    double              best  = 0;
    {
      nlopt::opt global(nlopt::GN_DIRECT_L, 1);
      global.set_lower_bounds(options.alpha_min);
      global.set_upper_bounds(options.alpha_max);
      global.set_min_objective(objective, &data);
      global.set_maxeval(300);
      global.set_xtol_abs(1e-6);
      run_nlopt(global, alpha, best, where);
    }
    // DIRECT may return alpha a rounding beyond its bounds; NLopt then
    // refuses the polish's start (found by fuzz/fuzz_curve.cc).
    alpha[0] = std::clamp(alpha[0], options.alpha_min, options.alpha_max);
    {
      nlopt::opt local(nlopt::LN_NELDERMEAD, 1);
      local.set_lower_bounds(options.alpha_min);
      local.set_upper_bounds(options.alpha_max);
      local.set_min_objective(objective, &data);
      local.set_xtol_rel(1e-13);
      local.set_ftol_abs(0);
      local.set_maxeval(2000);
      local.set_initial_step(std::max(1e-4, 1e-3 * alpha[0]));
      run_nlopt(local, alpha, best, where);
    }
    const LinearCoefficients k = best_coefficients(data.d, data.f, data.w, alpha[0]);
    // alpha is irrelevant when k2 = 0 (a linear curve): report it as 1.
    const double          fitted_alpha = k.k2 > 0 ? alpha[0] : 1.0;
    const PowerLawContact scaled(k.k1, k.k2, fitted_alpha);
    if (!scaled.repels())
      throw InputError(where, "the fit found no repulsive law (k1 = k2 = 0)",
                       "a curve whose force grows with the overlap");
    double sum = 0, largest = 0;
    for (std::size_t i = 0; i < data.d.size(); ++i)
      if (data.f[i] > 0)
        {
          const double e = std::abs(scaled.force(data.d[i]) - data.f[i]) / data.f[i];
          sum += e * e;
          largest = std::max(largest, e);
        }
    ContactFit fit;
    // f = F K1 (d / D) + F K2 (d / D)^alpha in the curve's units.
    fit.law =
        PowerLawContact(k.k1 * force_scale / overlap_scale,
                        k.k2 * force_scale / std::pow(overlap_scale, fitted_alpha), fitted_alpha);
    fit.max_rel_error = largest;
    fit.rms_rel_error = std::sqrt(sum / data.d.size());
    if (!(fit.rms_rel_error <= options.max_rms_rel_error))
      throw InputError(where,
                       "the law fits the curve with rms relative error " +
                           short_string(100 * fit.rms_rel_error) + " %",
                       "at most " + short_string(100 * options.max_rms_rel_error) +
                           " % (a curve of the form k1 d + k2 d^alpha; or a larger bound)");
    fit.delta_min_mm = data.d.front() * overlap_scale;
    fit.delta_max_mm = data.d.back() * overlap_scale;
    fit.points       = data.d.size();
    fit.evaluations  = data.evaluations;
    fit.weights      = options.weights;
    return fit;
  }

  std::string summary_line(const ContactFit &fit)
  {
    std::ostringstream out;
    out.precision(8);
    out << "k1=" << fit.law.k1() << " k2=" << fit.law.k2() << " alpha=" << fit.law.alpha()
        << " rms_rel_error=" << fit.rms_rel_error << " max_rel_error=" << fit.max_rel_error
        << " delta_min_mm=" << fit.delta_min_mm << " delta_max_mm=" << fit.delta_max_mm
        << " points=" << fit.points << " weights=" << to_string(fit.weights)
        << " evaluations=" << fit.evaluations;
    return out.str();
  }
} // namespace softcrystal
