// Verification of the lattice dynamics (bands/): analytic chains, the
// undeformed crystal at Gamma, Hermiticity, zero-frequency translations,
// zone folding, the Brillouin zone's path, and the primitive-cell search.
//
// - a monatomic chain: w(k) = 2 sqrt(k/m) |sin(k d / 2)|;
// - a diatomic chain (masses m1 > m2): one complete gap between
//   sqrt(2k/m1) and sqrt(2k/m2);
// - the undeformed bidisperse crystal at Gamma: three zero modes (two
//   translations and the counter-rotating gear mode), then
//   sqrt(8 k_t (1/m_r + 1/m_p)) and a double sqrt(2 (k_n + k_t)(1/m_r + 1/m_p));
// - K(k) Hermitian; a rigid translation has zero frequency at Gamma;
// - the frequencies of a 2 x 2 supercell at k are those of its primitive
//   cell at k + G/2 for the four G/2 of the supercell's zone (folding), so
//   both have the same complete gaps.
#include "bands/band_structure.h"
#include "bands/primitive_cell.h"
#include "dem/disk_compliance.h"
#include "dem/minimiser.h"
#include "dem_helpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace softcrystal;
using softcrystal::testing::homogeneous_crystal;
using softcrystal::testing::uniform_laws;

namespace
{
  CellParticle particle(double x, double y, double radius, double mass, int species = 0)
  {
    CellParticle p;
    p.position = {x, y};
    p.radius   = radius;
    p.mass     = mass;
    p.inertia  = mass * radius * radius / 2;
    p.species  = species;
    return p;
  }

  /// Laws per species pair: 0-0, 0-1, 1-1.
  LawSet species_laws(const PowerLawContact &large_large, const PowerLawContact &large_small,
                      const PowerLawContact &small_small)
  {
    LawSet laws   = uniform_laws(large_large);
    laws.laws     = {large_large, large_small, small_small};
    laws.labels   = {"ll", "ls", "ss"};
    laws.sources  = {"test", "test", "test"};
    laws.pair_law = {{{0, 1}, {1, 2}}};
    return laws;
  }

  // The thesis's ch. 6 crystal: rubber R = 5, PTFE r = 2.5, 9 mm thick.
  constexpr double R = 5, r = 2.5, thickness = 9;
  const double     a      = std::sqrt(2.0) * (R + r);
  const double     mass_r = 1.05e-9 * M_PI * R * R * thickness;
  const double     mass_p = 2.15e-9 * M_PI * r * r * thickness;
  const LawSet     ch6_laws =
      species_laws(PowerLawContact(1.3459, 0.1264, 2.9793), PowerLawContact(2.5197, 0.2217, 3.3028),
                   PowerLawContact(3468, 1706.9, 2.8147));

  UnitCell undeformed_cell()
  {
    UnitCell cell;
    cell.lattice   = a * Eigen::Matrix2d::Identity();
    cell.particles = {particle(0, 0, R, mass_r, 0), particle(a / 2, a / 2, r, mass_p, 1)};
    return cell;
  }

  /// The undeformed cell squeezed in y by `scale` (its contacts overlapping).
  UnitCell compressed_cell(const double scale, const SpringSettings &springs)
  {
    UnitCell cell = undeformed_cell();
    cell.lattice(1, 1) *= scale;
    cell.particles[1].position[1] *= scale;
    cell.particles[1].position[0] += 0.3; // no mirror symmetry left
    find_contacts(cell, ch6_laws, springs);
    return cell;
  }

  UnitCell supercell(const UnitCell &cell, const int n)
  {
    UnitCell big;
    big.lattice = n * cell.lattice;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (CellParticle p : cell.particles)
          {
            p.position += cell.lattice * Eigen::Vector2d(i, j);
            big.particles.push_back(p);
          }
    return big;
  }

