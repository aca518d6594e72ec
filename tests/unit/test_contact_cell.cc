// Verification of the disk-against-wall contact cell (fem/contact_cell.h):
//  - small overlap against the exact 2D line-contact solution (physics
//    brief 4): force, half-width, peak pressure, local exponent, and the
//    independence of nu in plane stress;
//  - the contact numerics do not set the answer: doubling the penalty or
//    tightening the augmented-Lagrangian tolerance moves the force < 0.5 %;
//  - equilibrium: cut-line reaction = integrated contact pressure;
//  - frictionless loading then unloading retraces, and the work
//    integral F d(delta) equals the stored elastic energy;
//  - mesh convergence at delta/R = 0.1, 0.2, 0.3 with a Richardson estimate;
//  - stiff and extreme cases finish with finite, increasing curves, and a
//    Newton failure ends with a clear message and the curve so far;
//  - a stored reference curve (tests/ref/contact_wall_rubber5.csv).
#include "common/files.h"
#include "fem/contact_cell.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

using namespace softcrystal;

namespace
{
  const Material rubber{"rubber", 0.0609, 6.05, 1.05e-9};
  const Material ptfe{"ptfe", 168, 1670, 2.15e-9};

  ContactCellSettings wall_cell(const Material &m, const double delta_max_over_R,
                                const unsigned points)
  {
    ContactCellSettings s;
    s.body      = m;
    s.radius    = 5;
    s.delta_max = delta_max_over_R * s.radius;
    s.points    = points;
    return s;
  }

  ContactCellSettings fine_contact(ContactCellSettings s)
  {
    s.mesh.contact_size = 0.01;
    s.mesh.far_size     = 0.1;
    s.mesh.grading      = 0.3;
    return s;
  }

  /// P / (E* R) of the exact line contact at delta / R, by bisection on
  /// delta = P / (pi E*) (2 ln(4 R / a) - 1), a^2 = 4 P R / (pi E*).
  double analytic_load(const double delta_over_R)
  {
    const auto approach = [](double load) { // both per E* R and R
      const double a = std::sqrt(4 * load / M_PI);
      return load / M_PI * (2 * std::log(4 / a) - 1);
    };
    double low = 1e-8, high = 1;
    for (int i = 0; i < 200; ++i)
      {
        const double mid                            = 0.5 * (low + high);
        (approach(mid) < delta_over_R ? low : high) = mid;
      }
    return 0.5 * (low + high);
  }

  void expect_finite_increasing(const ContactCurve &curve)
  {
    double last = 0;
    for (const auto &p : curve.points)
      {
        ASSERT_TRUE(std::isfinite(p.force_N) && std::isfinite(p.force_traction_N));
        EXPECT_GT(p.force_N, last) << "at overlap " << p.overlap_mm;
        last = p.force_N;
        EXPECT_NEAR(p.force_traction_N / p.force_N, 1, 1e-6) << "at overlap " << p.overlap_mm;
      }
  }

  double per_unit(const ContactCellSettings &s, const ContactCurvePoint &p)
  {
    return p.force_N / s.thickness / (s.body.youngs_modulus() * s.radius);
  }
} // namespace

