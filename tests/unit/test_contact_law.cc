// Verification of the contact law value type (fit/contact_law.h):
// force = dE/dd and stiffness = df/dd by central finite differences for every
// row of the shipped published table; exact zero for d <= 0; continuity at 0;
// parameter validation.
#include "fit/contact_law.h"
#include "fit/contact_table.h"
#include "test_paths.h"

#include <gtest/gtest.h>

using namespace softcrystal;

namespace
{
  std::vector<PowerLawContact> published_laws()
  {
    std::vector<PowerLawContact> laws;
    const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
    for (const auto &row : table.rows())
      laws.push_back(row.law);
    return laws;
  }
} // namespace

TEST(ContactLaw, ForceIsEnergyDerivativeForEveryPublishedRow)
{
  const auto laws = published_laws();
  ASSERT_EQ(laws.size(), 5u);
  for (const auto &law : laws)
    for (const double d : {1e-3, 0.01, 0.1, 0.5, 1.0, 2.0})
      {
        const double h  = 1e-6 * d;
        const double fd = (law.energy(d + h) - law.energy(d - h)) / (2 * h);
        EXPECT_NEAR(law.force(d), fd, 1e-6 * law.force(d)) << "d=" << d;
        const double kd = (law.force(d + h) - law.force(d - h)) / (2 * h);
        EXPECT_NEAR(law.stiffness(d), kd, 1e-6 * law.stiffness(d));
        const auto both = law.force_and_stiffness(d);
        EXPECT_DOUBLE_EQ(both.force, law.force(d));
        EXPECT_DOUBLE_EQ(both.stiffness, law.stiffness(d));
      }
}

TEST(ContactLaw, ZeroWithoutOverlapAndContinuousAtContact)
{
  for (const auto &law : published_laws())
    {
      for (const double d : {0.0, -1e-12, -1.0})
        {
          EXPECT_EQ(law.energy(d), 0.0);
          EXPECT_EQ(law.force(d), 0.0);
          EXPECT_EQ(law.stiffness(d), 0.0);
        }
      // Continuity: f and phi go to 0 as d -> 0+; kn -> k1 (alpha > 1).
      EXPECT_LT(law.force(1e-12), 1e-8);
      EXPECT_LT(law.energy(1e-12), 1e-18);
      EXPECT_NEAR(law.stiffness(1e-12), law.k1(), 1e-9 * law.k1() + 1e-12);
    }
}

TEST(ContactLaw, LinearLawHasExactValues)
{
  const PowerLawContact linear(2.0, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(linear.force(0.5), 1.0);
  EXPECT_DOUBLE_EQ(linear.energy(0.5), 0.25);
  EXPECT_DOUBLE_EQ(linear.stiffness(0.5), 2.0);
}

TEST(ContactLaw, RefusesBadParametersWithNameAndValue)
{
  const auto message = [](double k1, double k2, double alpha) {
    try
      {
        PowerLawContact law(k1, k2, alpha);
      }
    catch (const InputError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  EXPECT_NE(message(-1, 1, 2).find("k1 = -1"), std::string::npos);
  EXPECT_NE(message(1, -2, 2).find("k2 = -2"), std::string::npos);
  EXPECT_NE(message(1, 1, 0.5).find("alpha = 0.5"), std::string::npos);
  EXPECT_NE(message(1, 1, 0.5).find("allowed: >= 1"), std::string::npos);
  EXPECT_NE(message(std::nan(""), 1, 2).find("k1 = nan"), std::string::npos);
  EXPECT_NE(message(1, INFINITY, 2).find("k2 = inf"), std::string::npos);
  EXPECT_EQ(message(1, 1, 1), "accepted");
}

TEST(ContactLaw, OnsetStiffnessIsTheLimitAtZeroOverlap)
{
  const PowerLawContact power(2.0, 3.0, 2.5), linear(2.0, 3.0, 1.0);
  EXPECT_DOUBLE_EQ(power.onset_stiffness(), 2.0);
  EXPECT_NEAR(power.stiffness(1e-12), power.onset_stiffness(), 1e-9);
  EXPECT_DOUBLE_EQ(linear.onset_stiffness(), 5.0);
  EXPECT_NEAR(linear.stiffness(1e-12), linear.onset_stiffness(), 1e-12);
}
