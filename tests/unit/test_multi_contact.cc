// The multi-contact model (dem/multi_contact.h) through the DEM's contact
// loop:
//   - two opposite contacts of one disk (a disk between two walls) carry
//     exactly the pair law's force at their overlap;
//   - four contacts at 90 degrees (a disk in a box that fits it) carry
//     F = delta / (1/k + 2 kappa g(90) / (E' t)) each with a linear pair law
//     k: more than the pair law, as the FE shows, and as much more as
//     linear elasticity says;
//   - kappa = 0 is the pair law exactly;
//   - the undamped, frictionless DEM conserves energy with the model (its
//     forces are the gradient of its energy; the law-generic driver,
//     test_contact_laws.cc, checks F = -dE/dx and DEM = minimiser for every
//     law with the model too);
//   - a contact with a gap closes under the bulging of its disk's other
//     loads (the model's force where the pair law has none), beyond the
//     model's reach and its sight too, the undamped DEM conserving energy
//     across both; one that comes into or leaves sight closed is reported;
//   - the kernel seen from the opposite support (the default) and from the
//     centre give the same forces where each disk's loads balance; a
//     straight chain carries its pair laws exactly in the first at any
//     loads, while in the second it loses convexity once the pair law is
//     stiffer than the far field it holds (and answers with the walls
//     unloaded).
#include "dem/dem_run.h"
#include "dem/disk_compliance.h"
#include "dem/multi_contact.h"
#include "dem_helpers.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <array>
#include <cmath>

using namespace softcrystal;
using namespace softcrystal::testing;

namespace
{
  /// The law everywhere, coupled with disks of modulus E' (Poisson nu) and
  /// thickness 1 (the helpers' disks).
  LawSet coupled(const PowerLawContact &law, const double modulus, const double nu,
                 const double kappa = 1)
  {
    LawSet laws                  = uniform_laws(law);
    laws.multi_contact.enabled   = true;
    laws.multi_contact.disk      = {DiskCompliance{modulus, nu}, DiskCompliance{modulus, nu}};
    laws.multi_contact.thickness = 1;
    laws.multi_contact.kappa     = kappa;
    laws.multi_contact.reach     = 0.05;
    return laws;
  }

  /// Expects two solves' forces and energies the same, candidate by
  /// candidate, to `tolerance` x the largest force of `b`; returns that.
  double expect_same_responses(const MultiContactSolver &a, const MultiContactSolver &b,
                               const double tolerance)
  {
    EXPECT_EQ(a.size(), b.size());
    double largest = 0;
    for (std::size_t k = 0; k < b.size(); ++k)
      largest = std::max(largest, b.response(k).force);
    EXPECT_GT(largest, 0);
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
      {
        EXPECT_NEAR(a.response(k).force, b.response(k).force, tolerance * largest)
            << "contact " << k;
        EXPECT_NEAR(a.response(k).energy, b.response(k).energy, tolerance * largest)
            << "contact " << k;
      }
    return largest;
  }

  ForceSettings frictionless()
  {
    ForceSettings s;
    s.friction      = 0;
    s.damping_ratio = 0;
    return s;
  }

  /// Normal force on each wall of the system [N].
  std::vector<double> wall_forces(const DemSystem &system)
  {
    std::vector<double> forces;
    for (std::size_t w = 0; w < system.walls().walls.size(); ++w)
      forces.push_back(
          std::hypot(system.summary().wall_force_x[w], system.summary().wall_force_y[w]));
    return forces;
  }
} // namespace

TEST(MultiContact, TwoOppositeContactsCarryThePairLaw)
{
  const PowerLawContact law(1.6, 1.8, 2.04);
  // A disk R = 1 between the bottom and top walls of a box 2 - 2 d high,
  // the side walls far: overlap d at each of the two contacts.
  const double d = 0.03;
  DemSystem    system(disks({{5.0, 1.0 - d, 1.0}}), Domain::box({10.0, 2.0 - 2 * d}),
                      coupled(law, 4.0, 0.49), frictionless(), 0.2);
  system.measure();
  const std::vector<double> forces = wall_forces(system);
  EXPECT_NEAR(forces[2], law.force(d), 1e-12 * law.force(d));
  EXPECT_NEAR(forces[3], law.force(d), 1e-12 * law.force(d));
  EXPECT_NEAR(system.elastic_energy(), 2 * law.energy(d), 1e-12 * law.energy(d));
}