  /// The undeformed crystal's modes at Gamma for normal and tangential
  /// springs kn, kt of each large-small contact: three rigid translations
  /// (zero), the rotations sqrt(8 kt / m*) and the optical pair
  /// sqrt(2 (kn + kt) / m*), 1/m* = 1/m_R + 1/m_r.
  void expect_gamma_modes(const UnitCell &cell, const double kn, const double kt)
  {
    const double          inverse = 1 / mass_r + 1 / mass_p;
    const Eigen::VectorXd w       = angular_frequencies(cell, {0, 0}, false);
    const double          top     = std::sqrt(2 * (kn + kt) * inverse);
    for (int i = 0; i < 3; ++i)
      EXPECT_LT(w[i], 1e-6 * top) << i;
    EXPECT_NEAR(w[3], std::sqrt(8 * kt * inverse), 1e-9 * top);
    EXPECT_NEAR(w[4], top, 1e-9 * top);
    EXPECT_NEAR(w[5], top, 1e-9 * top);
  }
} // namespace

TEST(Bands, MonatomicChainFollowsTheSineLaw)
{
  const double k = 3.0, m = 2e-6, radius = 1;
  UnitCell     cell;
  cell.lattice << 2 * radius, 0, 0, 20 * radius;
  cell.particles = {particle(0, 0, radius, m)};
  find_contacts(cell, uniform_laws(PowerLawContact(k, 0, 2)), {0.0, 1e-9, false});
  ASSERT_EQ(cell.contacts.size(), 1u); // itself through its own periodic image
  for (const double q : {0.1, 0.7, 1.3, M_PI / 2})
    {
      const Eigen::VectorXd w = angular_frequencies(cell, {q, 0}, false);
      EXPECT_NEAR(w.maxCoeff(), 2 * std::sqrt(k / m) * std::abs(std::sin(q * radius)),
                  1e-9 * std::sqrt(k / m));
    }
}

TEST(Bands, DiatomicChainHasItsGapBetweenTheTwoMassFrequencies)
{
  const double k = 5.0, heavy = 4e-6, light = 1e-6, r1 = 1.5, r2 = 1.0;
  UnitCell     cell;
  cell.lattice << 2 * (r1 + r2), 0, 0, 30;
  cell.particles = {particle(0, 0, r1, heavy, 0), particle(r1 + r2, 0, r2, light, 1)};
  const PowerLawContact spring(k, 0, 2);
  BandSettings          settings;
  settings.springs = {0.0, 1e-9, false};
  find_contacts(cell, species_laws(spring, spring, spring), settings.springs);
  ASSERT_EQ(cell.contacts.size(), 2u);
  const BandStructure  bands = band_structure(cell, settings);
  std::vector<BandGap> gaps;
  for (const BandGap &g : bands.gaps)
    if (!g.touching)
      gaps.push_back(g);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_NEAR(gaps[0].lower * 2 * M_PI, std::sqrt(2 * k / heavy), 1e-9 * std::sqrt(k / light));
  EXPECT_NEAR(gaps[0].upper * 2 * M_PI, std::sqrt(2 * k / light), 1e-9 * std::sqrt(k / light));
}

TEST(Bands, UndeformedCrystalAtGammaHasTheAnalyticModes)
{
  UnitCell             cell = undeformed_cell();
  const SpringSettings springs{0.1481, 1e-6, false};
  find_contacts(cell, ch6_laws, springs);
  ASSERT_EQ(cell.contacts.size(), 4u); // each large disk touches four small ones; 2R < a
  const double kn = 2.5197;
  expect_gamma_modes(cell, kn, 0.1481 * kn);
}

TEST(Bands, StiffnessIsHermitianAndTranslationsAreFreeAtGamma)
{
  std::mt19937                           g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool prestress : {false, true})
    {
      const UnitCell cell = compressed_cell(0.9, {0.1481, 1e-6, prestress});
      ASSERT_GT(cell.contacts.size(), 4u);
      for (int trial = 0; trial < 5; ++trial)
        {
          const Eigen::Vector2d  k(u(g), u(g));
          const Eigen::MatrixXcd K = bloch_stiffness(cell, k, prestress);
          EXPECT_LE((K - K.adjoint()).norm(), 1e-13 * K.norm());
        }
      const Eigen::MatrixXcd K0 = bloch_stiffness(cell, {0, 0}, prestress);
      for (const Eigen::Vector2d &direction : {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)})
        {
          Eigen::VectorXcd translation = Eigen::VectorXcd::Zero(cell.dofs());
          for (std::size_t p = 0; p < cell.particles.size(); ++p)
            {
              translation[3 * p]     = direction[0];
              translation[3 * p + 1] = direction[1];
            }
          EXPECT_LE((K0 * translation).norm(), 1e-12 * K0.norm());
        }
      const Eigen::VectorXd w = angular_frequencies(cell, {0, 0}, false);
      EXPECT_LT(w[0], 1e-6 * w.maxCoeff());
      EXPECT_LT(w[1], 1e-6 * w.maxCoeff());
    }
}

