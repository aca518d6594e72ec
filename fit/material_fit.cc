// Calibration of the neo-Hookean law to a uniaxial test (see material_fit.h).
#include "fit/material_fit.h"

#include "common/files.h"
#include "fit/uniaxial_neo_hookean.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  UniaxialTest parse_uniaxial_test(const std::string &text, const std::string &where,
                                   const bool compression_positive)
  {
    const std::string needed =
        "strain (or strain_percent) and stress_kPa (or stress_MPa, stress_Pa)";
    if (trim(text).empty())
      throw InputError(where, "no header line", needed);
    const CsvRows                                     csv           = parse_csv(text, where);
    long                                              strain_column = -1, stress_column = -1;
    double                                            strain_scale = 1, stress_scale = 1;
    int                                               strain_columns = 0, stress_columns = 0;
    const std::vector<std::pair<std::string, double>> strains  = {{"strain", 1},
                                                                  {"strain_percent", 0.01}};
    const std::vector<std::pair<std::string, double>> stresses = {
        {"stress_kPa", 1e-3}, {"stress_MPa", 1}, {"stress_Pa", 1e-6}};
    for (const auto &[name, scale] : strains)
      if (csv.column(name) >= 0)
        {
          strain_column = csv.column(name);
          strain_scale  = scale;
          ++strain_columns;
        }
    for (const auto &[name, scale] : stresses)
      if (csv.column(name) >= 0)
        {
          stress_column = csv.column(name);
          stress_scale  = scale;
          ++stress_columns;
        }
    if (stress_columns > 1 || strain_columns > 1)
      throw InputError(csv.header_where, "mixed units in header '" + csv.header_line + "'",
                       "one strain column and one of stress_kPa, stress_MPa, stress_Pa");
    if (strain_column < 0 || stress_column < 0)
      throw InputError(csv.header_where,
                       "header '" + csv.header_line + "' lacks a strain or stress column", needed);
    UniaxialTest test;
    test.origin       = where;
    const double sign = compression_positive ? -1 : 1;
    for (const auto &row : csv.rows)
      {
        const std::string &here = row.where;
        const double       e =
            sign * strain_scale * parse_double(row.fields[strain_column], here, "strain");
        const double s =
            sign * stress_scale * parse_double(row.fields[stress_column], here, "stress");
        if (!std::isfinite(e) || !std::isfinite(s))
          throw InputError(here, "non-finite value", "finite numbers");
        if (std::abs(e) >= 1)
          throw InputError(here, "strain = " + short_string(e) + " is not a fraction",
                           "|strain| < 1; use a strain_percent column for percent");
        if (e * s < 0)
          throw InputError(here, "strain and stress have opposite signs (mixed sign convention)",
                           "the same sign; see --compression");
        test.strain.push_back(e);
        test.stress_MPa.push_back(s);
      }
    if (test.strain.size() < 3)
      throw InputError(where, std::to_string(test.strain.size()) + " points", "at least 3 points");
    return test;
  }

  UniaxialTest read_uniaxial_test(const std::filesystem::path &file,
                                  const bool                   compression_positive)
  {
    return parse_uniaxial_test(read_file(file), file.string(), compression_positive);
  }

  namespace
  {
    struct CalibrationData
    {
      const UniaxialTest   *test;
      std::optional<double> ratio;
      double                scale; ///< max |stress|, makes the objective O(1)
      int                   evaluations = 0;
    };

    std::pair<double, double> moduli(const std::vector<double> &x, const CalibrationData &data)
    {
      const double c1 = std::exp(x[0]);
      const double K  = data.ratio ? *data.ratio * c1 : std::exp(x[1]);
      return {c1, K};
    }

    double misfit(const std::vector<double> &x, std::vector<double> &, void *raw)
    {
      auto &data = *static_cast<CalibrationData *>(raw);
      ++data.evaluations;
      const auto [c1, K] = moduli(x, data);
      double sum         = 0;
      for (std::size_t i = 0; i < data.test->strain.size(); ++i)
        {
          const double model =
              uniaxial_stress_state(c1, K, 1 + data.test->strain[i]).nominal_stress;
          const double r = (model - data.test->stress_MPa[i]) / data.scale;
          sum += r * r;
        }
      return sum;
    }
  } // namespace

  MaterialFit fit_neo_hookean(const UniaxialTest &test, const std::optional<double> ratio)
  {
    if (ratio && !(*ratio > 0))
      throw InputError("calibrate", "--ratio = " + short_string(*ratio), "> 0");
    CalibrationData data{&test, ratio, 0};
    for (const double s : test.stress_MPa)
      data.scale = std::max(data.scale, std::abs(s));
    if (!(data.scale > 0))
      throw InputError(test.origin, "all stresses are zero", "a loaded test");

    // Start from the small-strain slope: E ~ secant at the smallest strain,
    // c1 ~ E / 6 (incompressible), K/c1 ~ 100 (the brief's rubber).
    std::size_t first = 0;
    for (std::size_t i = 0; i < test.strain.size(); ++i)
      if (test.strain[i] != 0 &&
          (test.strain[first] == 0 || std::abs(test.strain[i]) < std::abs(test.strain[first])))
        first = i;
    const double        E0 = std::abs(test.stress_MPa[first] / test.strain[first]);
    std::vector<double> x  = {std::log(std::max(E0 / 6, 1e-12))};
    if (!ratio)
      x.push_back(x[0] + std::log(100.0));

    double best = 0;
    if (ratio)
      {
        nlopt::opt opt(nlopt::LN_NELDERMEAD, 1);
        opt.set_min_objective(misfit, &data);
        opt.set_xtol_rel(1e-14);
        opt.set_maxeval(4000);
        opt.set_initial_step(0.1);
        try
          {
            opt.optimize(x, best);
          }
        catch (const nlopt::roundoff_limited &)
          {
          }
      }
    else
      {
        nlopt::opt opt(nlopt::LN_BOBYQA, 2);
        opt.set_lower_bounds({x[0] - 10, x[0] - 5});
        opt.set_upper_bounds({x[0] + 10, x[0] + 20});
        opt.set_min_objective(misfit, &data);
        opt.set_xtol_rel(1e-14);
        opt.set_maxeval(20000);
        try
          {
            opt.optimize(x, best);
          }
        catch (const nlopt::roundoff_limited &)
          {
          }
      }
    const auto [c1, K] = moduli(x, data);
    MaterialFit fit;
    fit.c1           = c1;
    fit.bulk_modulus = K;
    fit.ratio_fixed  = ratio.has_value();
    fit.evaluations  = data.evaluations;
    double sum       = 0;
    for (std::size_t i = 0; i < test.strain.size(); ++i)
      {
        const double e = std::abs(uniaxial_stress_state(c1, K, 1 + test.strain[i]).nominal_stress -
                                  test.stress_MPa[i]);
        sum += e * e;
        fit.max_error_kPa = std::max(fit.max_error_kPa, 1e3 * e);
      }
    fit.rms_error_kPa = 1e3 * std::sqrt(sum / test.strain.size());
    fit.rms_rel_error = fit.rms_error_kPa / (1e3 * data.scale);
    return fit;
  }

  std::string materials_subsection(const std::string &name, const MaterialFit &fit,
                                   const double density)
  {
    std::ostringstream out;
    out.precision(8);
    out << "  subsection " << name << "   # calibrated: rms error " << fit.rms_error_kPa << " kPa\n"
        << "    set c1      = " << fit.c1 << "   # MPa\n"
        << "    set K       = " << fit.bulk_modulus << "   # MPa\n"
        << "    set density = " << density << "   # t/mm^3\n"
        << "  end\n";
    return out.str();
  }
} // namespace softcrystal