TEST(MultiContact, FourContactsAtRightAnglesCarryTheLinearElasticExcess)
{
  const double          k = 2.0, modulus = 3.0, nu = 0.49, d = 0.01;
  const PowerLawContact linear(k, 0, 2);
  for (const double kappa : {0.0, 1.0, 1.5})
    {
      // A disk R = 1 in a square box 2 - 2 d wide: four contacts of overlap d.
      DemSystem system(disks({{1.0 - d, 1.0 - d, 1.0}}), Domain::box({2.0 - 2 * d, 2.0 - 2 * d}),
                       coupled(linear, modulus, nu, kappa), frictionless(), 0.2);
      system.measure();
      const double g90      = DiskCompliance{modulus, nu}.kernel(M_PI / 2);
      const double expected = d / (1 / k + 2 * kappa * g90 / (modulus * 1.0));
      for (const double force : wall_forces(system))
        EXPECT_NEAR(force, expected, 1e-11 * expected) << "kappa " << kappa;
      DemSystem alone(disks({{1.0 - d, 1.0 - d, 1.0}}), Domain::box({2.0 - 2 * d, 2.0 - 2 * d}),
                      uniform_laws(linear), frictionless(), 0.2);
      alone.measure();
      if (kappa > 0)
        EXPECT_GT(wall_forces(system)[0], 1.05 * wall_forces(alone)[0]) << "more than the pair law";
      else
        EXPECT_EQ(wall_forces(system), wall_forces(alone)) << "the pair law exactly";
    }
}

TEST(MultiContact, TheUndampedFrictionlessDemConservesEnergy)
{
  const PowerLawContact law(1.6, 1.8, 2.04);
  // The 2 x 2 + 1 packing of the law-generic driver, compressed in its box
  // and set moving.
  DemSystem system(two_by_two_plus_one(), Domain::box({3.99, 3.98}), coupled(law, 4.5, 0.49),
                   frictionless(), 0.2);
  set_moving(system.particles());
  system.measure();
  const double start = system.kinetic_energy() + system.elastic_energy();
  ASSERT_GT(system.summary().contacts, 6);
  // Velocity Verlet's energy error is O((w dt)^2) and does not drift.
  const double dt = 0.005 * system.critical_step();
  for (int step = 0; step < 20000; ++step)
    system.step(dt);
  system.measure();
  const double end = system.kinetic_energy() + system.elastic_energy();
  EXPECT_NEAR(end, start, 1e-5 * start);
  EXPECT_GT(system.forces().multi_contact()->size(), 0u);
}

TEST(MultiContact, AContactWithAGapClosesUnderItsDisksOtherLoads)
{
  // A disk pressed by the bottom and top walls bulges sideways: a side wall
  // a little beyond its undeformed rim is reached (g(90) < 0), and pressed
  // while the pair law leaves it open.
  const PowerLawContact law(1.0, 0.0, 2);
  const double          modulus = 2.5, d = 0.05;
  // Height 2 - 2 d: overlap d at the top and bottom.  The left wall at a
  // gap of a tenth of the bulge the two loads alone would give.
  const DiskCompliance disk{modulus, 0.49};
  const double         force_estimate = law.force(d);
  const double         bulge          = -2 * disk.kernel(M_PI / 2) * force_estimate / modulus;
  const double         gap            = 0.1 * bulge;
  Domain               box            = Domain::box({20.0, 2.0 - 2 * d});
  DemSystem            system(disks({{1.0 + gap, 1.0 - d, 1.0}}), box, coupled(law, modulus, 0.49),
                              frictionless(), 0.2);
  system.measure();
  const std::vector<double> forces = wall_forces(system);
  EXPECT_GT(forces[0], 0.01 * force_estimate) << "the left wall is pressed across its gap";
  EXPECT_EQ(forces[1], 0) << "the far right wall is not";
  // Without the coupling the left wall carries nothing.
  LawSet    pair_laws = uniform_laws(law);
  DemSystem alone(disks({{1.0 + gap, 1.0 - d, 1.0}}), box, pair_laws, frictionless(), 0.2);
  alone.measure();
  EXPECT_EQ(wall_forces(alone)[0], 0);
}

namespace
{
  /// A disk of radius 1 pressed by the bottom and top walls (overlap d each)
  /// beside the left wall at `gap`; the model's reach `reach`.
  struct BulgingDisk
  {
    PowerLawContact law{1.0, 0.0, 2};
    double          modulus = 2.5, d = 0.05;
    /// The bulge at 90 degrees from the two loads, linear elasticity.
    double bulge() const
    {
      return -2 * DiskCompliance{modulus, 0.49}.kernel(M_PI / 2) * law.force(d) / modulus;
    }
    DemSystem at(const double gap, const double reach) const
    {
      LawSet laws              = coupled(law, modulus, 0.49);
      laws.multi_contact.reach = reach;
      DemSystem system(disks({{1.0 + gap, 1.0 - d, 1.0}}), Domain::box({20.0, 2.0 - 2 * d}), laws,
                       frictionless(), 0.2);
      system.measure();
      return system;
    }
  };
} // namespace