TEST(SmallOverlap, PlaneStressMatchesTheExactLineContact)
{
  const ContactCellSettings s     = fine_contact(wall_cell(rubber, 0.02, 4));
  const ContactCurve        curve = run_contact_cell(s);
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;
  // The brief's values at delta/R = 0.005, 0.01, 0.02 (points 1, 2, 4).
  const std::vector<std::pair<unsigned, double>> brief = {
      {0, 0.002032}, {1, 0.004535}, {3, 0.01029}};
  for (const auto &[index, expected] : brief)
    {
      const ContactCurvePoint &p           = curve.points[index];
      const double             delta_ratio = p.overlap_mm / s.radius;
      EXPECT_NEAR(per_unit(s, p) / expected, 1, 0.01) << "delta/R = " << delta_ratio;
      EXPECT_NEAR(per_unit(s, p) / analytic_load(delta_ratio), 1, 0.01) << delta_ratio;
      const double E         = s.body.youngs_modulus();
      const double P         = p.force_N / s.thickness;
      const double halfwidth = std::sqrt(4 * P * s.radius / (M_PI * E));
      const double peak      = std::sqrt(P * E / (M_PI * s.radius));
      // The outermost pressed node: short of the edge by at most the node
      // spacing there (the Gmsh size field grows linearly with distance).
      const auto  &mesh = s.mesh;
      const double near = 0.5 * mesh.contact_size * s.radius, far = mesh.grading * s.radius;
      const double size = s.radius * (mesh.contact_size +
                                      (mesh.far_size - mesh.contact_size) *
                                          std::clamp((halfwidth - near) / (far - near), 0.0, 1.0));
      EXPECT_LE(p.contact_halfwidth_mm, 1.02 * halfwidth) << delta_ratio;
      EXPECT_GE(p.contact_halfwidth_mm, halfwidth - 1.1 * size / s.degree) << delta_ratio;
      EXPECT_NEAR(p.peak_pressure_MPa / peak, 1, 0.03) << delta_ratio;
    }
  const double exponent =
      std::log(curve.points[1].force_N / curve.points[0].force_N) / std::log(2.0);
  EXPECT_NEAR(exponent, 1.16, 0.02);
}

TEST(SmallOverlap, PlaneStressDoesNotDependOnPoissonsRatio)
{
  // Same shear modulus, a much smaller bulk modulus: nu 0.49 -> 0.32.
  const Material soft_bulk{"rubber-k0.3", 0.0609, 0.3, 1.05e-9};
  ASSERT_LT(soft_bulk.poisson_ratio(), 0.33);
  const ContactCellSettings a  = fine_contact(wall_cell(rubber, 0.01, 2));
  const ContactCellSettings b  = fine_contact(wall_cell(soft_bulk, 0.01, 2));
  const ContactCurve        ca = run_contact_cell(a), cb = run_contact_cell(b);
  ASSERT_TRUE(ca.failure.empty() && cb.failure.empty());
  for (unsigned k = 0; k < 2; ++k)
    EXPECT_NEAR(per_unit(a, ca.points[k]) / per_unit(b, cb.points[k]), 1, 0.01) << k;
}

TEST(SmallOverlap, PlaneStrainMatchesTheLineContactWithPlaneStrainModulus)
{
  // Plane strain: the same solution with E' = E / (1 - nu^2).
  ContactCellSettings s    = fine_contact(wall_cell(rubber, 0.01, 2));
  s.plane                  = Plane::strain;
  const ContactCurve curve = run_contact_cell(s);
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;
  const double nu = rubber.poisson_ratio();
  for (const auto &p : curve.points)
    {
      const double load = per_unit(s, p) * (1 - nu * nu); // P / (E' R)
      EXPECT_NEAR(load / analytic_load(p.overlap_mm / s.radius), 1, 0.01) << p.overlap_mm;
    }
}

TEST(ContactNumerics, PenaltyAndMultiplierToleranceDoNotSetTheForce)
{
  const ContactCellSettings base    = wall_cell(rubber, 0.3, 3);
  ContactCellSettings       doubled = base, tight = base;
  doubled.penalty_factor *= 2;
  tight.force_tolerance       = 1e-9;
  tight.penetration_tolerance = 1e-5;
  const ContactCurve c0 = run_contact_cell(base), c1 = run_contact_cell(doubled),
                     c2 = run_contact_cell(tight);
  ASSERT_TRUE(c0.failure.empty() && c1.failure.empty() && c2.failure.empty());
  EXPECT_DOUBLE_EQ(c1.penalty, 2 * c0.penalty);
  for (unsigned k = 0; k < c0.points.size(); ++k)
    {
      EXPECT_NEAR(c1.points[k].force_N / c0.points[k].force_N, 1, 0.005) << k;
      EXPECT_NEAR(c2.points[k].force_N / c0.points[k].force_N, 1, 0.005) << k;
      EXPECT_LT(c0.points[k].max_penetration_mm, 1e-3 * base.delta_max) << k;
    }
  expect_finite_increasing(c0);
}