TEST(Bands, SupercellFoldsThePrimitiveBands)
{
  const SpringSettings springs{0.1481, 1e-6, false};
  const UnitCell       cell = compressed_cell(0.85, springs);
  UnitCell             big  = supercell(cell, 2);
  find_contacts(big, ch6_laws, springs);
  EXPECT_EQ(big.contacts.size(), 4 * cell.contacts.size());
  const Eigen::Matrix2d b = cell.reciprocal();
  for (const Eigen::Vector2d &k : {Eigen::Vector2d(0.05, -0.11), Eigen::Vector2d(0.2, 0.03)})
    {
      std::vector<double> folded;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          {
            const Eigen::VectorXd w =
                angular_frequencies(cell, k + 0.5 * (i * b.col(0) + j * b.col(1)), false);
            folded.insert(folded.end(), w.data(), w.data() + w.size());
          }
      std::sort(folded.begin(), folded.end());
      const Eigen::VectorXd w = angular_frequencies(big, k, false);
      ASSERT_EQ(std::size_t(w.size()), folded.size());
      for (std::size_t i = 0; i < folded.size(); ++i)
        EXPECT_NEAR(w[i], folded[i], 1e-8 * folded.back()) << i;
    }
  BandSettings settings;
  settings.springs                = springs;
  settings.grid                   = 16;
  const BandStructure small_bands = band_structure(cell, settings);
  settings.grid                   = 8; // the same k points, folded
  const BandStructure big_bands   = band_structure(big, settings);
  const auto          real_gaps   = [](const BandStructure &s) {
    std::vector<BandGap> gaps;
    for (const BandGap &g : s.gaps)
      if (!g.touching)
        gaps.push_back(g);
    return gaps;
  };
  const std::vector<BandGap> gs = real_gaps(small_bands), gb = real_gaps(big_bands);
  ASSERT_EQ(gs.size(), gb.size());
  ASSERT_FALSE(gs.empty());
  for (std::size_t i = 0; i < gs.size(); ++i)
    {
      // The paths differ (a supercell's path is folded), the grids do not.
      EXPECT_NEAR(gs[i].lower, gb[i].lower, 0.02 * gs[i].lower);
      EXPECT_NEAR(gs[i].upper, gb[i].upper, 0.02 * gs[i].upper);
    }
}

TEST(Bands, PathOfSquareRectangularAndCentredCells)
{
  const auto labels = [](const Eigen::Matrix2d &lattice) {
    std::string text;
    for (const KPoint &p : irreducible_path(2 * M_PI * lattice.inverse().transpose()))
      text += p.label + " ";
    return text;
  };
  EXPECT_EQ(labels(10 * Eigen::Matrix2d::Identity()), "Gamma X M Gamma ");
  Eigen::Matrix2d rectangle;
  rectangle << 10, 0, 0, 8;
  EXPECT_EQ(labels(rectangle), "Gamma X M Y Gamma ");
  Eigen::Matrix2d centred; // (a, b), (a, -b): a hexagonal zone, its quarter has two corners
  centred << 10, 10, 7, -7;
  EXPECT_EQ(labels(centred), "Gamma X M Y Gamma ");
  // The square zone's corner M is at (pi/a, pi/a).
  const std::vector<KPoint> path = irreducible_path(2 * M_PI / 10 * Eigen::Matrix2d::Identity());
  EXPECT_NEAR(path[2].k[0], M_PI / 10, 1e-12);
  EXPECT_NEAR(path[2].k[1], M_PI / 10, 1e-12);
  // The zone of any lattice has the area of the reciprocal cell.
  const Eigen::Matrix2d              b    = 2 * M_PI * centred.inverse().transpose();
  const std::vector<Eigen::Vector2d> zone = brillouin_zone(b);
  double                             area = 0;
  for (std::size_t i = 0; i < zone.size(); ++i)
    {
      const Eigen::Vector2d &p = zone[i], &q = zone[(i + 1) % zone.size()];
      area += 0.5 * (p[0] * q[1] - p[1] * q[0]);
    }
  EXPECT_NEAR(area, std::abs(b.determinant()), 1e-9 * area);
  EXPECT_EQ(zone.size(), 6u);
}

