// Structure analyses: Voronoi shape factors of exact lattices, pair
// fraction, stress drops, reversibility, histogram normalisation.
#include "dem/analysis.h"
#include "dem/voronoi.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

TEST(ShapeFactor, RegularPolygonsByHand)
{
  const auto regular = [](int sides) {
    Polygon p;
    for (int k = 0; k < sides; ++k)
      p.push_back({std::cos(2 * M_PI * k / sides), std::sin(2 * M_PI * k / sides)});
    return p;
  };
  EXPECT_NEAR(shape_factor(regular(4)), 4 / M_PI, 1e-12);                    // 1.273
  EXPECT_NEAR(shape_factor(regular(5)), 1.1563, 1e-4);                       // regular pentagon
  EXPECT_NEAR(shape_factor(regular(6)), 6 / (M_PI * std::sqrt(3.0)), 1e-12); // 1.103
  EXPECT_NEAR(shape_factor(regular(2000)), 1.0, 1e-5);                       // circle
}

TEST(Voronoi, SquareLatticeInteriorCellsAreSquares)
{
  Configuration c;
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 6; ++i)
      {
        c.x.push_back(1 + 2 * i);
        c.y.push_back(1 + 2 * j);
        c.radius.push_back(1);
        c.species.push_back(0);
      }
  const auto s = shape_factors(c, {0, 12, 0, 14});
  // Every cell of a square lattice in this box is a square, but only the
  // 4 x 5 inner ones are not clipped by the box.
  EXPECT_EQ(s.zeta.size(), 20u);
  for (const double z : s.zeta)
    EXPECT_NEAR(z, 4 / M_PI, 1e-9);
  EXPECT_EQ(shape_factors(c, {0, 12, 0, 14}, false).zeta.size(), 42u);
}

TEST(Voronoi, HexagonalLatticeInteriorCellsAreHexagons)
{
  Configuration c;
  const double  h = std::sqrt(3.0) / 2;
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i)
      {
        c.x.push_back(2 + i + 0.5 * (j % 2));
        c.y.push_back(2 + h * j);
        c.radius.push_back(0.5);
        c.species.push_back(j % 2);
      }
  // The zig-zag edge of a finite hexagonal patch leaves closed but
  // irregular cells that the box does not clip: test the cells whose six
  // neighbours all exist.
  const auto cells   = voronoi_cells(c.x, c.y, {0, 13, 0, 4 + 8 * h});
  int        checked = 0;
  for (int j = 1; j < 8; ++j)
    for (int i = 1; i < 8; ++i)
      {
        const auto &cell = cells[j * 9 + i];
        EXPECT_TRUE(cell.interior);
        EXPECT_NEAR(cell.shape_factor, 6 / (M_PI * std::sqrt(3.0)), 1e-9) << i << " " << j;
        ++checked;
      }
  EXPECT_EQ(checked, 49);
}

TEST(Analysis, PairFractionCountsTouchingSmallDisks)
{
  Configuration c;
  // Two small disks touching, one alone, one large next to the lone one.
  c.x       = {0, 2.0, 10, 12.5};
  c.y       = {0, 0, 0, 0};
  c.radius  = {1, 1, 1, 1.5};
  c.species = {1, 1, 1, 0};
  EXPECT_NEAR(pair_fraction(c), 2.0 / 3.0, 1e-12);
  c.x[1] = 2.04; // gap 0.04 r: still within the 5 % tolerance
  EXPECT_NEAR(pair_fraction(c), 2.0 / 3.0, 1e-12);
  c.x[1] = 2.1; // gap 0.1 r: apart
  EXPECT_EQ(pair_fraction(c), 0.0);
}

TEST(Analysis, StressDropsAndReversibility)
{
  EXPECT_EQ(count_stress_drops({0, 1, 2, 3, 2.5, 3, 4, 3.95, 5}), 1); // 1.25 % is no drop
  EXPECT_EQ(count_stress_drops({0, 1, 2, 3, 2.5, 3, 4, 3.9, 5}), 2);
  EXPECT_EQ(count_stress_drops({0, 1, 2, 3, 4}), 0);
  Configuration a{{0, 1}, {0, 0}, {1, 1}, {0, 0}, {}}, b{{0, 1}, {0.3, 0.4}, {1, 1}, {0, 0}, {}};
  EXPECT_NEAR(rms_displacement(a, b, 2.0), std::sqrt((0.09 + 0.16) / 2) / 2, 1e-12);
}

TEST(Analysis, HistogramIsAProbabilityDensity)
{
  const auto [centres, density] = histogram({1.0, 1.1, 1.1, 1.25}, 1.0, 1.3, 30);
  double integral               = 0;
  for (const double d : density)
    integral += d * 0.01;
  EXPECT_NEAR(integral, 1.0, 1e-12);
  EXPECT_NEAR(centres.front(), 1.005, 1e-12);
}
