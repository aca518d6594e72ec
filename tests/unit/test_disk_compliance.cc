// The disk-compliance kernel of the multi-contact model (dem/disk_compliance.h):
//   - the values issue #21 states for nu = 0.49 and the 90-degree identity
//     -2 g(90) = ((4 - pi)/pi + nu)/2, for several nu;
//   - g against the rim displacement computed independently from the
//     Flamant displacement fields (Timoshenko & Goodier) of one load plus the
//     uniform tension, the cos term removed by quadrature: the closed form
//     and its rigid-motion convention both;
//   - g even about pi, periodic, without a cos Fourier term; dg/dtheta its
//     slope by central differences, odd;
//   - loads in equilibrium give the same rim motion whatever cos term g
//     carries (the convention does not matter to the model);
//   - plane strain by E' = E / (1 - nu^2), nu' = nu / (1 - nu); the load's
//     own point is refused;
//   - its lower bound (the largest outward bulge per unit load) lies below
//     it everywhere and close to its minimum.
#include "dem/disk_compliance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

using namespace softcrystal;

namespace
{
  double radians(const double degrees) { return degrees * M_PI / 180; }

  /// Inward rim displacement (R = 1, E t = 1) at angle theta from one unit
  /// load at angle 0 pressing towards the centre: Flamant's plane-stress
  /// displacement about the load point (rigid motion zero) plus the
  /// uniform tension's (1 - nu) sigma0 R / E, sigma0 = 1 / (2 pi).
  double flamant_inward_displacement(const double theta, const double nu)
  {
    const std::array<double, 2> load = {1, 0}, point = {std::cos(theta), std::sin(theta)};
    const std::array<double, 2> chord = {point[0] - load[0], point[1] - load[1]};
    const double                r     = std::hypot(chord[0], chord[1]);
    const std::array<double, 2> e_r   = {chord[0] / r, chord[1] / r};
    const std::array<double, 2> e_phi = {-e_r[1], e_r[0]};
    const double phi = std::atan2(-e_r[1], -e_r[0]); // from the force direction (-1, 0)
    const double u_r =
        -(2 / M_PI) * std::cos(phi) * std::log(r) - (1 - nu) / M_PI * phi * std::sin(phi);
    const double u_phi = (2 * nu / M_PI) * std::sin(phi) +
                         (2 / M_PI) * std::log(r) * std::sin(phi) -
                         (1 - nu) / M_PI * phi * std::cos(phi) + (1 - nu) / M_PI * std::sin(phi);
    const double outward = (u_r * e_r[0] + u_phi * e_phi[0]) * point[0] +
                           (u_r * e_r[1] + u_phi * e_phi[1]) * point[1] + (1 - nu) / (2 * M_PI);
    return -outward;
  }

  /// (1/pi) integral over the rim of f(theta) cos(theta): the midpoint
  /// rule in u, theta = pi (1 - cos(pi u)), which crowds the points towards
  /// the log singularity at theta = 0 (= 2 pi) and smooths it to u^2 ln u.
  template <typename F>
  double cos_coefficient(const F &f)
  {
    const unsigned n   = 200000;
    double         sum = 0;
    for (unsigned k = 0; k < n; ++k)
      {
        const double u     = (k + 0.5) / n;
        const double theta = M_PI * (1 - std::cos(M_PI * u));
        sum += f(theta) * std::cos(theta) * M_PI * M_PI * std::sin(M_PI * u);
      }
    return sum / n / M_PI;
  }
} // namespace

TEST(DiskCompliance, MatchesTheStatedValuesAndTheBrazilianDiskIdentity)
{
  const DiskCompliance disk{1, 0.49};
  EXPECT_NEAR(disk.kernel(radians(45)), -0.204, 5e-4);
  EXPECT_NEAR(disk.kernel(radians(90)), -0.191, 5e-4);
  EXPECT_NEAR(disk.kernel(radians(135)), 0.144, 5e-4);
  EXPECT_NEAR(disk.kernel(radians(180)), 0.323, 5e-4);
  for (const double nu : {0.0, 0.25, 0.3, 0.45, 0.49, 0.4999})
    {
      const DiskCompliance d{1, nu};
      EXPECT_NEAR(-2 * d.kernel(radians(90)), ((4 - M_PI) / M_PI + nu) / 2, 1e-14) << nu;
    }
}