namespace
{
  Configuration configuration_of(const Crystal &crystal)
  {
    Configuration c;
    for (const Disk &d : crystal.disks)
      {
        c.x.push_back(d.x);
        c.y.push_back(d.y);
        c.radius.push_back(d.radius);
        c.species.push_back(int(d.species));
      }
    c.periodic = {crystal.box.width, crystal.box.height, crystal.periodic_x, crystal.periodic_y};
    return c;
  }

  Crystal ch6_crystal(const bool periodic)
  {
    CrystalSettings s;
    s.nx_large = s.ny_large = periodic ? 4 : 10;
    s.radius_large          = R;
    s.radius_small          = r;
    s.imperfection          = 0;
    s.periodic_x = s.periodic_y = periodic;
    return build_crystal(s);
  }

  const SpeciesInertia ch6_inertia{{1.05e-9 * M_PI * thickness, 2.15e-9 * M_PI *thickness},
                                   {0.5, 0.5}};
} // namespace

TEST(PrimitiveCell, UndeformedCrystalGivesTheSquareCellOfOneLargeAndOneSmall)
{
  for (const bool periodic : {false, true})
    {
      const FoundCell found =
          primitive_cell(configuration_of(ch6_crystal(periodic)), a, ch6_inertia, {0.02});
      ASSERT_TRUE(found.cell) << found.reason;
      EXPECT_TRUE(found.periodic);
      EXPECT_NEAR(found.cell->area(), a * a, 1e-9 * a * a);
      ASSERT_EQ(found.cell->particles.size(), 2u);
      EXPECT_NEAR(found.cell->particles[0].mass + found.cell->particles[1].mass, mass_r + mass_p,
                  1e-12 * mass_r);
      UnitCell cell = *found.cell;
      find_contacts(cell, ch6_laws, {0.1481, 1e-6, false});
      const Eigen::VectorXd w         = angular_frequencies(cell, {0, 0}, false);
      const UnitCell        reference = [] {
        UnitCell c = undeformed_cell();
        find_contacts(c, ch6_laws, {0.1481, 1e-6, false});
        return c;
      }();
      const Eigen::VectorXd expected = angular_frequencies(reference, {0, 0}, false);
      EXPECT_LE((w - expected).norm(), 1e-9 * expected.norm());
    }
}

TEST(PrimitiveCell, AlternatingPatternDoublesTheCell)
{
  // The small disks of alternate columns moved up and down: the pattern's
  // symmetry, a cell of two large and two small disks of area 2 a^2.
  for (const bool periodic : {false, true})
    {
      const Crystal crystal = ch6_crystal(periodic);
      Configuration c       = configuration_of(crystal);
      for (std::size_t i = 0; i < c.x.size(); ++i)
        if (c.species[i] == 1)
          {
            const long column = std::lround((c.x[i] - R - a / 2) / a);
            const long row    = std::lround((c.y[i] - R - a / 2) / a);
            c.x[i] += ((column + row) % 2 == 0 ? 0.4 : -0.4);
          }
      const FoundCell found = primitive_cell(c, a, ch6_inertia, {0.02});
      ASSERT_TRUE(found.cell) << found.reason;
      EXPECT_TRUE(found.periodic) << found.reason;
      EXPECT_NEAR(found.cell->area(), 2 * a * a, 1e-9 * a * a);
      EXPECT_EQ(found.cell->particles.size(), 4u);
    }
}

TEST(PrimitiveCell, ADisorderedCentreIsFlaggedNotPeriodic)
{
  Configuration                          c = configuration_of(ch6_crystal(false));
  std::mt19937                           g(3);
  std::uniform_real_distribution<double> u(-0.1 * a, 0.1 * a);
  for (std::size_t i = 0; i < c.x.size(); ++i)
    {
      c.x[i] += u(g);
      c.y[i] += u(g);
    }
  const FoundCell found = primitive_cell(c, a, ch6_inertia, {0.02});
  EXPECT_FALSE(found.periodic);
  EXPECT_GT(found.mismatch, 0.02);
  EXPECT_FALSE(found.reason.empty());
}

