// Contact-law fit: recovers the published parameters from exact and noisy
// synthetic curves, reproduces the data within its reported error, refuses
// degenerate input, handles a linear curve.
#include "common/files.h"
#include "fit/contact_fit.h"
#include "fit/contact_table.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <random>

using namespace softcrystal;

namespace
{
  /// `points` points up to `reach` R of the softer body (of the smaller one
  /// for hard-hard pairs).
  ForceOverlapCurve synthetic(const ContactRow &row, double noise, unsigned seed, int points = 200,
                              double reach = 0.3)
  {
    const bool                       hard_pair = row.law.k1() > 100;
    const double                     R = hard_pair ? std::min(row.kind.radius_a, row.kind.radius_b)
                                                   : std::max(row.kind.radius_a, row.kind.radius_b);
    const double                     dmax = reach * R;
    std::mt19937_64                  generator(seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    ForceOverlapCurve                curve;
    curve.origin = row.kind.label();
    for (int i = 1; i <= points; ++i)
      {
        const double d = dmax * i / points;
        curve.overlap_mm.push_back(d);
        curve.force_N.push_back(row.law.force(d) * (1 + noise * gauss(generator)));
      }
    return curve;
  }

  std::vector<ContactRow> published_rows()
  {
    return ContactTable::read(source_path("scenes/published-table.csv")).rows();
  }

  double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }
} // namespace

TEST(ContactFit, RecoversPublishedParametersFromExactCurves)
{
  for (const auto &row : published_rows())
    {
      const ContactFit fit = fit_contact_law(synthetic(row, 0, 1));
      EXPECT_LT(relative(fit.law.k1(), row.law.k1()), 5e-3) << row.kind.label();
      EXPECT_LT(relative(fit.law.k2(), row.law.k2()), 5e-3) << row.kind.label();
      EXPECT_LT(relative(fit.law.alpha(), row.law.alpha()), 5e-3) << row.kind.label();
      EXPECT_LT(fit.rms_rel_error, 1e-6);
      EXPECT_EQ(fit.points, 200u);
    }
}

// With 1 % noise, k2 and alpha trade off against each other where the
// power term is a small part of the force: for 200 points to 0.3 R the pair
// is determined only to about 5-10 % (measured over 30 seeds), although the
// force itself is fitted to a fraction of the noise.  So the parameter test
// uses a curve that determines them (2000 points to 0.5 R, worst of 30 seeds 1.6 % in k2; the FE curves'
// reach for soft contacts), five seeds; the force test uses the short one.
TEST(ContactFit, RecoversWithinThreePercentFromNoisyCurves)
{
  for (const auto &row : published_rows())
    for (unsigned seed = 1; seed <= 5; ++seed)
      {
        const ContactFit fit = fit_contact_law(synthetic(row, 0.01, seed, 2000, 0.5));
        EXPECT_LT(relative(fit.law.k1(), row.law.k1()), 0.03) << row.kind.label();
        EXPECT_LT(relative(fit.law.k2(), row.law.k2()), 0.03) << row.kind.label();
        EXPECT_LT(relative(fit.law.alpha(), row.law.alpha()), 0.03) << row.kind.label();
        // About the noise level: the law cannot fit the noise away.
        EXPECT_GT(fit.rms_rel_error, 0.009);
        EXPECT_LT(fit.rms_rel_error, 0.011);
      }
}

TEST(ContactFit, NoisyShortCurveStillGivesTheForce)
{
  for (const auto &row : published_rows())
    {
      const auto curve = synthetic(row, 0.01, 42);
      const auto fit   = fit_contact_law(curve);
      for (const double d : curve.overlap_mm)
        EXPECT_LT(relative(fit.law.force(d), row.law.force(d)), 0.005)
            << row.kind.label() << " d=" << d;
    }
}

TEST(ContactFit, ReproducesDataWithinReportedError)
{
  const auto row   = published_rows()[1];
  const auto curve = synthetic(row, 0.01, 3);
  const auto fit   = fit_contact_law(curve);
  double     sum = 0, worst = 0;
  for (std::size_t i = 0; i < curve.overlap_mm.size(); ++i)
    {
      const double e =
          std::abs(fit.law.force(curve.overlap_mm[i]) - curve.force_N[i]) / curve.force_N[i];
      sum += e * e;
      worst = std::max(worst, e);
    }
  EXPECT_NEAR(std::sqrt(sum / curve.overlap_mm.size()), fit.rms_rel_error, 1e-12);
  EXPECT_NEAR(worst, fit.max_rel_error, 1e-12);
}

TEST(ContactFit, LinearCurveGivesZeroK2)
{
  ForceOverlapCurve curve;
  curve.origin = "linear";
  for (int i = 1; i <= 20; ++i)
    {
      curve.overlap_mm.push_back(0.1 * i);
      curve.force_N.push_back(3.0 * 0.1 * i);
    }
  for (const auto weights : {FitWeights::relative, FitWeights::absolute})
    {
      ContactFitOptions options;
      options.weights = weights;
      const auto fit  = fit_contact_law(curve, options);
      EXPECT_NEAR(fit.law.k1(), 3.0, 1e-9);
      EXPECT_LT(fit.law.k2(), 1e-9);
      EXPECT_LT(fit.rms_rel_error, 1e-9);
    }
}