TEST(DiskCompliance, IsTheFlamantRimDisplacementWithoutItsRigidTranslation)
{
  for (const double nu : {0.2, 0.49})
    {
      const DiskCompliance disk{1, nu};
      const auto           flamant = [nu](const double theta) {
        return flamant_inward_displacement(theta, nu);
      };
      const double b1 = cos_coefficient(flamant);
      EXPECT_NEAR(b1, (1 - 3 * nu) / (4 * M_PI), 1e-9) << nu;
      for (double degrees = 5; degrees < 360; degrees += 17.5)
        {
          const double theta = radians(degrees);
          EXPECT_NEAR(disk.kernel(theta), flamant(theta) - b1 * std::cos(theta), 1e-9)
              << "nu " << nu << " at " << degrees << " degrees";
        }
      EXPECT_NEAR(cos_coefficient([&](const double t) { return disk.kernel(t); }), 0, 1e-9);
    }
}

TEST(DiskCompliance, IsEvenAboutPiAndPeriodic)
{
  const DiskCompliance disk{2.5, 0.4};
  for (const double theta : {0.1, 0.7, 1.5, 2.9, 3.1})
    {
      EXPECT_NEAR(disk.kernel(theta), disk.kernel(2 * M_PI - theta), 1e-13);
      EXPECT_NEAR(disk.kernel(theta), disk.kernel(theta + 4 * M_PI), 1e-12);
      EXPECT_NEAR(disk.kernel(-theta), disk.kernel(theta), 1e-13);
    }
}

TEST(DiskCompliance, LoadsInEquilibriumMoveTheRimTheSameWhateverCosTermTheKernelCarries)
{
  // Four contacts of the crystal's soft disks, one of them stronger, and a
  // fifth that balances them: sum F (cos, sin) theta = 0.
  std::vector<std::pair<double, double>> loads = {
      {1.0, 0.0}, {1.3, M_PI / 2}, {1.0, M_PI}, {0.6, 3 * M_PI / 2}};
  double fx = 0, fy = 0;
  for (const auto &[f, theta] : loads)
    {
      fx += f * std::cos(theta);
      fy += f * std::sin(theta);
    }
  loads.emplace_back(std::hypot(fx, fy), std::atan2(-fy, -fx));
  const DiskCompliance disk{3, 0.49};
  for (const double theta_c : {0.3, 1.2, 2.2, 4.0, 5.5})
    {
      double with_cos = 0;
      for (const auto &[f, theta] : loads)
        with_cos += f * (disk.kernel(theta_c - theta) + 0.7 * std::cos(theta_c - theta));
      EXPECT_NEAR(disk.inward_displacement(theta_c, loads, 2.0), with_cos / (3 * 2.0), 1e-13);
    }
}

TEST(DiskCompliance, PlaneStrainSubstitutesTheModulusAndPoissonRatioAndTheOwnPointIsRefused)
{
  Material rubber;
  rubber.c1              = 0.1;
  rubber.bulk_modulus    = 10;
  const double         E = rubber.youngs_modulus(), nu = rubber.poisson_ratio();
  const DiskCompliance stress = DiskCompliance::of(rubber, Plane::stress),
                       strain = DiskCompliance::of(rubber, Plane::strain);
  EXPECT_DOUBLE_EQ(stress.modulus, E);
  EXPECT_DOUBLE_EQ(stress.poisson_ratio, nu);
  EXPECT_DOUBLE_EQ(strain.modulus, E / (1 - nu * nu));
  EXPECT_DOUBLE_EQ(strain.poisson_ratio, nu / (1 - nu));
  EXPECT_THROW(stress.kernel(0), NumericalError);
  EXPECT_THROW(stress.kernel(2 * M_PI), NumericalError);
}

