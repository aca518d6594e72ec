// Periodic domains (geometry/domain.h) for the DEM and the minimiser:
// - the periodic cell grid finds exactly the pairs a brute-force minimum-
//   image search finds, with the same separations, even for periods of one
//   or two cells;
// - a periodic crystal translated by a box length (or by any vector) is the
//   same state: energy, forces and stress unchanged;
// - force = -dE/dx by finite differences for a pair touching through the
//   boundary;
// - a DEM compression of a periodic cell (the period shrinking, positions
//   remapped) keeps its energy balance: work = elastic + kinetic +
//   dissipated, with the box's work from the virial;
// - a periodic 3 x 3 cell and the interior of a 14 x 14 walled crystal have
//   the same contact overlaps and stress at small strain (minimiser).
#include "dem/cell_grid.h"
#include "dem/minimiser.h"
#include "dem_helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>

using namespace softcrystal;
using namespace softcrystal::testing;

namespace
{
  using PairMap = std::map<std::pair<int, int>, std::array<double, 2>>;

  PairMap brute_force(const std::vector<double> &x, const std::vector<double> &y,
                      const std::vector<double> &radius, const double margin,
                      const PeriodicBox &periodic)
  {
    PairMap pairs;
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::size_t j = i + 1; j < x.size(); ++j)
        {
          double dx = x[i] - x[j], dy = y[i] - y[j];
          periodic.minimum_image(dx, dy);
          const double reach = radius[i] + radius[j] + margin;
          if (dx * dx + dy * dy < reach * reach)
            pairs[{int(i), int(j)}] = {dx, dy};
        }
    return pairs;
  }

  Crystal periodic_crystal(const int nx, const int ny, const double imperfection,
                           const double initial_overlap = 0)
  {
    CrystalSettings s;
    s.nx_large        = nx;
    s.ny_large        = ny;
    s.imperfection    = imperfection;
    s.initial_overlap = initial_overlap;
    s.periodic_x = s.periodic_y = true;
    return build_crystal(s);
  }

  double skin_of(const Crystal &crystal) { return 0.1 * crystal.smallest_radius(); }
} // namespace

TEST(PeriodicGrid, FindsThePairsOfABruteForceMinimumImageSearch)
{
  std::mt19937_64                        g(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (const PeriodicBox periodic :
       {PeriodicBox{40, 30, true, true}, PeriodicBox{40, 30, true, false},
        PeriodicBox{40, 30, false, true}, PeriodicBox{7.5, 7, true, true}})
    {
      std::vector<double> x, y, radius;
      for (int i = 0; i < 80; ++i)
        {
          // Unwrapped positions, some a period or two away.
          x.push_back(periodic.lx * (3 * u(g) - 1));
          y.push_back(periodic.ly * (3 * u(g) - 1));
          radius.push_back(0.8 + 0.9 * u(g));
        }
      if (!periodic.x) // a walled direction: positions stay inside
        for (double &v : x)
          v = std::fmod(std::abs(v), periodic.lx);
      if (!periodic.y)
        for (double &v : y)
          v = std::fmod(std::abs(v), periodic.ly);
      const double margin = 0.2;
      PairMap      found;
      for_each_close_pair(
          x, y, radius, margin,
          [&](int i, int j, double dx, double dy, double) {
            EXPECT_TRUE(found.insert({{i, j}, {dx, dy}}).second)
                << "pair " << i << "," << j << " twice";
          },
          periodic);
      const PairMap expected = brute_force(x, y, radius, margin, periodic);
      ASSERT_EQ(found.size(), expected.size()) << "box " << periodic.lx << " x " << periodic.ly;
      for (const auto &[pair, d] : expected)
        {
          ASSERT_EQ(found.count(pair), 1u);
          EXPECT_NEAR(found[pair][0], d[0], 1e-12);
          EXPECT_NEAR(found[pair][1], d[1], 1e-12);
        }
    }
}

TEST(PeriodicDomain, RefusesACellSmallerThanTwiceTheContactReach)
{
  const Crystal crystal = periodic_crystal(1, 1, 0);
  EXPECT_THROW(
      make_em_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), skin_of(crystal)),
      InputError);
  const Crystal cell = periodic_crystal(2, 2, 0);
  EXPECT_NO_THROW(make_em_system(cell, {1.05e-9, 2.15e-9}, published_laws(cell), skin_of(cell)));
}