TEST(Bands, WaveSpeedOfTheBriefsRubber)
{
  Material rubber;
  rubber.c1           = 0.0609;
  rubber.bulk_modulus = 6.05;
  rubber.density      = 1.05e-9;
  EXPECT_NEAR(longitudinal_wave_speed(rubber) / 1000, 76.92, 0.01); // m/s; the thesis: 77.1
}

TEST(Bands, PeriodicCrystalMatchesTheWalledCrystalsCentreAtSmallStrain)
{
  // A crystal that deforms homogeneously (a = 2R, the small disks just
  // touching: no mechanism), compressed by 1 % between frictionless walls
  // that hold its width, and a periodic 4 x 4 crystal compressed alike:
  // the centre cell of the one is the cell of the other.  Tolerance: 0.5 %
  // on the lattice vectors and 1 % on the gap edges (the walled crystal's
  // centre is 7 rows from its walls).
  const PowerLawContact law(2.0, 1.0, 1.5);
  const LawSet          laws = uniform_laws(law);
  MinimiserSettings     settings;
  settings.tolerance = 1e-9;
  const SpeciesInertia inertia{{1.05e-9 * M_PI * 9, 2.15e-9 * M_PI * 9}, {0.5, 0.5}};
  BandSettings         bands;
  bands.springs = {0.1481, 0.01 * 2.1, false};
  std::vector<BandStructure> results;
  std::vector<UnitCell>      cells;
  for (const bool periodic : {false, true})
    {
      const Crystal crystal = homogeneous_crystal(periodic ? 4 : 14, periodic);
      DemSystem     system =
          make_em_system(crystal, {1.05e-9, 2.15e-9}, laws, 0.1 * crystal.smallest_radius());
      const double gap0 = system.walls().gap();
      for (int k = 0; k < 4; ++k)
        {
          system.move_driven_wall(0.0025 * gap0);
          ASSERT_TRUE(minimise(system, settings).converged);
        }
      const FoundCell found =
          primitive_cell(system.configuration(), crystal.lattice_constant, inertia, {0.02});
      ASSERT_TRUE(found.cell) << found.reason;
      ASSERT_TRUE(found.periodic) << found.reason;
      UnitCell cell = *found.cell;
      find_contacts(cell, laws, bands.springs);
      cells.push_back(cell);
      results.push_back(band_structure(cell, bands));
    }
  EXPECT_LE((cells[0].lattice - cells[1].lattice).norm(), 0.005 * cells[1].lattice.norm());
  EXPECT_NEAR(cells[1].lattice(1, 1) / cells[1].lattice(0, 0), 0.99, 1e-3); // compressed 1 % in y
  ASSERT_EQ(results[0].gaps.size(), results[1].gaps.size());
  ASSERT_FALSE(results[1].gaps.empty());
  for (std::size_t i = 0; i < results[0].gaps.size(); ++i)
    {
      EXPECT_NEAR(results[0].gaps[i].lower, results[1].gaps[i].lower,
                  0.01 * results[1].gaps[i].lower);
      EXPECT_NEAR(results[0].gaps[i].upper, results[1].gaps[i].upper,
                  0.01 * results[1].gaps[i].upper);
    }
}

namespace
{
  LawSet coupled_laws(const double kappa, const KernelFrame frame = KernelFrame::opposite_support)
  {
    LawSet laws                  = ch6_laws;
    laws.multi_contact.enabled   = true;
    laws.multi_contact.frame     = frame;
    laws.multi_contact.kappa     = kappa;
    laws.multi_contact.thickness = thickness;
    Material rubber{"rubber", 0.0609, 6.05, 1.05e-9}, ptfe{"ptfe", 168, 1670, 2.15e-9};
    laws.multi_contact.disk = {DiskCompliance::of(rubber, Plane::stress),
                               DiskCompliance::of(ptfe, Plane::stress)};
    return laws;
  }
} // namespace