TEST(MultiContact, AContactBeyondReachThatItsDisksBulgeClosesTakesPartAndTheEnergyIsContinuous)
{
  // The reach sets which gaps the solve holds from the start; a farther
  // candidate that the bulge closes must take part too, or the energy jumps
  // where it crosses the reach (its force from 0 to what the bulge gives)
  // and the minimiser stalls at that cliff (chi053 at 23.4 %).  Here the
  // left wall at half the bulge, the reach 0.3 of it: the wall is
  // pressed as with a reach beyond the gap, and across the reach the
  // wall's force is continuous and the energy changes by its work.
  const BulgingDisk disk;
  const double      bulge = disk.bulge(), gap = 0.5 * bulge;
  const DemSystem   watched = disk.at(gap, 0.3 * bulge); // within sight, 2 x reach
  const DemSystem   within  = disk.at(gap, 2 * bulge);
  const double      pressed = wall_forces(within)[0];
  EXPECT_GT(pressed, 0.05 * disk.law.force(disk.d)) << "the bulge closes the gap";
  EXPECT_NEAR(wall_forces(watched)[0], pressed, 1e-12 * pressed);
  EXPECT_NEAR(watched.summary().elastic_energy, within.summary().elastic_energy,
              1e-12 * within.summary().elastic_energy);
  // Across the reach, at the gap the chi053 run stalled at.
  const double    reach = gap, step = 1e-9 * gap;
  const DemSystem inside = disk.at(reach - step, reach), outside = disk.at(reach + step, reach);
  EXPECT_GT(wall_forces(inside)[0], 0);
  EXPECT_NEAR(wall_forces(outside)[0], wall_forces(inside)[0], 1e-6 * pressed);
  // The energy falls by the wall's work over the step, F = -dE/dx.
  const double work = 2 * step * wall_forces(inside)[0];
  EXPECT_NEAR(inside.summary().elastic_energy - outside.summary().elastic_energy, work,
              0.01 * work);
}

TEST(MultiContact, TheUndampedDemConservesEnergyAsAClosedContactCrossesTheReachAndTheSight)
{
  // The bulging disk, inside the reach of the side wall that its bulge
  // presses, set moving away from it: the contact crosses the reach and
  // then the sight (twice the reach) still pressed, and opens later.
  // Velocity Verlet keeps the energy to O((w dt)^2); a contact that left
  // the solve at the reach or at the sight would take its energy there
  // with it, some 2e-3 of the total.
  const BulgingDisk disk;
  const double      bulge = disk.bulge(), reach = 0.3 * bulge;
  DemSystem         system = disk.at(0.1 * bulge, reach);
  ASSERT_GT(wall_forces(system)[0], 0);
  system.particles().vx[0]   = 1.0; // mm/s: slow against the wave speed
  const double start         = system.kinetic_energy() + system.elastic_energy();
  const double dt            = 0.005 * system.critical_step();
  const auto   gap           = [&] { return system.particles().x[0] - 1.0; };
  double       largest_error = 0, pressed_beyond_reach = 0, pressed_beyond_sight = 0;
  for (int step = 0; step < 1000000 && gap() < bulge; ++step)
    {
      system.step(dt);
      system.measure();
      if (gap() > reach && pressed_beyond_reach == 0)
        pressed_beyond_reach = wall_forces(system)[0];
      if (gap() > 2 * reach && pressed_beyond_sight == 0)
        pressed_beyond_sight = wall_forces(system)[0];
      largest_error = std::max(largest_error,
                               std::abs(system.kinetic_energy() + system.elastic_energy() - start));
    }
  ASSERT_GT(gap(), bulge) << "the disk left the wall";
  EXPECT_GT(pressed_beyond_reach, 0) << "the wall is pressed beyond the reach";
  EXPECT_GT(pressed_beyond_sight, 0) << "and beyond the sight";
  EXPECT_LT(largest_error, 1e-6 * start);
}

TEST(MultiContact, AContactThatComesIntoOrLeavesSightClosedIsReported)
{
  // A candidate watched in the last configuration takes part where it
  // closes; one that was not a candidate at all (beyond the neighbour
  // list) and appears closed, or one closed that is no candidate any more,
  // would make the energy jump: at a DEM step the solve says so and names
  // the reach to raise.  Between the minimiser's configurations, which
  // jump, the last one is no neighbour: no error, the contact as it is now.
  MultiContactSettings settings;
  settings.enabled   = true;
  settings.disk      = {DiskCompliance{2.5, 0.49}, DiskCompliance{2.5, 0.49}};
  settings.thickness = 1;
  settings.reach     = 1e-4;
  const BulgingDisk disk;
  const double      gap           = 0.5 * disk.bulge();
  const auto        configuration = [&](MultiContactSolver &solver, const bool side_in_sight,
                                 const bool time_step = true) {
    solver.begin();
    solver.add(0, -1, disk.d, -M_PI / 2, &disk.law); // bottom
    solver.add(0, -2, disk.d, M_PI / 2, &disk.law);  // top
    solver.add(0, -3, side_in_sight ? -gap : -INFINITY, M_PI, &disk.law);
    solver.solve({0}, time_step);
  };
  MultiContactSolver seen(settings), unseen(settings);
  configuration(seen, true);
  const double pressed = seen.response(2).force;
  EXPECT_GT(pressed, 0) << "watched, closed: takes part";
  configuration(seen, true);
  EXPECT_GT(seen.response(2).force, 0) << "and again while closed";
  EXPECT_TRUE(seen.closed_beyond_reach(0, -3)) << "a candidate however far it goes";
  // The solve's error: it names the contact and what happened to it, and
  // the reach to raise.
  const auto expect_error = [&](MultiContactSolver &solver, const bool side_in_sight,
                                const std::string &what) {
    try
      {
        configuration(solver, side_in_sight);
        ADD_FAILURE() << "no error: " << what;
      }
    catch (const NumericalError &e)
      {
        const std::string message = e.what();
        EXPECT_NE(message.find("contact 0--3 " + what), std::string::npos) << message;
        EXPECT_NE(message.find("raise Contact/reach (now 0.0001 mm, seen to twice it)"),
                  std::string::npos)
            << message;
      }
  };
  // Gone from the candidates while closed (a list rebuild dropped it).
  expect_error(seen, false, "leaves sight still closed");
  configuration(unseen, false);
  EXPECT_EQ(unseen.response(2).force, 0);
  expect_error(unseen, true, "comes into sight at a gap of");
  // The minimiser's jumps: gone, then back closed, without an error.
  MultiContactSolver jumping(settings);
  configuration(jumping, true, false);
  EXPECT_GT(jumping.response(2).force, 0);
  configuration(jumping, false, false);
  EXPECT_EQ(jumping.response(2).force, 0);
  configuration(jumping, true, false);
  EXPECT_NEAR(jumping.response(2).force, pressed, 1e-12 * pressed)
      << "the same contact as in the DEM's first step";
}

