// DEM verification against analytic and exact results:
//  - two disks, linear law: contact duration and restitution of the damped
//    oscillator (thesis eq. 2.6-2.8);
//  - energy conservation without damping and friction, error ~ dt^2;
//  - work balance with damping, friction and a moving wall, converging in dt;
//  - force = -dU/dx by finite differences (pairs and walls);
//  - Coulomb sliding of a block on a tilted wall: sticks for tan < mu,
//    slides with a = g (sin - mu cos) above;
//  - quasi-static wall stress = micromechanical stress;
//  - a scene rotated by 90 degrees gives rotated results; runs repeat bit
//    for bit.
#include "dem_helpers.h"
#include "dem/output.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;
using namespace softcrystal::testing;

namespace
{
  struct Collision
  {
    double duration = 0, restitution = 0;
  };

  /// Two equal disks approaching head-on at relative speed v0.
  Collision collide(const double zeta, const double steps_per_contact)
  {
    const double k = 100, R = 1; // N/mm, mm
    Particles    p  = disks({{-R - 1e-6, 0, R}, {R + 1e-6, 0, R}});
    const double v0 = 10; // mm/s
    p.vx[0]         = v0 / 2;
    p.vx[1]         = -v0 / 2;
    ForceSettings settings;
    settings.friction      = 0;
    settings.damping_ratio = zeta;
    DemSystem    system(p, far_walls(), uniform_laws(PowerLawContact(k, 0, 1)), settings, 0.1);
    const double m_eff = 0.5 * p.mass[0];
    const double dt    = M_PI / std::sqrt(k / m_eff) / steps_per_contact;
    double       start = -1, end = -1;
    for (int s = 0; s < 100 * steps_per_contact && end < 0; ++s)
      {
        const double before = system.time();
        system.step(dt);
        const double gap     = system.particles().x[1] - system.particles().x[0] - 2 * R;
        const bool   pushing = system.particles().fx[1] > 0;
        if (start < 0 && gap < 0)
          {
            // Interpolate the instant of first touch within the step.
            start = before;
          }
        if (start >= 0 && !pushing && system.particles().fx[1] == 0)
          end = system.time();
      }
    const double v_rel = system.particles().vx[1] - system.particles().vx[0];
    return {end - start, v_rel / v0};
  }
} // namespace

TEST(DemTwoDisks, ContactDurationAndRestitutionMatchDampedOscillator)
{
  const double k = 100, m_eff = 0.5 * 1e-9 * M_PI * 1 * 1 * 1;
  const double omega0 = std::sqrt(k / m_eff);
  for (const double zeta : {0.0, 0.1, 0.3})
    {
      const double eta   = zeta * omega0;
      const double omega = std::sqrt(omega0 * omega0 - eta * eta);
      // Force-zero criterion (eq. 2.8): the model has no attraction, so the
      // disks part when the force vanishes, at the speed delta'(t_f).
      const double t_f = (M_PI - std::atan2(2 * eta * omega, omega * omega - eta * eta)) / omega;
      const double r =
          -std::exp(-eta * t_f) * (std::cos(omega * t_f) - eta / omega * std::sin(omega * t_f));
      const Collision c = collide(zeta, 4000);
      EXPECT_NEAR(c.duration, t_f, 2e-3 * t_f) << "zeta " << zeta;
      EXPECT_NEAR(c.restitution, r, 2e-3) << "zeta " << zeta;
      if (zeta == 0)
        {
          EXPECT_NEAR(c.duration, M_PI / omega0, 2e-3 * M_PI / omega0);
          EXPECT_NEAR(c.restitution, 1.0, 1e-6);
        }
    }
}

namespace
{
  /// A pre-compressed 4 x 4 crystal (published laws) with random velocities
  /// in a fixed box: no damping, no friction.
  DemSystem conservative_crystal()
  {
    const Crystal crystal = published_crystal(4, 4, 0.3, 1e-2);
    Particles     p       = Particles::from_crystal(crystal, {1.05e-9, 2.15e-9});
    random_velocities(p, 20, 7);
    ForceSettings settings;
    settings.friction = 0;
    DemSystem system(p, Domain::box(crystal.box), published_laws(crystal), settings, 0.2);
    system.measure();
    return system;
  }

