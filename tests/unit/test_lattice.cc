// Lattice builder: touching, not compressed; box sizes; small disks touch
// their four large neighbours; bad settings refused; contact kinds needed.
#include "geometry/crystal.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

namespace
{
  CrystalSettings perfect(int nx, int ny, double R, double r)
  {
    CrystalSettings s;
    s.nx_large     = nx;
    s.ny_large     = ny;
    s.radius_large = R;
    s.radius_small = r;
    s.imperfection = 0;
    return s;
  }

  double gap(const Disk &a, const Disk &b)
  {
    return std::hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius;
  }
} // namespace

class LatticeSizes : public ::testing::TestWithParam<double>
{
};

TEST_P(LatticeSizes, TouchingNotCompressed)
{
  const double  chi = GetParam();
  const Crystal c   = build_crystal(perfect(6, 7, 5.0, 5.0 * chi));
  const double  R = 5.0, r = 5.0 * chi;
  const double  a = std::max(2 * R, std::sqrt(2.0) * (R + r));
  EXPECT_NEAR(c.lattice_constant, a, 1e-12);
  EXPECT_NEAR(c.box.width, 5 * a + 2 * R, 1e-12);
  EXPECT_NEAR(c.box.height, 6 * a + 2 * R, 1e-12);
  ASSERT_EQ(c.disks.size(), 6u * 7u + 5u * 6u);
  for (std::size_t i = 0; i < c.disks.size(); ++i)
    {
      const Disk &d = c.disks[i];
      // Inside the box, touching at most.
      EXPECT_GE(d.x - d.radius, -1e-9);
      EXPECT_LE(d.x + d.radius, c.box.width + 1e-9);
      EXPECT_GE(d.y - d.radius, -1e-9);
      EXPECT_LE(d.y + d.radius, c.box.height + 1e-9);
      int touching_large = 0;
      for (std::size_t j = 0; j < c.disks.size(); ++j)
        if (j != i)
          {
            EXPECT_GT(gap(d, c.disks[j]), -1e-9) << i << " " << j;
            if (d.species == Species::small && c.disks[j].species == Species::large &&
                gap(d, c.disks[j]) < 1e-9)
              ++touching_large;
          }
      if (d.species == Species::small && chi > std::sqrt(2.0) - 1)
        {
          EXPECT_EQ(touching_large, 4) << "small disk " << i;
        }
    }
  // The outer large disks touch the walls.
  double xmin = 1e9, ymax = -1e9;
  for (const Disk &d : c.disks)
    {
      xmin = std::min(xmin, d.x - d.radius);
      ymax = std::max(ymax, d.y + d.radius);
    }
  EXPECT_NEAR(xmin, 0, 1e-12);
  EXPECT_NEAR(ymax, c.box.height, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(SizeRatios, LatticeSizes,
                         ::testing::Values(0.3, std::sqrt(2.0) - 1 + 1e-6, 0.5, 0.53, 0.61, 0.637,
                                           1.0));

TEST(Lattice, Chi053MatchesThesisCrystal)
{
  const Crystal c = build_crystal(perfect(8, 10, 5.1, 2.7));
  EXPECT_EQ(c.disks.size(), 143u);
  EXPECT_EQ(c.count(Species::small), 63u);
  EXPECT_NEAR(c.box.width, 87.42, 0.005);
  EXPECT_NEAR(c.box.height, 109.48, 0.005);
  EXPECT_EQ(contact_kinds_needed(c).size(), 5u);
}

TEST(Lattice, ImperfectionIsSmallAndReproducible)
{
  CrystalSettings s = perfect(4, 4, 5.0, 2.5);
  s.imperfection    = 1e-3;
  const Crystal a = build_crystal(s), b = build_crystal(s);
  const Crystal p       = build_crystal(perfect(4, 4, 5.0, 2.5));
  double        largest = 0;
  for (std::size_t i = 0; i < a.disks.size(); ++i)
    {
      EXPECT_EQ(a.disks[i].x, b.disks[i].x);
      largest = std::max(
          {largest, std::abs(a.disks[i].x - p.disks[i].x), std::abs(a.disks[i].y - p.disks[i].y)});
    }
  EXPECT_GT(largest, 1e-4);
  EXPECT_LE(largest, 5e-3);
  s.seed = 7;
  EXPECT_NE(build_crystal(s).disks[0].x, a.disks[0].x);
}

TEST(Lattice, RefusesBadSettings)
{
  EXPECT_THROW(build_crystal(perfect(0, 3, 5, 2.5)), InputError);
  EXPECT_THROW(build_crystal(perfect(3, 0, 5, 2.5)), InputError);
  EXPECT_THROW(build_crystal(perfect(3, 3, 5, 0)), InputError);
  EXPECT_THROW(build_crystal(perfect(3, 3, 5, 6)), InputError);
  EXPECT_THROW(build_crystal(perfect(3, 3, -5, 2)), InputError);
  try
    {
      build_crystal(perfect(3, 3, 5, 6));
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("chi: = 1.2 (allowed: (0, 1])"), std::string::npos)
          << e.what();
    }
}

TEST(Lattice, ContactKindsOfOneSpeciesCrystal)
{
  // One column: no small disks, so only large-large and large-wall.
  const Crystal c     = build_crystal(perfect(1, 5, 5, 2.5));
  const auto    kinds = contact_kinds_needed(c);
  ASSERT_EQ(kinds.size(), 2u);
  EXPECT_EQ(kinds[0].label(), "rubber:5-rubber:5");
  EXPECT_EQ(kinds[1].label(), "rubber:5-wall");
}