namespace
{
  /// A disk of radius 1 pressed by four walls at 0, 90, 180 and 270 degrees
  /// with a linear pair law k, coupled through the solver.
  MultiContactSettings four_walls_settings(const double modulus, const double kappa,
                                           const KernelFrame frame = KernelFrame::opposite_support)
  {
    MultiContactSettings settings;
    settings.frame     = frame;
    settings.enabled   = true;
    settings.disk      = {DiskCompliance{modulus, 0.49}, DiskCompliance{modulus, 0.49}};
    settings.thickness = 1;
    settings.kappa     = kappa;
    return settings;
  }

  void solve_four_walls(MultiContactSolver &solver, const PowerLawContact &law, const double d)
  {
    solver.begin();
    for (int w = 0; w < 4; ++w)
      solver.add(0, -1 - w, d * (1 + 0.1 * w), w * M_PI / 2, &law);
    solver.solve({0});
  }
} // namespace

TEST(MultiContact, NewtonOnTheWholeSystemReachesTheSweepsForcesInFewerSweeps)
{
  // The compressed 2 x 2 + 1 packing (a hard small disk between four soft
  // ones, each on two walls): the forces of the Newton-accelerated solve
  // and of Gauss-Seidel sweeps alone agree to the sweeps' tolerance.
  const PowerLawContact law(1.6, 1.8, 2.04);
  const Particles       packing = two_by_two_plus_one();
  LawSet                newton  = coupled(law, 4.5, 0.49);
  LawSet                sweeps  = newton;
  sweeps.multi_contact.newton   = false;
  DemSystem with_newton(packing, Domain::box({3.9, 3.9}), newton, frictionless(), 0.2);
  DemSystem sweeps_alone(packing, Domain::box({3.9, 3.9}), sweeps, frictionless(), 0.2);
  const MultiContactSolver &a = *with_newton.forces().multi_contact();
  const MultiContactSolver &b = *sweeps_alone.forces().multi_contact();
  expect_same_responses(a, b, 1e-10);
  EXPECT_LT(a.sweeps(), b.sweeps());
  EXPECT_LE(a.sweeps(), 6u) << "Newton converges quadratically from the pair law's start";
}