  /// Largest |E(t) - E(0)| / E(0) over `steps` steps of safety * critical dt.
  double energy_drift(const double safety, const long steps)
  {
    DemSystem    system = conservative_crystal();
    const double e0     = system.kinetic_energy() + system.elastic_energy();
    const double dt     = safety * system.critical_step();
    double       worst  = 0;
    for (long s = 1; s <= steps; ++s)
      {
        system.step(dt);
        if (s % 100 == 0)
          {
            system.measure();
            const double e = system.kinetic_energy() + system.elastic_energy();
            worst          = std::max(worst, std::abs(e - e0) / e0);
          }
      }
    return worst;
  }
} // namespace

TEST(DemEnergy, ConservedWithoutDampingAndConvergesLikeDtSquared)
{
  // safety 0.03 of the (Gershgorin) critical step: about 60 steps per
  // period of the fastest contact; 1e5 steps are about 1700 periods.
  const double coarse = energy_drift(0.03, 100000);
  EXPECT_LT(coarse, 1e-4);
  const double fine  = energy_drift(0.015, 200000);
  const double order = std::log2(coarse / fine);
  EXPECT_GT(order, 1.7) << coarse << " " << fine;
  EXPECT_LT(order, 2.3) << coarse << " " << fine;
}

namespace
{
  /// |work - (kinetic + elastic + dissipated)| / work for a damped,
  /// frictional crystal compressed by the moving wall to 5 % strain.
  double work_balance_error(const double dt_scale, const double friction)
  {
    const Crystal crystal = published_crystal(4, 5, 0.0, 1e-2);
    Particles     p       = Particles::from_crystal(crystal, {1.05e-9, 2.15e-9});
    ForceSettings settings;
    settings.friction           = friction;
    settings.damping_ratio      = 0.1;
    settings.background_damping = 5;
    DemSystem    system(p, Domain::box(crystal.box), published_laws(crystal), settings, 0.2);
    const double e0 = system.kinetic_energy() + system.elastic_energy();
    const double dt = 1e-5 * dt_scale;
    system.set_wall_speed(20); // mm/s: a fast push, so that dynamics matter
    const double target = 0.05 * system.walls().gap();
    while (system.wall_displacement() < target)
      system.step(dt);
    system.measure();
    const double stored = system.kinetic_energy() + system.elastic_energy() - e0;
    return std::abs(system.work() - stored - system.dissipated()) / system.work();
  }
} // namespace

TEST(DemEnergy, WorkEqualsStoredPlusDissipatedAndConverges)
{
  for (const double friction : {0.0, 0.3})
    {
      const double coarse = work_balance_error(1.0, friction);
      const double fine   = work_balance_error(0.5, friction);
      EXPECT_LT(coarse, 1e-3) << "friction " << friction;
      EXPECT_LT(fine, coarse) << "friction " << friction;
    }
}

TEST(DemForces, ForceIsMinusEnergyGradient)
{
  const Crystal crystal = published_crystal(3, 3, 0.5, 2e-2);
  Particles     p       = Particles::from_crystal(crystal, {1.05e-9, 2.15e-9});
  ForceSettings settings;
  settings.friction = 0;
  // Walls pushed in so that wall contacts are tested too.
  Domain walls = Domain::box(crystal.box);
  walls.walls[1].px -= 0.3;
  walls.walls[3].py -= 0.4;
  DemSystem system(p, walls, published_laws(crystal), settings, 0.5);
  system.measure();
  const Particles forces  = system.particles();
  const double    h       = 1e-6;
  int             checked = 0;
  for (std::size_t i = 0; i < forces.size(); ++i)
    for (const int axis : {0, 1})
      {
        auto        &coordinate = axis == 0 ? system.particles().x[i] : system.particles().y[i];
        const double x0         = coordinate;
        coordinate              = x0 + h;
        const double up         = system.measure().elastic_energy;
        coordinate              = x0 - h;
        const double down       = system.measure().elastic_energy;
        coordinate              = x0;
        const double fd         = -(up - down) / (2 * h);
        const double f          = axis == 0 ? forces.fx[i] : forces.fy[i];
        EXPECT_NEAR(f, fd, 1e-6 * std::max(1.0, std::abs(f)))
            << "particle " << i << " axis " << axis;
        ++checked;
      }
  EXPECT_EQ(checked, 2 * static_cast<int>(forces.size()));
  system.measure();
  EXPECT_GT(system.summary().contacts, 20);
}