TEST(PeriodicDem, ACrystalTranslatedByABoxLengthIsTheSameState)
{
  const Crystal crystal = periodic_crystal(3, 2, 2e-3, 0.05);
  const LawSet  laws    = published_laws(crystal);
  const auto    state   = [&](const double shift_x, const double shift_y) {
    DemSystem system = make_em_system(crystal, {1.05e-9, 2.15e-9}, laws, skin_of(crystal));
    for (std::size_t i = 0; i < system.particles().size(); ++i)
      {
        system.particles().x[i] += shift_x;
        system.particles().y[i] += shift_y;
      }
    system.measure();
    return system;
  };
  const DemSystem reference = state(0, 0);
  ASSERT_GT(reference.summary().contacts, 20);
  ASSERT_GT(reference.elastic_energy(), 0);
  const double lx = crystal.box.width, ly = crystal.box.height;
  for (const auto &[sx, sy] :
       {std::pair{lx, 0.0}, std::pair{0.0, -ly}, std::pair{2 * lx, 3 * ly}, std::pair{3.7, -1.2}})
    {
      SCOPED_TRACE("shift " + std::to_string(sx) + ", " + std::to_string(sy));
      const DemSystem moved = state(sx, sy);
      EXPECT_EQ(moved.summary().contacts, reference.summary().contacts);
      EXPECT_NEAR(moved.elastic_energy(), reference.elastic_energy(),
                  1e-10 * reference.elastic_energy());
      double largest = 0;
      for (const double f : reference.particles().fx)
        largest = std::max(largest, std::abs(f));
      for (std::size_t i = 0; i < reference.particles().size(); ++i)
        {
          EXPECT_NEAR(moved.particles().fx[i], reference.particles().fx[i], 1e-9 * largest);
          EXPECT_NEAR(moved.particles().fy[i], reference.particles().fy[i], 1e-9 * largest);
        }
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(moved.micro_stress()[k], reference.micro_stress()[k],
                    1e-9 * std::abs(reference.micro_stress()[1]));
      EXPECT_NEAR(moved.pair_fraction(), reference.pair_fraction(), 1e-12);
    }
}

TEST(PeriodicDem, ForceIsMinusTheEnergyGradientThroughTheBoundary)
{
  // Two disks touching through the x boundary of a 12 x 12 cell.
  const PowerLawContact law(0.5, 0.2, 1.5);
  Particles             p      = disks({{0.4, 5, 1.0}, {11.1, 5.3, 1.2}});
  Domain                domain = Domain::periodic_box({12, 12}, true, true);
  DemSystem             system(p, domain, uniform_laws(law), ForceSettings{0, 0, 0, 0}, 0.2);
  const auto            energy = [&](const double x0) {
    system.particles().x[0]  = x0;
    system.particles().vx[0] = 0;
    return system.measure().elastic_energy;
  };
  const double x0 = 0.4, h = 1e-6;
  const double dE = (energy(x0 + h) - energy(x0 - h)) / (2 * h);
  energy(x0);
  ASSERT_GT(system.summary().contacts, 0) << "the pair touches through the boundary";
  EXPECT_NEAR(system.particles().fx[0], -dE, 1e-6 * std::abs(dE));
  EXPECT_GT(system.particles().fx[0], 0) << "pushed away from its image partner at x - 12";
  EXPECT_NEAR(system.particles().fx[0] + system.particles().fx[1], 0, 1e-12);
}