TEST(BandsMultiContact, UndeformedCrystalAtGammaStiffensByTheRimCoupling)
{
  // Relative translation loads the four contacts of each disk as
  // (+, -, -, +) at 45, 135, 225, 315 degrees: loads that do not balance,
  // where the kernel's frame matters.  Seen from the centre they are an
  // eigenvector of each disk's coupling with compliance -2 g(pi) / (E' t)
  // (the 90-degree terms cancel), so k_eff = 1 / (1/k1 - 2 kappa sum_b
  // g_b(pi) / (E'_b t)); the rotations see k_t = ratio k1 / (1 + C_cc k1),
  // C_cc = -kappa sum_b g_b(pi) / (E'_b t).
  const LawSet   laws = coupled_laws(1.0, KernelFrame::centre);
  UnitCell       cell = undeformed_cell();
  SpringSettings springs{0.1481, 1e-6, false, true};
  find_contacts(cell, laws, springs);
  ASSERT_EQ(cell.contacts.size(), 4u);
  ASSERT_FALSE(cell.couplings.empty());
  double self = 0;
  for (int b = 0; b < 2; ++b)
    self -=
        laws.multi_contact.disk[b].kernel(M_PI) / (laws.multi_contact.disk[b].modulus * thickness);
  const double k1 = 2.5197, k_eff = 1 / (1 / k1 + 2 * self), kt = 0.1481 * k1 / (1 + self * k1);
  EXPECT_GT(k_eff, 1.1 * k1); // the coupling stiffens: four loaded contacts carry more
  expect_gamma_modes(cell, k_eff, kt);
}

TEST(BandsMultiContact, UndeformedCrystalAtGammaSeenFromTheOppositeSupportKeepsThePairSprings)
{
  // The same mode with the kernel seen from the pair cell's opposite support
  // (the default): the opposite contact's term is g_o(pi) = 0 and the
  // 90-degree terms cancel, so the optical branch at Gamma has the pair
  // springs, k1 and k_t = ratio k1, as without the coupling.
  const LawSet   laws = coupled_laws(1.0);
  UnitCell       cell = undeformed_cell();
  SpringSettings springs{0.1481, 1e-6, false, true};
  find_contacts(cell, laws, springs);
  ASSERT_EQ(cell.contacts.size(), 4u);
  ASSERT_FALSE(cell.couplings.empty());
  const double k1 = 2.5197;
  expect_gamma_modes(cell, k1, 0.1481 * k1);
}

TEST(BandsMultiContact, KappaZeroIsTheSpringsAndTheCoupledMatrixIsHermitian)
{
  const SpringSettings springs{0.1481, 1e-6, false, false}, coupled{0.1481, 1e-6, false, true};
  UnitCell             plain = undeformed_cell(), zero = undeformed_cell();
  plain.lattice(1, 1) *= 0.9;
  plain.particles[1].position[1] *= 0.9;
  zero = plain;
  find_contacts(plain, ch6_laws, springs);
  find_contacts(zero, coupled_laws(0.0), coupled);
  std::mt19937                           g(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 4; ++trial)
    {
      const Eigen::Vector2d  k(u(g), u(g));
      const Eigen::MatrixXcd a = bloch_stiffness(plain, k, false),
                             b = bloch_stiffness(zero, k, false);
      EXPECT_LE((a - b).norm(), 1e-10 * a.norm());
    }
  UnitCell full = plain;
  full.contacts.clear();
  find_contacts(full, coupled_laws(1.0), coupled);
  // The static coupled forces are below the pair law's at the same overlap
  // for a disk loaded from four sides? No: above, it is stiffer.  Each
  // contact's force still solves delta = s + C F with F = f(s) >= 0.
  for (const CellContact &c : full.contacts)
    EXPECT_GE(c.force, 0);
  for (int trial = 0; trial < 4; ++trial)
    {
      const Eigen::Vector2d  k(u(g), u(g));
      const Eigen::MatrixXcd K = bloch_stiffness(full, k, false);
      EXPECT_LE((K - K.adjoint()).norm(), 1e-12 * K.norm());
    }
  const Eigen::VectorXd w = angular_frequencies(full, {0, 0}, false);
  EXPECT_LT(w[1], 1e-6 * w.maxCoeff()); // rigid translations stay free
}
