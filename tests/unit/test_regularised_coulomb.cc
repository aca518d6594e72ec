// Friction pieces of the FE crystal: the regularised Coulomb law
// (fem/regularised_coulomb.h) and the slip of a slave node against a
// moving spline master (segment_slip in fem/node_to_segment.h).
//
//   - traction = -dD/ds and stiffness = d^2D/ds^2 by central differences;
//     |traction| < mu p, -> mu p against the slip for |s| >> eps, odd in s;
//     D(s) = the traction's work along 0 -> s (quadrature);
//   - slip: 0 for a common translation of slave and master, +h for the
//     slave moved by h along the tangent, -h for the master moved so;
//   - the AD derivatives of the slip (projection included) = finite
//     differences.
#include "fem/node_to_segment.h"
#include "fem/regularised_coulomb.h"
#include "segment_derivatives.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

TEST(RegularisedCoulomb, TractionIsMinusTheDerivativeOfTheDissipationAndSaturatesAtMuP)
{
  const RegularisedCoulomb law{0.3, 2e-3};
  const double             p = 0.7, h = 1e-7;
  for (const double s : {-0.5, -4e-3, -1e-3, 0.0, 5e-4, 2e-3, 0.01, 1.0})
    {
      const double dD =
          (law.dissipation_potential(s + h, p) - law.dissipation_potential(s - h, p)) / (2 * h);
      EXPECT_NEAR(law.traction(s, p), -dD, 1e-6 * law.coefficient * p) << "slip " << s;
      const double dt = (law.traction(s + h, p) - law.traction(s - h, p)) / (2 * h);
      EXPECT_NEAR(law.stiffness(s, p), -dt, 1e-5 * law.stiffness(0, p)) << "slip " << s;
      EXPECT_LT(std::abs(law.traction(s, p)), law.coefficient * p);
      EXPECT_DOUBLE_EQ(law.traction(-s, p), -law.traction(s, p));
      EXPECT_GE(law.dissipation_potential(s, p), 0.0);
    }
  // Sliding: 1 - |t| / (mu p) = eps^2 / (2 s^2) for s >> eps: 5e-5 at 100 eps.
  EXPECT_NEAR(law.traction(100 * law.slip_scale, p), -law.coefficient * p,
              6e-5 * law.coefficient * p);
  EXPECT_NEAR(law.traction(-100 * law.slip_scale, p), law.coefficient * p,
              6e-5 * law.coefficient * p);
  // D(s) = -integral_0^s t ds' (Simpson).
  const double   s    = 0.013;
  const unsigned n    = 2000;
  double         work = 0;
  for (unsigned k = 0; k <= n; ++k)
    work -= (k == 0 || k == n ? 1 : k % 2 ? 4 : 2) * law.traction(s * k / n, p) * s / (3 * n);
  EXPECT_NEAR(law.dissipation_potential(s, p), work, 1e-10);
  EXPECT_FALSE(RegularisedCoulomb{}.active());
}

namespace
{
  using Point2 = std::array<double, 2>;

  /// Four control points on a circle of radius 5 (a master rim), CCW.
  std::vector<Point2> rim(const Point2 &shift = {0, 0})
  {
    std::vector<Point2> nodes;
    for (int k = -1; k < 3; ++k)
      nodes.push_back({5 * std::cos(0.2 * k) + shift[0], 5 * std::sin(0.2 * k) + shift[1]});
    return nodes;
  }
} // namespace

TEST(SegmentSlip, ZeroForACommonTranslationAndTheRelativeTangentialMotionOtherwise)
{
  const SplineSegment segment;
  const auto          start       = rim();
  const Point2        slave_start = {5.0 * std::cos(0.1), 5.0 * std::sin(0.1)};
  const double        xi          = project(segment, slave_start, start).xi;
  const Point2        tangent     = {-std::sin(0.1), std::cos(0.1)}; // at the slave, CCW
  const double        h           = 0.01;
  // Both moved by (0.3, -0.2): no slip.
  const Point2 shift = {0.3, -0.2};
  EXPECT_NEAR(segment_slip(segment, xi,
                           Point2{slave_start[0] + shift[0], slave_start[1] + shift[1]}, rim(shift),
                           slave_start, start),
              0, 1e-14);
  // The slave moved along the tangent by h (the master still): slip h.
  EXPECT_NEAR(segment_slip(segment, xi,
                           Point2{slave_start[0] + h * tangent[0], slave_start[1] + h * tangent[1]},
                           start, slave_start, start),
              h, 1e-4 * h);
  // The master moved along the tangent by h (the slave still): slip -h.
  EXPECT_NEAR(segment_slip(segment, xi, slave_start, rim({h * tangent[0], h * tangent[1]}),
                           slave_start, start),
              -h, 1e-2 * h);
  // A normal motion of the slave does not slip.
  EXPECT_NEAR(segment_slip(segment, xi, Point2{1.01 * slave_start[0], 1.01 * slave_start[1]}, start,
                           slave_start, start),
              0, 1e-12);
}

TEST(SegmentSlip, AdDerivativesEqualFiniteDifferences)
{
  const SplineSegment    segment;
  const auto             start       = rim();
  const Point2           slave_start = {4.99 * std::cos(0.12), 4.99 * std::sin(0.12)};
  std::array<double, 10> x           = {slave_start[0] + 0.004, slave_start[1] + 0.02};
  const auto             now         = rim({0.001, -0.003});
  for (unsigned k = 0; k < 4; ++k)
    {
      x[2 + 2 * k] = now[k][0] + 1e-3 * k;
      x[3 + 2 * k] = now[k][1] - 2e-3 * k;
    }
  const auto slip = [&](const auto &xi, const auto &slave, const auto &control) {
    return segment_slip(segment, xi, slave, control, slave_start, start);
  };
  const std::vector<Point2> control = {{x[2], x[3]}, {x[4], x[5]}, {x[6], x[7]}, {x[8], x[9]}};
  EXPECT_GT(std::abs(slip(project(segment, {x[0], x[1]}, control).xi, Point2{x[0], x[1]}, control)),
            1e-3); // a real slip, not a trivial zero
  expect_ad_derivatives_equal_differences(segment, x, slip, 1e-7);
}