TEST(PeriodicDem, CompressingThePeriodKeepsTheEnergyBalance)
{
  const Crystal   crystal = periodic_crystal(2, 2, 1e-3);
  LoadingSettings loading;
  loading.wall_speed = 20;
  loading.max_strain = 0.06;
  loading.unload     = true;
  DemSettings settings;
  settings.output_interval = 0.002;
  ContactSettings contact;
  DemSystem       system =
      make_dem_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), contact, settings);
  const double        ly0 = system.walls().gap();
  std::vector<DemRow> rows;
  DemObserver         observer;
  observer.row = [&](DemRow &r, const DemSystem &) { rows.push_back(r); };
  ASSERT_NO_THROW(run_compression(system, loading, settings, observer));
  ASSERT_GT(rows.size(), 50u);
  double peak = 0, largest_work = 0;
  for (const DemRow &r : rows)
    {
      peak         = std::max(peak, r.stress_kPa);
      largest_work = std::max(largest_work, r.work_J);
      // Nominal and micromechanical stress are the same quantity here.
      EXPECT_NEAR(r.stress_kPa, r.stress_micro_kPa, 1e-9 * std::max(1.0, std::abs(r.stress_kPa)));
    }
  EXPECT_GT(peak, 0.5) << "the cell was compressed";
  EXPECT_GT(largest_work, 0);
  const DemRow &last = rows.back();
  EXPECT_NEAR(last.strain, 0, 1e-9);
  EXPECT_NEAR(system.walls().gap(), ly0, 1e-9 * ly0) << "the period came back";
  for (const DemRow &r : rows)
    EXPECT_NEAR(r.work_J, r.elastic_J + r.kinetic_J + r.dissipated_J, 5e-3 * largest_work)
        << "at strain " << r.strain;
}