TEST(MultiContact, NewtonStepsWithAKeptFactorisationGiveTheForcesOfTheSweepsAlongADemRun)
{
  // The DEM's hot path (track): from the extrapolated warm start, Newton
  // steps with H's factorisation kept over a few configurations
  // (factor_reuse), no sweeps.  Along a moving, saturated packing its
  // forces, tangents, energy and stiffest mode are those of the sweeps
  // with a factorisation made afresh in every configuration
  // (factor_reuse = 0), to the sweeps' tolerance, step after step; and
  // it is the path taken.
  const PowerLawContact law(1.6, 1.8, 2.04);
  LawSet                kept       = coupled(law, 4.5, 0.49);
  kept.multi_contact.saturation    = 1;
  kept.multi_contact.radius        = {1.02, 0.45};
  LawSet fresh                     = kept;
  fresh.multi_contact.factor_reuse = 0;
  DemSystem a(two_by_two_plus_one(), Domain::box({3.9, 3.9}), kept, frictionless(), 0.2);
  DemSystem b(two_by_two_plus_one(), Domain::box({3.9, 3.9}), fresh, frictionless(), 0.2);
  set_moving(a.particles());
  set_moving(b.particles());
  const MultiContactSolver &ka      = *a.forces().multi_contact();
  const MultiContactSolver &kb      = *b.forces().multi_contact();
  const double              dt      = 0.01 * a.critical_step();
  int                       tracked = 0, in_one = 0;
  for (int step = 0; step < 400; ++step)
    {
      a.step(dt);
      b.step(dt);
      tracked += ka.sweeps() == 0;
      in_one += ka.track_steps() == 1;
      ASSERT_EQ(ka.sweeps() == 0, ka.track_steps() > 0);
      ASSERT_GT(kb.sweeps(), 0u);
    }
  EXPECT_GT(tracked, 350) << "Newton steps alone serve nearly every step";
  EXPECT_GT(in_one, 0) << "a step whose first Newton step is small enough ends there";
  a.measure();
  b.measure();
  ASSERT_EQ(ka.size(), kb.size());
  double largest = 0, stiffest = 0;
  for (std::size_t k = 0; k < ka.size(); ++k)
    {
      largest  = std::max(largest, kb.response(k).force);
      stiffest = std::max(stiffest, kb.response(k).stiffness);
    }
  ASSERT_GT(largest, 0);
  for (std::size_t k = 0; k < ka.size(); ++k)
    {
      EXPECT_NEAR(ka.response(k).force, kb.response(k).force, 1e-10 * largest) << "contact " << k;
      EXPECT_NEAR(ka.response(k).stiffness, kb.response(k).stiffness, 1e-6 * stiffest)
          << "contact " << k;
    }
  EXPECT_NEAR(a.elastic_energy(), b.elastic_energy(), 1e-8 * b.elastic_energy());
  EXPECT_NEAR(ka.stiffest_mode(), kb.stiffest_mode(), 1e-3 * kb.stiffest_mode());
}

TEST(MultiContact, ADiskTakenRigidHasNoCouplingsTheLimitOfAStiffeningDisk)
{
  // The table's rule takes a much stiffer species rigid (PTFE against
  // rubber); the coupling then gives its disks no rim compliance.  That is
  // the limit of the same disk stiffened: the 2 x 2 + 1 packing with its
  // small middle disk of the second species, rigid, against its modulus
  // raised 1e9-fold; and not the coupled model with it as soft as the
  // others (the middle disk carries four loads: its couplings matter).
  const PowerLawContact law(1.6, 1.8, 2.04);
  LawSet                rigid = coupled(law, 4.5, 0.49);
  rigid.multi_contact.rigid   = {false, true};
  LawSet stiff                = coupled(law, 4.5, 0.49);
  stiff.multi_contact.disk[1].modulus *= 1e9;
  const LawSet soft    = coupled(law, 4.5, 0.49);
  Particles    packing = two_by_two_plus_one();
  packing.species[4]   = 1;
  DemSystem                 a(packing, Domain::box({3.9, 3.9}), rigid, frictionless(), 0.2);
  DemSystem                 b(packing, Domain::box({3.9, 3.9}), stiff, frictionless(), 0.2);
  DemSystem                 c(packing, Domain::box({3.9, 3.9}), soft, frictionless(), 0.2);
  const MultiContactSolver &ka      = *a.forces().multi_contact();
  const MultiContactSolver &kb      = *b.forces().multi_contact();
  const MultiContactSolver &kc      = *c.forces().multi_contact();
  const double              largest = expect_same_responses(ka, kb, 1e-7);
  double                    apart   = 0;
  for (std::size_t k = 0; k < ka.size(); ++k)
    apart = std::max(apart, std::abs(ka.response(k).force - kc.response(k).force));
  EXPECT_GT(apart, 0.01 * largest);
  LawSet described                     = rigid;
  described.multi_contact.species_name = {"rubber", "ptfe"};
  EXPECT_NE(described.model_description().find("ptfe disks rigid"), std::string::npos);
}

TEST(MultiContact, AContactAtAGapThatItsDisksOtherLoadsJustCloseFindsItsTinyPairOverlap)
{
  // chi053-fe's DEM at 21.7 % strain (the scene's laws and calibrated
  // saturation): a rubber-PTFE contact 0.28 mm open, closed by 3.1e-5 mm by
  // its disks' bulge.  The scalar equation s + sum_p u_p'(f(s)) A_p = delta
  // has its root at s ~ 3e-5 mm, where r, a difference of numbers of
  // 0.28 mm, is resolved to some 1e-17 mm only; there r stayed below 0 by
  // its rounding, the iterates crept up by 1e-17, no bracket closed, and
  // after 300 of them the solve reported no pair overlap and the DEM
  // stopped.  The inputs as they were.
  const PowerLawContact       law(1.0854791436509681, 1.3194086682366255, 1.6239670470809819);
  const double                delta = -0.28013335980344234;
  std::array<CouplingSide, 2> sides{};
  sides[0].saturation    = 16.212360507616573;
  sides[0].coupled       = -0.28004915073827585;
  sides[1].saturation    = 22338.052356443448;
  sides[1].coupled       = -0.0001152982109471901;
  const double load_free = delta - sides[0].coupled - sides[1].coupled;
  for (const double guess : {3.1089143942170778e-05, 0.0, 1e-3, 0.5})
    {
      bool         beyond = true;
      double       slope  = 0;
      const double s      = coupled_pair_overlap_of(law, sides, delta, guess, beyond, slope);
      EXPECT_FALSE(beyond) << "guess " << guess;
      EXPECT_NEAR(s, load_free, 1e-3 * load_free) << "guess " << guess;
      EXPECT_GT(slope, 0);
      // The residual at s, to the rounding of its terms.
      double residual = s - delta;
      for (const CouplingSide &side : sides)
        {
          const double x = law.force(s) / side.saturation;
          residual += side.coupled / std::pow(1 + x * x, 1.5);
        }
      EXPECT_LT(std::abs(residual), 1e-15) << "guess " << guess;
    }
}