TEST(LoadUnload, RetracesAndTheWorkEqualsTheStoredEnergy)
{
  ContactCellSettings s    = wall_cell(rubber, 0.3, 30);
  s.unload                 = true;
  const ContactCurve curve = run_contact_cell(s);
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;
  ASSERT_EQ(curve.unloading.size(), s.points);
  // unloading[k] is at overlap (points - 1 - k) spacing; points[j] at (j + 1).
  for (unsigned k = 0; k + 1 < s.points; ++k)
    {
      const auto &down = curve.unloading[k];
      const auto &up   = curve.points[s.points - 2 - k];
      ASSERT_NEAR(down.overlap_mm, up.overlap_mm, 1e-12);
      EXPECT_NEAR(down.force_N / up.force_N, 1, 1e-6) << up.overlap_mm;
    }
  EXPECT_NEAR(curve.unloading.back().overlap_mm, 0, 1e-15);
  EXPECT_LT(std::abs(curve.unloading.back().force_N), 1e-6 * curve.points.back().force_N);
  // Work by Simpson's rule on the 31 points (0 and the 30 computed).
  std::vector<double> f = {0};
  for (const auto &p : curve.points)
    f.push_back(p.force_N);
  const double h    = s.delta_max / s.points;
  double       work = f.front() + f.back();
  for (unsigned k = 1; k + 1 < f.size(); ++k)
    work += (k % 2 ? 4 : 2) * f[k];
  work *= h / 3;
  EXPECT_NEAR(work / curve.points.back().elastic_energy_mJ, 1, 0.002);
}

TEST(MeshConvergence, ForceConvergesUnderRefinementWithARichardsonReference)
{
  // Q1 on the default mesh and three global refinements, forces at
  // delta/R = 0.1, 0.2, 0.3.
  std::vector<std::vector<double>> force; // [level][point]
  for (unsigned level = 0; level <= 3; ++level)
    {
      ContactCellSettings s    = wall_cell(rubber, 0.3, 3);
      s.degree                 = 1;
      s.refinements            = level;
      const ContactCurve curve = run_contact_cell(s);
      ASSERT_TRUE(curve.failure.empty()) << curve.failure;
      force.emplace_back();
      for (const auto &p : curve.points)
        force.back().push_back(p.force_N);
    }
  for (unsigned k = 0; k < 3; ++k)
    {
      const double finest = force[3][k];
      for (unsigned level = 0; level + 1 < 3; ++level)
        EXPECT_GT(std::abs(force[level][k] - finest), std::abs(force[level + 1][k] - finest))
            << "delta/R = " << 0.1 * (k + 1) << " level " << level;
      EXPECT_NEAR(force[2][k] / finest, 1, 0.001) << k;
    }
  // At 0.3 R the sequence converges monotonically: the observed order and
  // the extrapolated force.
  const double d1 = force[1][2] - force[2][2], d2 = force[2][2] - force[3][2];
  ASSERT_GT(d1 * d2, 0);
  const double order = std::log2(d1 / d2);
  EXPECT_GT(order, 1.0);
  EXPECT_LT(order, 3.0);
  const double extrapolated = force[3][2] - d2 / (std::pow(2.0, order) - 1);
  EXPECT_NEAR(force[3][2] / extrapolated, 1, 2e-4);
  // A Q2 run on the unrefined mesh is already within 0.1 % of it.
  ContactCellSettings q2 = wall_cell(rubber, 0.3, 3);
  const ContactCurve  c2 = run_contact_cell(q2);
  ASSERT_TRUE(c2.failure.empty());
  EXPECT_NEAR(c2.points[2].force_N / extrapolated, 1, 0.001);
}