TEST(PeriodicCell, MatchesTheInteriorOfALargeWalledCrystalAtSmallStrain)
{
  // A crystal whose contact network is rigid at small strain: chi = sqrt 2 - 1,
  // so that every large-large (along x and y) and large-small (diagonal)
  // contact touches at zero strain and each square is cut into four
  // triangles.  (At chi = 0.53 the large-small network is a mechanism, and
  // a walled crystal starts its pattern at once: no homogeneous interior to
  // compare with.)  One law for every contact, frictionless, quasi-static.
  // The walled 14 x 14 crystal goes to 1 % nominal strain; its interior
  // (centres more than 4 lattice constants from every wall) is measured:
  // its strains from the spacings of its large disks, its mean overlap per
  // contact family and its stress (branch x force of each family's mean
  // contact, over the unit cell holding one of each axis pair and four
  // large-small pairs).  The periodic 2 x 2 cell is deformed
  // to those strains and relaxed (3 x 3: at a = 2R a 2 x 2 period is shorter
  // than twice the contact reach, the minimum-image rule's limit).  Tolerance: 1 % on the overlaps and the
  // stress, of the larger stress component for the smaller one.
  const PowerLawContact law(2.0, 1.0, 1.5);
  MinimiserSettings     settings;
  settings.tolerance   = 1e-9;
  const int     n      = 14;
  const Crystal walled = homogeneous_crystal(n, false);
  const double  a      = walled.lattice_constant;
  DemSystem    big = make_em_system(walled, {1.05e-9, 2.15e-9}, uniform_laws(law), skin_of(walled));
  const double gap0 = big.walls().gap();
  for (int k = 0; k < 4; ++k)
    {
      big.move_driven_wall(0.0025 * gap0);
      ASSERT_TRUE(minimise(big, settings).converged);
    }
  big.measure();

  /// Mean overlaps of the large-large pairs along y, along x and of the
  /// large-small pairs, and sum branch x force (xx, yy) of the contacts
  /// among `counted` particles.
  struct Measure
  {
    std::array<double, 3> overlap{}, sxx{}, syy{}; ///< means per contact of each family
    std::array<int, 3>    count{};
    /// Stress from the families' means: a unit cell a_x by a_y holds one
    /// large-large pair along each axis and four large-small pairs.
    std::array<double, 2> stress(const double cell_area) const
    {
      return {(sxx[0] + sxx[1] + 4 * sxx[2]) / cell_area,
              (syy[0] + syy[1] + 4 * syy[2]) / cell_area};
    }
  };
  const auto measure = [&](const DemSystem &system, const std::function<bool(int)> &counted) {
    const Particles &p = system.particles();
    Measure          m;
    for (int i = 0; i < int(p.size()); ++i)
      for (int j = i + 1; j < int(p.size()); ++j)
        {
          if (!counted(i) || !counted(j))
            continue;
          double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
          system.walls().periodic.minimum_image(dx, dy);
          const double dist = std::hypot(dx, dy), d = p.radius[i] + p.radius[j] - dist;
          if (d <= 0)
            continue;
          const int family = p.species[i] != p.species[j] ? 2 : std::abs(dy) > std::abs(dx) ? 0 : 1;
          m.overlap[family] += d;
          ++m.count[family];
          const double f = law.force(d);
          m.sxx[family] += f * dx * dx / dist;
          m.syy[family] += f * dy * dy / dist;
        }
    for (int k = 0; k < 3; ++k)
      {
        const int count = std::max(1, m.count[k]);
        m.overlap[k] /= count;
        m.sxx[k] /= count;
        m.syy[k] /= count;
      }
    return m;
  };
  const auto extent   = big.walls().extent();
  const auto interior = [&](const int i) {
    const Particles &p = big.particles();
    return p.x[i] - extent[0] > 4 * a && extent[1] - p.x[i] > 4 * a && p.y[i] - extent[2] > 4 * a &&
           extent[3] - p.y[i] > 4 * a;
  };
  const Measure inside = measure(big, interior);
  // Strains from the spacings of interior large disks (index i + n j).
  double           dy_sum = 0, dx_sum = 0;
  int              dy_count = 0, dx_count = 0;
  const Particles &p = big.particles();
  for (int i = 0; i < n * n; ++i)
    {
      if (i + n < n * n && interior(i) && interior(i + n))
        dy_sum += p.y[i + n] - p.y[i], ++dy_count;
      if ((i + 1) % n != 0 && interior(i) && interior(i + 1))
        dx_sum += p.x[i + 1] - p.x[i], ++dx_count;
    }
  ASSERT_GT(dy_count, 20);
  ASSERT_GT(inside.count[2], 40);
  const double strain_y = 1 - dy_sum / dy_count / a, strain_x = 1 - dx_sum / dx_count / a;
  ASSERT_GT(strain_y, 0.005);
  ASSERT_LT(std::abs(strain_x), 0.5 * strain_y);
  const std::array<double, 2> stress_in =
      inside.stress(a * a * (1 - strain_x) * (1 - strain_y) * walled.thickness);

  const Crystal cell_crystal = homogeneous_crystal(3, true);
  DemSystem     cell =
      make_em_system(cell_crystal, {1.05e-9, 2.15e-9}, uniform_laws(law), skin_of(cell_crystal));
  cell.deform_periodic(1 - strain_x, 1 - strain_y);
  ASSERT_TRUE(minimise(cell, settings).converged);
  cell.measure();
  const Measure periodic = measure(cell, [](int) { return true; });
  EXPECT_EQ(periodic.count[2], 36) << "four large-small contacts per small disk";
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(periodic.overlap[k], inside.overlap[k], 0.01 * inside.overlap[2]) << "family " << k;
  const auto stress = cell.micro_stress(); // MPa, compressive positive
  EXPECT_NEAR(stress[1], stress_in[1], 0.01 * stress[1]);
  EXPECT_NEAR(stress[0], stress_in[0], 0.01 * stress[1]);
  const double cell_area = cell.walls().gap() * cell.walls().width() * cell_crystal.thickness;
  EXPECT_NEAR(periodic.stress(cell_area / 9)[1], stress[1], 1e-6 * stress[1])
      << "the DEM's virial of the cell is its contacts' (nine unit cells)";
  EXPECT_EQ(cell.pair_fraction(), 0);
}