TEST(DiskCompliance, TheKernelsDerivativeIsItsSlopeAndOdd)
{
  const DiskCompliance disk{1, 0.45};
  const double         h = 1e-6;
  for (const double theta : {0.05, 0.4, 1.3, 2.5, M_PI, 3.9, 5.2, 6.2})
    {
      const double slope = (disk.kernel(theta + h) - disk.kernel(theta - h)) / (2 * h);
      EXPECT_NEAR(disk.kernel_derivative(theta), slope, 1e-7 * (1 + std::abs(slope))) << theta;
      EXPECT_NEAR(disk.kernel_derivative(-theta), -disk.kernel_derivative(theta), 1e-12);
    }
  EXPECT_NEAR(disk.kernel_derivative(M_PI), 0, 1e-14);
}

TEST(DiskCompliance, SeenFromTheOppositeSupportTheKernelVanishesOppositeItsLoad)
{
  // g_o = g + g(pi) cos: zero at pi (the pair cell's support does not move),
  // g(pi) in closed form, its derivative the slope of g_o, the centre's
  // frame g itself.
  const DiskCompliance disk{2, 0.49};
  EXPECT_NEAR(disk.opposite_kernel(), disk.kernel(M_PI), 1e-15);
  EXPECT_NEAR(disk.opposite_kernel(), 0.323, 5e-4);
  EXPECT_NEAR(disk.kernel_and_derivative(M_PI, KernelFrame::opposite_support).value, 0, 1e-15);
  EXPECT_EQ(disk.opposite_share(KernelFrame::opposite_support), 0);
  EXPECT_EQ(disk.opposite_share(KernelFrame::centre), disk.opposite_kernel());
  const double h = 1e-6;
  for (const double theta : {0.3, M_PI / 2, 2.4, 4.0, 5.9})
    {
      const auto from_opposite = [&](const double t) {
        return disk.kernel_and_derivative(t, KernelFrame::opposite_support);
      };
      EXPECT_NEAR(from_opposite(theta).value,
                  disk.kernel(theta) + disk.kernel(M_PI) * std::cos(theta), 1e-14);
      EXPECT_NEAR(from_opposite(theta).derivative,
                  (from_opposite(theta + h).value - from_opposite(theta - h).value) / (2 * h),
                  1e-7);
      EXPECT_EQ(disk.kernel_and_derivative(theta, KernelFrame::centre).value, disk.kernel(theta));
    }
  // g_o(90) = g(90): the bulge of a pair of opposite loads is the same.
  EXPECT_NEAR(disk.kernel_and_derivative(M_PI / 2, KernelFrame::opposite_support).value,
              disk.kernel(M_PI / 2), 1e-15);
}

TEST(DiskCompliance, ItsLowerBoundLiesBelowTheKernelEverywhereAndCloseToItsMinimum)
{
  // The bound of a rim's outward bulge: below g at a scan 25 times finer
  // than its own (and between its points), within 0.011 of that scan's
  // minimum; -0.191 near 88 degrees for nu = 0.49 from the opposite
  // support, -0.274 near 65 degrees from the centre.
  for (const double nu : {0.0, 0.3, 0.49})
    for (const KernelFrame frame : {KernelFrame::opposite_support, KernelFrame::centre})
      {
        const DiskCompliance disk{2, nu};
        const double         bound  = disk.lowest_kernel(frame);
        constexpr int        points = 102400;
        double               lowest = INFINITY;
        for (int k = 1; k < points; ++k)
          lowest = std::min(lowest, disk.kernel_and_derivative(2 * M_PI * k / points, frame).value);
        EXPECT_LT(bound, lowest) << "nu " << nu;
        EXPECT_GT(bound, lowest - 0.011) << "nu " << nu;
      }
  const DiskCompliance rubber{1, 0.49};
  EXPECT_NEAR(rubber.lowest_kernel(KernelFrame::opposite_support), -0.191 - 0.01, 2e-3);
  EXPECT_NEAR(rubber.lowest_kernel(KernelFrame::centre), -0.274 - 0.01, 2e-3);
}