TEST(StiffCases, PtfeToPointThreeAndRubberToPointFourRadiusFinish)
{
  // PTFE: forces in kN (945 MPa); rubber to 0.4 R: large strain at the contact.
  for (const auto &[material, reach] : {std::pair{ptfe, 0.3}, std::pair{rubber, 0.4}})
    {
      ContactCellSettings s    = wall_cell(material, reach, 10);
      s.mesh.far_size          = 0.4;
      const ContactCurve curve = run_contact_cell(s);
      ASSERT_TRUE(curve.failure.empty()) << material.name << ": " << curve.failure;
      ASSERT_EQ(curve.points.size(), 10u);
      expect_finite_increasing(curve);
      EXPECT_GT(curve.points.back().force_N, material.c1 > 1 ? 1e3 : 1.0) << material.name;
    }
}

TEST(Failure, NewtonFailureEndsWithAClearMessageAndTheCurveSoFar)
{
  ContactCellSettings s    = wall_cell(rubber, 0.3, 5);
  s.max_newton             = 1; // one iteration never meets the tolerance
  s.max_step_cuts          = 3;
  const ContactCurve curve = run_contact_cell(s);
  ASSERT_FALSE(curve.failure.empty());
  EXPECT_NE(curve.failure.find("after 3 step halvings"), std::string::npos) << curve.failure;
  EXPECT_NE(curve.failure.find("Newton did not converge"), std::string::npos) << curve.failure;
  EXPECT_EQ(curve.failure.find('\n'), std::string::npos);
  for (const auto &p : curve.points)
    EXPECT_TRUE(std::isfinite(p.force_N));
}

TEST(RigidDisk, AVeryLargeRigidDiskActsAsTheWall)
{
  const ContactCellSettings wall = wall_cell(rubber, 0.3, 3);
  ContactCellSettings       disk = wall;
  disk.obstacle.radius           = 1e4 * wall.radius;
  const ContactCurve cw = run_contact_cell(wall), cd = run_contact_cell(disk);
  ASSERT_TRUE(cw.failure.empty()) << cw.failure;
  ASSERT_TRUE(cd.failure.empty()) << cd.failure;
  for (unsigned k = 0; k < 3; ++k)
    EXPECT_NEAR(cd.points[k].force_N / cw.points[k].force_N, 1, 1e-3) << k;
}

TEST(InputChecks, BadSettingsAreRefused)
{
  ContactCellSettings s = wall_cell(rubber, 0.3, 3);
  s.delta_max           = 0.9 * s.radius;
  EXPECT_THROW(run_contact_cell(s), InputError);
  s        = wall_cell(rubber, 0.3, 3);
  s.degree = 0;
  EXPECT_THROW(run_contact_cell(s), InputError);
  s = wall_cell(Material{"x", -1, 1, 1}, 0.3, 3);
  EXPECT_THROW(run_contact_cell(s), InputError);
}

TEST(ReferenceCurve, DefaultWallCurveOfRubberMatchesTheStoredOne)
{
  // softcrystal contact --body rubber:5 --wall (Q2, default mesh, 30 points).
  const ContactCurve curve = run_contact_cell(wall_cell(rubber, 0.3, 30));
  ASSERT_TRUE(curve.failure.empty()) << curve.failure;
  const auto file = source_path("tests/ref/contact_wall_rubber5.csv");
  if (regenerate_references())
    {
      write_file_atomically(file, curve_csv(curve.points));
      GTEST_SKIP() << "regenerated " << file;
    }
  const CsvRows stored = parse_csv(read_file(file), file.string());
  ASSERT_EQ(stored.rows.size(), curve.points.size());
  const long force = stored.column("force_N");
  for (std::size_t k = 0; k < curve.points.size(); ++k)
    EXPECT_NEAR(curve.points[k].force_N / std::stod(stored.rows[k].fields[force]), 1, 1e-6)
        << "point " << k;
}