namespace
{
  /// x displacement after time T of a row of three non-rotating disks on a
  /// frictional wall, gravity tilted by `angle` (the wall is the slope).
  double block_slide(const double angle, const double mu, const double T)
  {
    const double R = 1, g = 9810; // mm/s^2
    Particles    p = disks({{0, R, R}, {2 * R, R, R}, {4 * R, R, R}});
    for (auto &inv : p.inv_inertia)
      inv = 0; // a block: the disks cannot roll
    ForceSettings settings;
    settings.friction         = mu;
    settings.tangential_ratio = 0.5;
    settings.damping_ratio    = 0.5;
    settings.gravity_x        = g * std::sin(angle);
    settings.gravity_y        = -g * std::cos(angle);
    Domain walls              = far_walls();
    walls.walls[2].py         = 0; // the slope
    DemSystem    system(p, walls, uniform_laws(PowerLawContact(50, 0, 1)), settings, 0.1);
    const double dt = 0.05 * 2 * std::sqrt(p.mass[0] / (2 * 50.0));
    while (system.time() < T)
      system.step(dt);
    return system.particles().x[1] - 2 * R;
  }
} // namespace

TEST(DemFriction, BlockOnTiltedWallSlidesOnlyAboveFrictionAngle)
{
  const double mu = 0.3, g = 9810, T = 0.05;
  const double below = std::atan(0.8 * mu), above = std::atan(1.2 * mu);
  // Sticking: only the elastic deflection of the tangential spring (< 1 um).
  EXPECT_LT(std::abs(block_slide(below, mu, T)), 1e-3);
  const double expected = 0.5 * g * (std::sin(above) - mu * std::cos(above)) * T * T;
  EXPECT_NEAR(block_slide(above, mu, T), expected, 0.02 * expected);
}

TEST(DemStress, QuasiStaticWallStressEqualsMicroStress)
{
  const Crystal   crystal = published_crystal(4, 5, 0.0, 1e-3);
  LoadingSettings loading;
  loading.max_strain = 0.06;
  loading.unload     = false;
  loading.wall_speed = 1;
  DemSettings dem;
  dem.damping_ratio      = 0.3;
  dem.background_damping = 20;
  dem.output_interval    = 0.01;
  ContactSettings contact;
  contact.friction = 0; // wall friction would carry load past the top wall
  DemSystem system =
      make_dem_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), contact, dem);
  std::vector<DemRow> rows;
  DemObserver         observer;
  observer.row = [&](DemRow &r, const DemSystem &) { rows.push_back(r); };
  run_compression(system, loading, dem, observer);
  ASSERT_GE(rows.size(), 6u);
  for (const auto &r : rows)
    if (r.strain > 0.005)
      {
        EXPECT_NEAR(r.stress_micro_kPa, r.stress_kPa, 0.01 * r.stress_kPa) << "strain " << r.strain;
      }
}

