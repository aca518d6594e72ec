// Neo-Hookean material of the FE stages: stress-free reference and rigid
// rotations, homogeneous uniaxial (against the scalar root-solve of
// fit/uniaxial_neo_hookean.h), equibiaxial and simple shear, the tangent
// against finite differences of the stress in both plane modes, and the
// incompressible limit.
#include "fem/neo_hookean.h"
#include "fit/uniaxial_neo_hookean.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

namespace
{
  const double c1 = 0.0609, K = 6.05; // rubber [MPa]

  Tensor<2, 2> tensor(double a, double b, double c, double d)
  {
    Tensor<2, 2> F;
    F[0][0] = a;
    F[0][1] = b;
    F[1][0] = c;
    F[1][1] = d;
    return F;
  }
} // namespace

class BothPlanes : public ::testing::TestWithParam<Plane>
{
};

TEST_P(BothPlanes, ReferenceAndRotationsAreStressFree)
{
  const NeoHookean material(c1, K, GetParam());
  for (const double angle : {0.0, 0.3, 1.2, 3.0})
    {
      const auto r = material.response(
          tensor(std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle)));
      for (unsigned i = 0; i < 3; ++i)
        for (unsigned j = 0; j < 3; ++j)
          EXPECT_NEAR(r.cauchy[i][j], 0, 1e-14) << angle;
      EXPECT_NEAR(r.lambda3, 1, 1e-12);
      EXPECT_NEAR(r.energy, 0, 1e-15);
    }
}

TEST_P(BothPlanes, TangentMatchesFiniteDifferencesOfTheStress)
{
  const NeoHookean   material(c1, K, GetParam());
  const Tensor<2, 2> F = tensor(0.83, 0.21, -0.12, 1.07);
  const auto         r = material.response(F);
  const double       h = 1e-7;
  for (unsigned k = 0; k < 2; ++k)
    for (unsigned l = 0; l < 2; ++l)
      {
        Tensor<2, 2> up = F, down = F;
        up[k][l] += h;
        down[k][l] -= h;
        const auto pu = material.response(up, r.lambda3).piola;
        const auto pd = material.response(down, r.lambda3).piola;
        for (unsigned i = 0; i < 2; ++i)
          for (unsigned j = 0; j < 2; ++j)
            {
              const double fd = (pu[i][j] - pd[i][j]) / (2 * h);
              EXPECT_NEAR(r.tangent[i][j][k][l], fd, 1e-6 * std::abs(r.tangent[i][j][k][l]) + 1e-9)
                  << i << j << k << l;
            }
      }
}

TEST(NeoHookeanPlaneStrain, SimpleShearStressIsTwoC1Gamma)
{
  // J = 1 in plane-strain simple shear: sigma_12 = 2 c1 gamma exactly.
  const NeoHookean material(c1, K, Plane::strain);
  for (const double gamma : {0.01, 0.2, 0.5})
    {
      const auto r = material.response(tensor(1, gamma, 0, 1));
      EXPECT_NEAR(r.cauchy[0][1], 2 * c1 * gamma, 1e-12);
      EXPECT_NEAR(r.J, 1, 1e-12);
    }
}