TEST(MultiContact, TheStiffestCoupledModeIsFollowedAndSetsTheDemTimeStep)
{
  // Four walls at right angles and a linear pair law k, the kernel seen
  // from the centre: the complementary energy's Hessian is constant, its
  // eigenvalues for the modes (1,1,1,1), (1,-1,1,-1) and (1,0,-1,0) are 1/k
  // + 2 c g(90), 1/k - 2 c g(90) and 1/k - 2 c g(pi), c = kappa / (E' t).
  // With kappa = 0.9 E' t / (2 g(pi) k) the last is 0.1 / k: the stiffest
  // coupled mode is 10 k, stiffer than the four contacts' own tangents
  // together (each 1 / (1/k - c g(pi)) = k / 0.55).
  const double          k = 2.0, modulus = 3.0, d = 0.02;
  const PowerLawContact law(k, 0.0, 2);
  const double          self  = DiskCompliance{modulus, 0.49}.kernel(M_PI);
  const double          kappa = 0.9 * modulus / (2 * self * k);
  MultiContactSolver    solver(four_walls_settings(modulus, kappa, KernelFrame::centre));
  for (int n = 0; n < 60; ++n) // a new configuration each time: a Newton step in each
    solve_four_walls(solver, law, d * (1 + 1e-3 * (n % 2)));
  EXPECT_NEAR(solver.stiffest_mode(), 10 * k, 1e-9 * k);
  double own = 0;
  for (std::size_t c = 0; c < solver.size(); ++c)
    own += solver.response(c).stiffness;
  EXPECT_NEAR(own, 4 * k / 0.55, 1e-9 * k);

  // The DEM's time step resolves the mode: the disk in a box of the same
  // walls, moving a little so that each step is a new configuration.
  LawSet laws               = uniform_laws(law);
  laws.multi_contact        = four_walls_settings(modulus, kappa, KernelFrame::centre);
  laws.multi_contact.radius = {1, 1};
  DemSystem  system(disks({{1.0 - d, 1.0 - d, 1.0}}), Domain::box({2 - 2 * d, 2 - 2 * d}), laws,
                    frictionless(), 0.2);
  Particles &p = system.particles();
  p.x[0] += 0.01 * d;
  p.vx[0] = 1e-3;
  p.vy[0] = 2e-3;
  for (int step = 0; step < 60; ++step)
    system.step(0.01 * system.critical_step());
  const double mode = system.forces().multi_contact()->stiffest_mode();
  EXPECT_NEAR(mode, 10 * k, 0.05 * k);
  EXPECT_LE(system.critical_step(), 2 / std::sqrt(mode * p.inv_mass[0]) * (1 + 1e-12));
}

namespace
{
  /// The highest angular frequency of a frictionless packing about its
  /// present configuration [rad/s]: sqrt of the largest eigenvalue of
  /// M^-1/2 K M^-1/2, K = -dF/dx by central differences of the forces.
  double highest_frequency(DemSystem &system)
  {
    Particles      &p = system.particles();
    const long      n = long(p.size());
    Eigen::MatrixXd k(2 * n, 2 * n);
    const double    h      = 1e-7; // mm
    const auto      forces = [&]() {
      system.relax_forces();
      Eigen::VectorXd f(2 * n);
      for (long i = 0; i < n; ++i)
        f.segment<2>(2 * i) << p.fx[std::size_t(i)], p.fy[std::size_t(i)];
      return f;
    };
    for (long a = 0; a < 2 * n; ++a)
      {
        double &x = a % 2 == 0 ? p.x[std::size_t(a / 2)] : p.y[std::size_t(a / 2)];
        x += h;
        const Eigen::VectorXd plus = forces();
        x -= 2 * h;
        const Eigen::VectorXd minus = forces();
        x += h;
        k.col(a) = -(plus - minus) / (2 * h);
      }
    forces();
    Eigen::VectorXd scale(2 * n);
    for (long a = 0; a < 2 * n; ++a)
      scale(a) = std::sqrt(p.inv_mass[std::size_t(a / 2)]);
    const Eigen::MatrixXd weighted =
        scale.asDiagonal() * (0.5 * (k + k.transpose())) * scale.asDiagonal();
    return std::sqrt(
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(weighted).eigenvalues().maxCoeff());
  }
} // namespace