namespace
{
  std::vector<DemRow> compress(const Crystal &crystal, const bool rotate)
  {
    Particles p     = Particles::from_crystal(crystal, {1.05e-9, 2.15e-9});
    Domain    walls = Domain::box(crystal.box);
    if (rotate)
      {
        // (x, y) -> (-y, x) for positions, wall points and normals.
        for (std::size_t i = 0; i < p.size(); ++i)
          {
            const double x = p.x[i];
            p.x[i]         = -p.y[i];
            p.y[i]         = x;
          }
        for (auto &w : walls.walls)
          {
            const double px = w.px, nx = w.nx;
            w.px = -w.py;
            w.py = px;
            w.nx = -w.ny;
            w.ny = nx;
          }
      }
    ForceSettings settings;
    settings.friction           = 0.2;
    settings.damping_ratio      = 0.1;
    settings.background_damping = 5;
    DemSystem       system(p, walls, published_laws(crystal), settings, 0.3);
    LoadingSettings loading;
    loading.max_strain = 0.03;
    loading.wall_speed = 10;
    loading.unload     = false;
    DemSettings dem;
    dem.output_interval = 0.005;
    std::vector<DemRow> rows;
    DemObserver         observer;
    observer.row = [&](DemRow &r, const DemSystem &) { rows.push_back(r); };
    run_compression(system, loading, dem, observer);
    return rows;
  }
} // namespace

TEST(DemSymmetry, RotatedSceneGivesRotatedResults)
{
  const Crystal crystal = published_crystal(3, 4, 0.0, 1e-2);
  const auto    plain   = compress(crystal, false);
  const auto    turned  = compress(crystal, true);
  ASSERT_EQ(plain.size(), turned.size());
  for (std::size_t k = 0; k < plain.size(); ++k)
    {
      EXPECT_NEAR(plain[k].strain, turned[k].strain, 1e-12);
      EXPECT_NEAR(plain[k].stress_kPa, turned[k].stress_kPa,
                  1e-8 * std::abs(plain[k].stress_kPa) + 1e-12);
      EXPECT_NEAR(plain[k].stress_micro_kPa, turned[k].stress_micro_kPa,
                  1e-8 * std::abs(plain[k].stress_micro_kPa) + 1e-12);
      EXPECT_NEAR(plain[k].elastic_J, turned[k].elastic_J, 1e-8 * plain[k].elastic_J + 1e-15);
    }
  EXPECT_GT(plain.back().stress_kPa, 0.5);
}

TEST(DemSymmetry, SameInputGivesSameOutputBitForBit)
{
  const Crystal crystal = published_crystal(3, 4, 0.0, 1e-2);
  const auto    a = compress(crystal, false), b = compress(crystal, false);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_EQ(dem_row_line(a[k]), dem_row_line(b[k]));
}

// A fast wall is not allowed to cross a disk between two force passes: the
// step bounds its travel, so 10 m/s gives every row of the curve.
TEST(DemWall, AFastWallMovesAtMostItsTravelBoundPerStep)
{
  const Crystal   crystal = published_crystal(2, 2, 0.0, 1e-3);
  LoadingSettings loading;
  loading.max_strain = 0.02;
  loading.unload     = false;
  loading.wall_speed = 1e4; // 10 m/s
  DemSettings dem;
  dem.output_interval = 0.001;
  DemSystem system =
      make_dem_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), ContactSettings{}, dem);
  std::vector<DemRow> rows;
  DemObserver         observer;
  observer.row            = [&](DemRow &r, const DemSystem &) { rows.push_back(r); };
  const DemRunStats stats = run_compression(system, loading, dem, observer);
  EXPECT_EQ(rows.size(), 21u) << "one row per 0.1 % from 0 to 2 %";
  EXPECT_LE(stats.max_dt * loading.wall_speed,
            dem.max_wall_travel * crystal.smallest_radius() * (1 + 1e-12));
  // The estimate refuses what would never end.
  loading.wall_speed = 1e-5;
  DemSystem slow =
      make_dem_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), ContactSettings{}, dem);
  try
    {
      run_compression(slow, loading, dem, observer);
      ADD_FAILURE() << "a run of ~1e8 steps started";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("steps (path"), std::string::npos) << e.what();
    }
}