TEST(NeoHookeanPlaneStress, SimpleShearMatchesScalarRootSolve)
{
  // F = [[1, g, 0], [0, 1, 0], [0, 0, l3]], J = l3: sigma33(l3) = 0 by
  // bisection, then sigma12 = 2 c1 J^(-5/3) g.
  const NeoHookean material(c1, K, Plane::stress);
  for (const double gamma : {0.2, 0.5})
    {
      const auto sigma33 = [&](double l3) {
        const double J = l3;
        return 2 * c1 * std::pow(J, -5.0 / 3.0) * (l3 * l3 - (2 + gamma * gamma + l3 * l3) / 3) +
               K * (J - 1);
      };
      double lo = 0.5, hi = 2;
      for (int k = 0; k < 200; ++k)
        (sigma33(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
      const double l3 = 0.5 * (lo + hi);
      const auto   r  = material.response(tensor(1, gamma, 0, 1));
      EXPECT_NEAR(r.lambda3, l3, 1e-10);
      EXPECT_NEAR(r.cauchy[2][2], 0, 1e-12);
      EXPECT_NEAR(r.cauchy[0][1], 2 * c1 * std::pow(l3, -5.0 / 3.0) * gamma, 1e-10);
    }
}

INSTANTIATE_TEST_SUITE_P(Planes, BothPlanes, ::testing::Values(Plane::stress, Plane::strain),
                         [](const auto &info) { return to_string(info.param); });

TEST(NeoHookeanPlaneStress, UniaxialMatchesScalarRootSolve)
{
  const NeoHookean material(c1, K, Plane::stress);
  for (const double lambda : {0.75, 0.9, 1.1, 1.3})
    {
      const UniaxialState exact = uniaxial_stress_state(c1, K, lambda);
      // In-plane lateral stretch = lambda3 by symmetry; sigma22 = sigma33 = 0.
      const auto r = material.response(tensor(lambda, 0, 0, exact.lateral_stretch));
      EXPECT_NEAR(r.lambda3, exact.lateral_stretch, 1e-10);
      EXPECT_NEAR(r.cauchy[1][1], 0, 1e-12);
      EXPECT_NEAR(r.cauchy[2][2], 0, 1e-12);
      EXPECT_NEAR(r.cauchy[0][0], exact.cauchy_stress, 1e-10 * std::abs(exact.cauchy_stress));
      EXPECT_NEAR(r.piola[0][0], exact.nominal_stress, 1e-10 * std::abs(exact.nominal_stress));
    }
}

TEST(NeoHookeanPlaneStress, EquibiaxialOutOfPlaneStretchSolvesSigma33)
{
  const NeoHookean material(c1, K, Plane::stress);
  for (const double lambda : {0.9, 1.15})
    {
      // Scalar root-solve of sigma33(l3) = 0 for F = diag(lambda, lambda, l3).
      const auto sigma33 = [&](double l3) {
        const double J     = lambda * lambda * l3;
        const double dev33 = std::pow(J, -2.0 / 3.0) * (2 * l3 * l3 - 2 * lambda * lambda) / 3;
        return 2 * c1 / J * dev33 + K * (J - 1);
      };
      double lo = 0.2, hi = 5;
      for (int k = 0; k < 200; ++k)
        (sigma33(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
      const auto r = material.response(tensor(lambda, 0, 0, lambda));
      EXPECT_NEAR(r.lambda3, 0.5 * (lo + hi), 1e-10);
      EXPECT_NEAR(r.cauchy[2][2], 0, 1e-12);
      EXPECT_NEAR(r.cauchy[0][0], r.cauchy[1][1], 1e-12);
    }
}

TEST(NeoHookeanPlaneStrain, UniaxialStrainHasOutOfPlaneStress)
{
  const NeoHookean material(c1, K, Plane::strain);
  const auto       r = material.response(tensor(0.9, 0, 0, 1));
  EXPECT_EQ(r.lambda3, 1.0);
  const double J = 0.9;
  // sigma = 2 c1 / J dev(Bbar) + K (J - 1) I with Bbar = J^-2/3 diag(0.81, 1, 1).
  const double bbar = std::pow(J, -2.0 / 3.0), mean = bbar * (0.81 + 2) / 3;
  EXPECT_NEAR(r.cauchy[0][0], 2 * c1 / J * (bbar * 0.81 - mean) + K * (J - 1), 1e-12);
  EXPECT_NEAR(r.cauchy[2][2], 2 * c1 / J * (bbar - mean) + K * (J - 1), 1e-12);
}

TEST(NeoHookean, IncompressibleLimitOfUniaxialStress)
{
  for (const double lambda : {0.75, 0.9})
    {
      const NeoHookean material(c1, 1e6 * c1, Plane::stress);
      const double     lateral        = 1 / std::sqrt(lambda);
      const auto       r              = material.response(tensor(lambda, 0, 0, lateral), lateral);
      const double     incompressible = 2 * c1 * (lambda - 1 / (lambda * lambda));
      EXPECT_NEAR(r.piola[0][0], incompressible, 1e-4 * std::abs(incompressible));
    }
}

TEST(NeoHookean, InvertedPointIsReportedNotReturnedAsNaN)
{
  const NeoHookean material(c1, K, Plane::strain);
  EXPECT_THROW(material.response(tensor(-0.5, 0, 0, 1)), NumericalError);
  EXPECT_THROW(NeoHookean(-1, K, Plane::stress), InputError);
}