TEST(ContactFit, RangeOptionsRestrictThePoints)
{
  const auto        row = published_rows()[0];
  ContactFitOptions options;
  options.delta_min_mm = 0.2;
  options.delta_max_mm = 1.0;
  const auto fit       = fit_contact_law(synthetic(row, 0, 1), options);
  EXPECT_GE(fit.delta_min_mm, 0.2);
  EXPECT_LE(fit.delta_max_mm, 1.0);
  EXPECT_LT(fit.points, 200u);
  EXPECT_LT(relative(fit.law.alpha(), row.law.alpha()), 5e-3);
}

TEST(ContactFit, RefusesDegenerateData)
{
  const auto refused = [](const std::string &csv) {
    try
      {
        fit_contact_law(parse_curve(csv, "c.csv"));
      }
    catch (const InputError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  const std::string header = "overlap_mm,force_N\n";
  EXPECT_EQ(refused(header + "0.1,1\n0.2,2\n0.3,3.1\n0.4,4.3\n"), "accepted");
  EXPECT_NE(refused(header + "0.1,1\n0.2,2\n0.3,3\n").find("at least 4"), std::string::npos);
  EXPECT_NE(refused(header + "0.1,1\n0.3,2\n0.2,3\n0.4,4\n").find("strictly increasing"),
            std::string::npos);
  EXPECT_NE(refused(header + "0.1,1\n0.2,-2\n0.3,3\n0.4,4\n").find("force_N = -2"),
            std::string::npos);
  EXPECT_NE(refused(header + "0.1,1\n0.2,nan\n0.3,3\n0.4,4\n").find("force_N = nan"),
            std::string::npos);
  EXPECT_NE(refused("d,f\n0.1,1\n0.2,2\n0.3,3\n0.4,4\n").find("overlap_mm"), std::string::npos);
  EXPECT_NE(refused(header + "0.1,abc\n").find("not a number"), std::string::npos);
}

// The fit works in d / d_max and f / f_max: the same curve in any units
// gives the same law in those units (forces of 1e300 N squared to inf, and
// of 1e-300 N to 0, before).
TEST(ContactFit, IsTheSameInAnyUnitsOfForceAndOverlap)
{
  const ContactRow        row  = published_rows().front();
  const ForceOverlapCurve base = synthetic(row, 0, 1);
  const ContactFit        ref  = fit_contact_law(base);
  // (force unit, overlap unit) pairs whose k1 and k2 are representable.
  for (const auto &[force_unit, overlap_unit] : std::vector<std::pair<double, double>>{
           {1e300, 1}, {1e300, 1e3}, {1e-300, 1}, {1e-300, 1e-3}, {1e6, 1e-3}, {1, 1e3}})
    {
      ForceOverlapCurve curve = base;
      for (auto &f : curve.force_N)
        f *= force_unit;
      for (auto &d : curve.overlap_mm)
        d *= overlap_unit;
      const ContactFit fit = fit_contact_law(curve);
      EXPECT_NEAR(fit.law.alpha(), ref.law.alpha(), 1e-6 * ref.law.alpha());
      EXPECT_NEAR(fit.rms_rel_error, ref.rms_rel_error, 1e-8);
      const double d = 0.5 * curve.overlap_mm.back();
      EXPECT_NEAR(fit.law.force(d) / force_unit, ref.law.force(d / overlap_unit),
                  1e-6 * ref.law.force(d / overlap_unit))
          << force_unit << " " << overlap_unit;
    }
}

// A curve the law cannot follow is refused with its error, not returned.
TEST(ContactFit, RefusesAFitWorseThanItsBoundAndOneThatDoesNotRepel)
{
  ForceOverlapCurve curve = synthetic(published_rows().front(), 0, 1, 50);
  for (std::size_t i = 0; i < curve.force_N.size(); i += 2)
    curve.force_N[i] *= 3; // a saw tooth
  try
    {
      fit_contact_law(curve);
      ADD_FAILURE() << "a saw tooth fitted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("rms relative error"), std::string::npos) << e.what();
    }
  ContactFitOptions loose;
  loose.max_rms_rel_error = 1;
  EXPECT_NO_THROW(fit_contact_law(curve, loose)) << "a stated bound is the user's to loosen";
  ForceOverlapCurve falling = synthetic(published_rows().front(), 0, 1, 20);
  std::reverse(falling.force_N.begin(), falling.force_N.end());
  EXPECT_THROW(fit_contact_law(falling), InputError);
}

// Inputs the fuzzer (bench/fuzz) found, kept as regression cases: each ends
// in a fit or an InputError, never another exception or a crash.
TEST(ContactFit, FuzzFindingsEndInAFitOrAnInputError)
{
  int cases = 0;
  for (const auto &entry : std::filesystem::directory_iterator(source_path("tests/data/fuzz")))
    {
      if (entry.path().filename().string().rfind("curve-", 0) != 0)
        continue;
      ++cases;
      try
        {
          const ContactFit fit = fit_contact_law(parse_curve(read_file(entry.path()), "fuzz"));
          EXPECT_TRUE(std::isfinite(fit.law.k1()) && std::isfinite(fit.law.alpha()));
          EXPECT_LE(fit.rms_rel_error, 0.05);
        }
      catch (const InputError &)
        {
        }
    }
  EXPECT_GT(cases, 0);
}
