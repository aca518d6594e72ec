// Calibration of the compressible neo-Hookean law to a uniaxial test.
//
// Input CSV: a strain column (`strain`, engineering, a fraction, or
// `strain_percent`) and exactly one stress column (`stress_kPa`,
// `stress_MPa` or `stress_Pa`, engineering = force / reference area).
// Sign convention: `compression negative` (default) reads the values as
// they are; `compression positive` negates both.  A row whose strain and
// stress have opposite signs, two stress columns (mixed units), a fraction
// strain of magnitude >= 1, or fewer than 3 points are refused.
//
// Fit: least squares of the nominal stress (uniaxial_stress_state) over the
// points, by NLopt (BOBYQA in log c1 [and log K]; Nelder-Mead when only c1
// is free), with K = ratio * c1 when a ratio K/c1 is given.
#pragma once

#include "common/material.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace softcrystal
{
  struct UniaxialTest
  {
    std::vector<double> strain;     ///< engineering, compression < 0
    std::vector<double> stress_MPa; ///< nominal, compression < 0
    std::string         origin;
  };

  UniaxialTest parse_uniaxial_test(const std::string &text, const std::string &where,
                                   bool compression_positive);
  UniaxialTest read_uniaxial_test(const std::filesystem::path &file, bool compression_positive);

  struct MaterialFit
  {
    double c1            = 0; ///< MPa
    double bulk_modulus  = 0; ///< MPa
    double rms_error_kPa = 0;
    double max_error_kPa = 0;
    double rms_rel_error = 0; ///< rms error / max |stress|
    int    evaluations   = 0;
    bool   ratio_fixed   = false;
  };

  /// ratio: K/c1 to keep fixed; nullopt fits c1 and K.
  MaterialFit fit_neo_hookean(const UniaxialTest &test, std::optional<double> ratio);

  /// A `subsection <name>` block ready to paste into Materials.
  std::string materials_subsection(const std::string &name, const MaterialFit &fit, double density);
} // namespace softcrystal
