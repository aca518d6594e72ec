// Neo-Hookean calibration: the exact uniaxial state, recovery of c1 from a
// synthetic rubber test, refusal of bad test files.
#include "fit/material_fit.h"
#include "fit/uniaxial_neo_hookean.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace softcrystal;

namespace
{
  const double c1_rubber = 0.0609, K_rubber = 6.05; // MPa

  std::string synthetic_test(const double c1, const double K, const bool percent)
  {
    std::ostringstream out;
    out.precision(17);
    out << (percent ? "strain_percent" : "strain") << ",stress_kPa\n";
    for (int i = 1; i <= 25; ++i)
      {
        const double e = -0.01 * i;
        out << (percent ? 100 * e : e) << ','
            << 1e3 * uniaxial_stress_state(c1, K, 1 + e).nominal_stress << '\n';
      }
    return out.str();
  }
} // namespace

TEST(UniaxialNeoHookean, LateralStressIsZeroAndSmallStrainSlopeIsE)
{
  const Material rubber{"rubber", c1_rubber, K_rubber, 1.05e-9};
  const auto     s = uniaxial_stress_state(c1_rubber, K_rubber, 1 - 1e-6);
  EXPECT_NEAR(s.nominal_stress / -1e-6, rubber.youngs_modulus(), 1e-4 * rubber.youngs_modulus());
  EXPECT_NEAR((s.lateral_stretch - 1) / 1e-6, rubber.poisson_ratio(), 1e-4);
  // Stress-free reference state.
  EXPECT_NEAR(uniaxial_stress_state(c1_rubber, K_rubber, 1).nominal_stress, 0, 1e-15);
}

TEST(UniaxialNeoHookean, NearlyIncompressibleLimit)
{
  // K/c1 -> infinity: P = 2 c1 (lambda - lambda^-2).
  for (const double lambda : {0.75, 0.9, 1.2})
    {
      const double incompressible = 2 * c1_rubber * (lambda - 1 / (lambda * lambda));
      const auto   s              = uniaxial_stress_state(c1_rubber, 1e6 * c1_rubber, lambda);
      EXPECT_NEAR(s.nominal_stress, incompressible, 1e-5 * std::abs(incompressible));
      EXPECT_NEAR(s.lateral_stretch, 1 / std::sqrt(lambda), 1e-6);
    }
}

TEST(MaterialFit, RecoversRubberC1WithFixedRatio)
{
  const auto test = parse_uniaxial_test(synthetic_test(c1_rubber, K_rubber, false), "t", false);
  const auto fit  = fit_neo_hookean(test, K_rubber / c1_rubber);
  EXPECT_NEAR(fit.c1, c1_rubber, 5e-3 * c1_rubber);
  EXPECT_TRUE(fit.ratio_fixed);
  EXPECT_LT(fit.rms_rel_error, 1e-6);
}

TEST(MaterialFit, RecoversRubberC1WithFreeK)
{
  const auto test = parse_uniaxial_test(synthetic_test(c1_rubber, K_rubber, true), "t", false);
  const auto fit  = fit_neo_hookean(test, std::nullopt);
  EXPECT_NEAR(fit.c1, c1_rubber, 5e-3 * c1_rubber);
  EXPECT_LT(fit.rms_rel_error, 1e-4);
}

TEST(MaterialFit, CompressionPositiveConvention)
{
  std::string        text = synthetic_test(c1_rubber, K_rubber, false);
  std::string        flipped;
  std::istringstream in(text);
  std::string        line;
  std::getline(in, line);
  flipped = line + "\n";
  while (std::getline(in, line))
    {
      const auto comma = line.find(',');
      flipped += line.substr(1, comma - 1) + "," + line.substr(comma + 2) + "\n";
    }
  const auto fit = fit_neo_hookean(parse_uniaxial_test(flipped, "t", true), 99.3);
  EXPECT_NEAR(fit.c1, c1_rubber, 5e-3 * c1_rubber);
}

TEST(MaterialFit, RefusesBadFiles)
{
  const auto refused = [](const std::string &csv) {
    try
      {
        parse_uniaxial_test(csv, "t.csv", false);
      }
    catch (const InputError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  EXPECT_EQ(refused("strain,stress_kPa\n-0.1,-10\n-0.2,-22\n-0.3,-35\n"), "accepted");
  EXPECT_NE(refused("strain,stress_kPa\n-0.1,-10\n-0.2,-22\n").find("at least 3"),
            std::string::npos);
  EXPECT_NE(refused("strain,stress_kPa,stress_MPa\n-0.1,-10,-0.01\n").find("mixed units"),
            std::string::npos);
  EXPECT_NE(refused("strain,stress_kPa\n-0.1,-10\n-20,-22\n-0.3,-35\n").find("not a fraction"),
            std::string::npos);
  EXPECT_NE(refused("strain,stress_kPa\n-0.1,10\n-0.2,-22\n-0.3,-35\n").find("opposite signs"),
            std::string::npos);
  EXPECT_NE(refused("e,s\n-0.1,10\n").find("lacks"), std::string::npos);
}