TEST(MultiContact, EachContactBoundsItsCoupledStiffnessForTheDemTimeStep)
{
  // Where the complementary energy's Hessian is diagonally dominant, each
  // loaded contact sets the time step with its own bound of dF/d delta
  // (multi_contact.h), not the stiffest mode of the whole network:
  //   - on the saturated 2 x 2 + 1 packing in a box, pressed, the step is
  //     below the critical step of the coupled system, 2 / omega_max from
  //     its Hessian by finite differences (it resolves the coupled modes);
  //   - beside it, apart from it, two disks of a species taken rigid and
  //     a law 50 times stiffer pressed together set the step exactly as
  //     the pair law does: their contact is uncoupled, and the packing's
  //     contacts are not made to resolve its stiffness.
  const PowerLawContact law(1.6, 1.8, 2.04);
  LawSet                laws    = coupled(law, 4.5, 0.49);
  laws.multi_contact.saturation = 1;
  laws.multi_contact.radius     = {1.02, 0.45};
  // Pressed a little and much (large overlaps: stiff pair laws, rows that
  // are not dominant), at rest and after moving for a while.
  int local = 0;
  for (const double box : {3.9, 3.7})
    {
      DemSystem packing(two_by_two_plus_one(), Domain::box({box, box}), laws, frictionless(), 0.2);
      set_moving(packing.particles());
      const MultiContactSolver &solver = *packing.forces().multi_contact();
      for (int state = 0; state < 3; ++state)
        {
          for (int step = 0; step < 100 * state; ++step)
            packing.step(0.05 * packing.critical_step());
          packing.relax_forces();
          for (std::size_t k = 0; k < solver.size(); ++k)
            if (solver.response(k).force > 0)
              {
                EXPECT_GE(solver.time_step_stiffness(k), solver.response(k).stiffness);
                EXPECT_LE(solver.time_step_stiffness(k), solver.stiffest_mode());
                local += solver.time_step_stiffness(k) < 0.99 * solver.stiffest_mode();
              }
          const double critical = 2 / highest_frequency(packing);
          EXPECT_LE(packing.critical_step(), critical) << "box " << box << ", state " << state;
          EXPECT_GT(packing.critical_step(), 0.3 * critical)
              << "box " << box << ", state " << state;
        }
    }
  EXPECT_GT(local, 0) << "the local bound serves somewhere";

  // The packing and, 10 mm to its right, two r = 0.45 mm disks of the
  // stiff rigid species overlapping by 0.02 mm.
  Crystal side_by_side;
  side_by_side.thickness = 1;
  for (const std::array<double, 3> &d : std::vector<std::array<double, 3>>{{1.0, 1.0, 1.02},
                                                                           {3.0, 1.0, 1.02},
                                                                           {1.0, 3.0, 1.02},
                                                                           {3.0, 3.0, 1.02},
                                                                           {2.0, 2.0, 0.45}})
    side_by_side.disks.push_back({d[0], d[1], d[2], Species(0)});
  for (const double x : {12.0, 12.88})
    side_by_side.disks.push_back({x, 2.0, 0.45, Species(1)});
  const Particles both = Particles::from_crystal(side_by_side, {1e-9, 1e-9});
  LawSet          two  = laws;
  two.laws.push_back(PowerLawContact(50 * 1.6, 50 * 1.8, 2.04));
  two.pair_law[1][1]      = 1;
  two.wall_law[1]         = 1;
  two.multi_contact.rigid = {false, true};
  LawSet pair_only        = two;
  pair_only.multi_contact = {};
  const Domain box        = Domain::box({14.0, 3.9});
  DemSystem    with_model(both, box, two, frictionless(), 0.2);
  DemSystem    pair_law(both, box, pair_only, frictionless(), 0.2);
  with_model.relax_forces();
  pair_law.relax_forces();
  EXPECT_NEAR(with_model.critical_step(), pair_law.critical_step(),
              1e-12 * pair_law.critical_step());
}

TEST(MultiContact, ANonConvexCouplingIsReportedWithItsHessiansEigenvalues)
{
  // The four walls above with kappa past 1/k + 2 c g(90) = 0: no set of
  // loaded contacts is convex with the others open (opening one needs a
  // positive coupling to it, and g(90) < 0), so the model has no solution,
  // and the error says why, not only that the sweeps did not converge (each
  // contact's own 1/k - c g(pi) stays positive).
  const double          k = 2.0, modulus = 3.0;
  const PowerLawContact law(k, 0.0, 2);
  const double          side = DiskCompliance{modulus, 0.49}.kernel(M_PI / 2);
  MultiContactSolver    solver(four_walls_settings(modulus, 1.1 * modulus / (-2 * side * k)));
  try
    {
      solve_four_walls(solver, law, 0.02);
      FAIL() << "a non-convex coupling was solved";
    }
  catch (const NumericalError &error)
    {
      EXPECT_NE(std::string(error.what()).find("eigenvalues"), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find("not convex"), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find("diverge in"), std::string::npos)
          << "stopped as soon as the forces run away: " << error.what();
    }
}

