// Verification of the two-disk contact cell (fem/contact_cell.h with a
// deformable counter-body):
//  - identical disks: F_pair(delta) = F_wall(delta / 2) (frictionless
//    mirror symmetry: the interface stays the plane y = 0);
//  - swapping the bodies gives the same curve (also for a 5:2 radius ratio
//    and for unlike materials);
//  - rubber against PTFE approaches rubber against a rigid disk of the same
//    radius, within a bound from the compliance ratio (below);
//  - cut-line reaction = contact force = -(reaction on the other cut line);
//  - loading then unloading retraces;
//  - stiff and extreme cases (ptfe-ptfe, rubber-ptfe to 0.3 R of the
//    rubber, radius ratio 5:2 either way) finish with finite curves.
#include "fem/contact_cell.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

namespace
{
  const Material rubber{"rubber", 0.0609, 6.05, 1.05e-9};
  const Material ptfe{"ptfe", 168, 1670, 2.15e-9};

  ContactCellSettings pair(const Material &a, double ra, const Material &b, double rb,
                           double delta_max, unsigned points)
  {
    ContactCellSettings s;
    s.body           = a;
    s.radius         = ra;
    s.counter_body   = b;
    s.counter_radius = rb;
    s.delta_max      = delta_max;
    s.points         = points;
    return s;
  }

  ContactCurve run_ok(const ContactCellSettings &s)
  {
    ContactCurve curve = run_contact_cell(s);
    EXPECT_TRUE(curve.failure.empty()) << curve.failure;
    EXPECT_EQ(curve.points.size(), s.points);
    return curve;
  }

  void expect_balanced(const ContactCurve &curve)
  {
    double last = 0;
    for (const auto &p : curve.points)
      {
        ASSERT_TRUE(std::isfinite(p.force_N));
        EXPECT_GT(p.force_N, last) << p.overlap_mm;
        last = p.force_N;
        EXPECT_NEAR(p.force_traction_N / p.force_N, 1, 1e-6) << p.overlap_mm;
        EXPECT_NEAR(-p.force_counter_N / p.force_N, 1, 1e-6) << p.overlap_mm;
      }
  }
} // namespace

TEST(IdenticalDisks, PairForceEqualsWallForceAtHalfTheOverlap)
{
  const ContactCurve  pair_curve = run_ok(pair(rubber, 5, rubber, 5, 3.0, 6));
  ContactCellSettings wall;
  wall.body                     = rubber;
  wall.radius                   = 5;
  wall.delta_max                = 1.5;
  wall.points                   = 6;
  const ContactCurve wall_curve = run_ok(wall);
  for (unsigned k = 0; k < 6; ++k)
    {
      ASSERT_NEAR(pair_curve.points[k].overlap_mm, 2 * wall_curve.points[k].overlap_mm, 1e-12);
      EXPECT_NEAR(pair_curve.points[k].force_N / wall_curve.points[k].force_N, 1, 0.005) << k;
    }
  expect_balanced(pair_curve);
}

TEST(Swap, ExchangingTheBodiesGivesTheSameCurve)
{
  // Same material, radius ratio 5:2 (one pass, the smaller disk the slave).
  const ContactCurve a = run_ok(pair(rubber, 5, rubber, 2, 1.2, 4));
  const ContactCurve b = run_ok(pair(rubber, 2, rubber, 5, 1.2, 4));
  for (unsigned k = 0; k < 4; ++k)
    EXPECT_NEAR(a.points[k].force_N / b.points[k].force_N, 1, 1e-6) << k;
  expect_balanced(a);
  // Unlike materials (the softer body the slave), the 2800x contrast.
  const ContactCurve c = run_ok(pair(rubber, 5, ptfe, 2.65, 1.5, 3));
  const ContactCurve d = run_ok(pair(ptfe, 2.65, rubber, 5, 1.5, 3));
  for (unsigned k = 0; k < 3; ++k)
    EXPECT_NEAR(c.points[k].force_N / d.points[k].force_N, 1, 1e-6) << k;
}

TEST(RigidCounterBody, RubberAgainstPtfeApproachesRubberAgainstARigidDisk)
{
  // PTFE deforms as E_rubber / E_ptfe = 3.8e-4 of what rubber would under
  // the same load, so it takes that share of the overlap times the ratio of
  // the two bodies' log terms (order one): the force falls short of the
  // rigid-disk force by a few 1e-4.  Measured: 4e-4 to 6e-4 up to 0.3 R.
  // Bound: 3 E_rubber / E_ptfe (1.2e-3), well below the 0.5 % at which the
  // table stage may use the rigid counter-body.
  const double        bound     = 3 * rubber.youngs_modulus() / ptfe.youngs_modulus();
  const ContactCurve  soft_hard = run_ok(pair(rubber, 5, ptfe, 2.65, 1.5, 5));
  ContactCellSettings rigid     = pair(rubber, 5, ptfe, 2.65, 1.5, 5);
  rigid.counter_body.reset();
  rigid.obstacle.radius         = 2.65;
  const ContactCurve soft_rigid = run_ok(rigid);
  for (unsigned k = 0; k < 5; ++k)
    {
      const double shortfall = 1 - soft_hard.points[k].force_N / soft_rigid.points[k].force_N;
      EXPECT_GT(shortfall, 0) << k;
      EXPECT_LT(shortfall, bound) << k;
    }
  expect_balanced(soft_hard);
}

TEST(PairLoadUnload, Retraces)
{
  ContactCellSettings s    = pair(rubber, 5, ptfe, 2.65, 1.5, 6);
  s.unload                 = true;
  const ContactCurve curve = run_ok(s);
  ASSERT_EQ(curve.unloading.size(), 6u);
  for (unsigned k = 0; k + 1 < 6; ++k)
    EXPECT_NEAR(curve.unloading[k].force_N / curve.points[4 - k].force_N, 1, 1e-6) << k;
}

TEST(PairStiffCases, PtfeAgainstPtfeFinishesInTheKilonewtonRange)
{
  ContactCellSettings s    = pair(ptfe, 2.65, ptfe, 2.65, 0.6 * 2.65, 4);
  s.mesh.far_size          = 0.4;
  const ContactCurve curve = run_ok(s);
  expect_balanced(curve);
  // At 0.1 mm the force is of order a kN (9 mm thick, E = 945 MPa).
  EXPECT_GT(curve.points.back().force_N, 1e3);
}

TEST(PairStiffCases, RubberAgainstPtfeToPointThreeRadiusAndRatioFiveToTwoEitherWay)
{
  for (const auto &[rubber_radius, ptfe_radius] : {std::pair{5.0, 2.0}, std::pair{2.0, 5.0}})
    {
      ContactCellSettings s =
          pair(rubber, rubber_radius, ptfe, ptfe_radius, 0.3 * rubber_radius, 4);
      s.mesh.far_size          = 0.4;
      const ContactCurve curve = run_ok(s);
      expect_balanced(curve);
    }
}