TEST(MultiContact, BothKernelFramesGiveTheSameForcesWhereEachDisksLoadsBalance)
{
  // A disk between walls at 0 and 180 degrees (overlap d1) and at 90 and
  // 270 (d2): each opposite pair carries one force, so the loads balance,
  // and the two frames' kernels (g and g + g(pi) cos) move the rim alike:
  // the same forces and energy, with the linear coupling and the saturated.
  const PowerLawContact law(1.6, 1.8, 2.04);
  for (const double saturation : {0.0, 0.3})
    {
      std::array<std::vector<double>, 2> forces, energies;
      for (const KernelFrame frame : {KernelFrame::opposite_support, KernelFrame::centre})
        {
          MultiContactSettings settings = four_walls_settings(4.0, 1.0, frame);
          settings.saturation           = saturation;
          settings.radius               = {1, 1};
          MultiContactSolver solver(settings);
          solver.begin();
          for (int w = 0; w < 4; ++w)
            solver.add(0, -1 - w, w % 2 ? 0.05 : 0.03, w * M_PI / 2, &law);
          solver.solve({0});
          const int f = frame == KernelFrame::centre;
          for (std::size_t k = 0; k < solver.size(); ++k)
            {
              forces[f].push_back(solver.response(k).force);
              energies[f].push_back(solver.response(k).energy);
            }
        }
      for (std::size_t k = 0; k < 4; ++k)
        {
          EXPECT_NEAR(forces[0][k], forces[1][k], 1e-12 * forces[1][k]) << k;
          EXPECT_NEAR(energies[0][k], energies[1][k], 1e-12 * energies[1][k]) << k;
        }
      EXPECT_GT(forces[0][1], law.force(0.05) * 1.01) << "coupled: more than the pair law";
    }
}

namespace
{
  /// A straight chain along x: wall, disk 0, disk 1, wall (contacts wall-0
  /// at 180 degrees from disk 0, 0-1 at 0, 1-wall at 0), the overlaps given.
  void solve_chain(MultiContactSolver &solver, const PowerLawContact &law,
                   const std::array<double, 3> &overlaps)
  {
    solver.begin();
    solver.add(0, -1, overlaps[0], M_PI, &law);
    solver.add(0, 1, overlaps[1], 0, &law);
    solver.add(1, -2, overlaps[2], 0, &law);
    solver.solve({0, 0});
  }
} // namespace

TEST(MultiContact, SeenFromTheOppositeSupportAStraightChainCarriesItsPairLawsAtEveryLoad)
{
  // Each disk of the chain has two opposite contacts, whose coupling is
  // g_o(pi) = 0: every contact carries its pair law at its own overlap, the
  // loads balanced or not.  Seen from the centre the chain's Hessian is 1/k
  // - c g(pi) L, L = [[1,-1,0],[-1,2,-1],[0,-1,1]] (eigenvalues 0, 1, 3):
  // with 3 c g(pi) k > 1 (a pair law stiffer than the far field it holds
  // allows, as the FE's become at large overlaps) it is not convex along the
  // chain's alternating mode.
  const double                modulus = 3.0, c = 1 / modulus;
  const DiskCompliance        disk{modulus, 0.49};
  const double                k = 1.3 / (3 * c * disk.opposite_kernel());
  const PowerLawContact       law(k, 0.0, 2);
  const std::array<double, 3> unbalanced{0.02, 0.03, 0.025};
  MultiContactSolver          opposite(four_walls_settings(modulus, 1.0));
  solve_chain(opposite, law, unbalanced);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_NEAR(opposite.response(j).force, law.force(unbalanced[j]), 1e-12 * k) << j;

  // Seen from the centre the model is not convex along the alternating
  // mode and its answer is one of several: here both walls, pressed by
  // 0.02 mm, carry nothing, and the middle contact, alone, carries its pair
  // law stiffened by 1 / (1 - 2 c g(pi) k) = 7.5.
  MultiContactSolver centre(four_walls_settings(modulus, 1.0, KernelFrame::centre));
  solve_chain(centre, law, unbalanced);
  EXPECT_EQ(centre.response(0).force, 0);
  EXPECT_EQ(centre.response(2).force, 0);
  EXPECT_NEAR(centre.response(1).force,
              law.force(unbalanced[1]) / (1 - 2 * c * disk.opposite_kernel() * k),
              1e-9 * law.force(unbalanced[1]));
  // Below that stiffness the centre's frame solves it, with other forces
  // than the pair laws (the loads do not balance at these overlaps).
  const PowerLawContact soft(0.5 * k, 0.0, 2);
  solve_chain(centre, soft, unbalanced);
  EXPECT_GT(std::abs(centre.response(1).force - soft.force(unbalanced[1])),
            1e-3 * soft.force(unbalanced[1]));
}
