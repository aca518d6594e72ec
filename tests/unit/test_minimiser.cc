// Energy minimisation: exact equilibria of a disk between two walls and of
// a chain of three disks (1D force balance solved independently), monotone
// energy over accepted FIRE steps, FIRE and L-BFGS on the same minimum, the
// effect of preconditioning, and the DEM and the minimiser giving the same
// stress for the same configuration.
#include "dem_helpers.h"
#include "dem/minimiser.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;
using namespace softcrystal::testing;

namespace
{
  /// Overlap at which `law` carries force f (bisection; f(d) is monotone).
  double overlap_for(const PowerLawContact &law, const double f)
  {
    double lo = 0, hi = 1;
    while (law.force(hi) < f)
      hi *= 2;
    for (int k = 0; k < 200; ++k)
      {
        const double mid               = 0.5 * (lo + hi);
        (law.force(mid) < f ? lo : hi) = mid;
      }
    return 0.5 * (lo + hi);
  }

  /// FIRE is driven by forces and reaches 1e-12; NLopt's L-BFGS line search
  /// compares energies, whose round-off stops it near 1e-8.
  MinimiserSettings tight(MinimiserMethod method)
  {
    MinimiserSettings s;
    s.method         = method;
    s.tolerance      = method == MinimiserMethod::fire ? 1e-12 : 1e-7;
    s.max_iterations = 2000000;
    return s;
  }

  /// Walls at x = 0 and x = length (others far), particles on y = 0.
  Domain channel(const double length)
  {
    Domain w      = far_walls();
    w.walls[0].px = 0;
    w.walls[1].px = length;
    return w;
  }
} // namespace

TEST(MinimiserExact, DiskBetweenTwoWalls)
{
  for (const auto method : {MinimiserMethod::fire, MinimiserMethod::lbfgs})
    {
      Particles     p    = disks({{1.3, 0, 1}});
      LawSet        laws = uniform_laws(PowerLawContact(2.0, 0.5, 2.5));
      ForceSettings frictionless;
      frictionless.friction = 0;
      DemSystem             system(p, channel(1.8), laws, frictionless, 0.1);
      const MinimiserResult r = minimise(system, tight(method));
      EXPECT_TRUE(r.converged) << "method " << int(method) << " residual " << r.residual
                               << " iterations " << r.iterations;
      const double accuracy = method == MinimiserMethod::fire ? 1e-10 : 1e-7;
      EXPECT_NEAR(system.particles().x[0], 0.9, accuracy * 0.9);
    }
}

TEST(MinimiserExact, ChainOfThreeDisksBetweenWalls)
{
  // wall | A (large) | B (small) | C (small) | wall, four different laws.
  const double RA = 2.0, RB = 1.0, RC = 1.0, length = 7.7; // total overlap 0.3 mm
  LawSet       laws;
  laws.laws     = {PowerLawContact(1.0, 0.2, 3.0),  // A-B (0-1)
                   PowerLawContact(30.0, 8.0, 2.5), // B-C (1-1)
                   PowerLawContact(2.0, 0.5, 2.0),  // wall-A (0)
                   PowerLawContact(50.0, 5.0, 2.2), // wall-C (1)
                   PowerLawContact(1.0, 0.0, 1.0)}; // A-A, unused
  laws.labels   = {"AB", "BC", "wA", "wC", "AA"};
  laws.sources  = laws.labels;
  laws.pair_law = {{{4, 0}, {0, 1}}};
  laws.wall_law = {2, 3};
  Crystal c;
  c.thickness = 1;
  c.disks     = {
          {2.0, 0, RA, Species::large}, {4.8, 0, RB, Species::small}, {6.6, 0, RC, Species::small}};
  const Particles start = Particles::from_crystal(c, {1e-9, 2e-9});

  // Independent solution: one force F through the chain, overlaps summing
  // to 2 (RA + RB + RC) - length.
  const double                               total = 2 * (RA + RB + RC) - length;
  const std::vector<const PowerLawContact *> chain = {&laws.laws[2], &laws.laws[0], &laws.laws[1],
                                                      &laws.laws[3]};
  double                                     lo = 0, hi = 100;
  for (int k = 0; k < 200; ++k)
    {
      const double F   = 0.5 * (lo + hi);
      double       sum = 0;
      for (const auto *law : chain)
        sum += overlap_for(*law, F);
      (sum < total ? lo : hi) = F;
    }
  const double F  = 0.5 * (lo + hi);
  const double xA = RA - overlap_for(laws.laws[2], F);
  const double xB = xA + RA + RB - overlap_for(laws.laws[0], F);
  const double xC = xB + RB + RC - overlap_for(laws.laws[1], F);

  for (const auto method : {MinimiserMethod::fire, MinimiserMethod::lbfgs})
    {
      ForceSettings frictionless;
      frictionless.friction = 0;
      DemSystem             system(start, channel(length), laws, frictionless, 0.1);
      const MinimiserResult r = minimise(system, tight(method));
      EXPECT_TRUE(r.converged) << "method " << int(method) << " residual " << r.residual
                               << " iterations " << r.iterations;
      const auto  &x        = system.particles().x;
      const double accuracy = method == MinimiserMethod::fire ? 1e-10 : 1e-7;
      EXPECT_NEAR(x[0], xA, accuracy * xA);
      EXPECT_NEAR(x[1], xB, accuracy * xB);
      EXPECT_NEAR(x[2], xC, accuracy * xC);
      EXPECT_NEAR(system.summary().wall_force_x[0], -F, 10 * accuracy * F);
    }
}

namespace
{
  DemSystem small_crystal_system(double strain)
  {
    const Crystal crystal = published_crystal(4, 5, 0.0, 1e-2);
    DemSystem system = make_em_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), 0.3);
    system.move_driven_wall(strain * system.walls().gap());
    return system;
  }
} // namespace

TEST(MinimiserFire, EnergyNeverIncreasesAcrossAcceptedSteps)
{
  DemSystem         system = small_crystal_system(0.08);
  MinimiserSettings s;
  s.tolerance         = 1e-8;
  double     previous = INFINITY;
  long       accepted = 0, rises = 0;
  const auto r = minimise(system, s, [&](double energy) {
    if (energy > previous * (1 + 1e-12)) // beyond round-off of the energy sum
      ++rises;
    previous = energy;
    ++accepted;
  });
  EXPECT_TRUE(r.converged);
  EXPECT_GT(accepted, 50);
  EXPECT_EQ(rises, 0);
}

// From a wall step of 2 % strain (a big jump, 8 %, leads the two methods
// into different local minima of this non-convex energy).
TEST(MinimiserFire, FireAndLbfgsReachTheSameMinimum)
{
  DemSystem         fire = small_crystal_system(0.02), lbfgs = small_crystal_system(0.02);
  MinimiserSettings s;
  s.tolerance = 1e-7;
  ASSERT_TRUE(minimise(fire, s).converged);
  s.method = MinimiserMethod::lbfgs;
  ASSERT_TRUE(minimise(lbfgs, s).converged);
  EXPECT_NEAR(fire.summary().elastic_energy, lbfgs.summary().elastic_energy,
              1e-8 * lbfgs.summary().elastic_energy);
  EXPECT_NEAR(fire.driven_wall_force(), lbfgs.driven_wall_force(),
              1e-6 * lbfgs.driven_wall_force());
  for (std::size_t i = 0; i < fire.particles().size(); ++i)
    {
      EXPECT_NEAR(fire.particles().x[i], lbfgs.particles().x[i], 1e-6);
      EXPECT_NEAR(fire.particles().y[i], lbfgs.particles().y[i], 1e-6);
    }
}

// The stiffness contrast bites once hard disks pair up (hard-hard contacts
// 2500x stiffer than soft-hard ones): load a small crystal into the pattern.
TEST(MinimiserFire, PreconditioningCutsIterations)
{
  const Crystal   crystal = published_crystal(4, 5, 0.0, 1e-2);
  LoadingSettings loading;
  loading.max_strain = 0.25;
  loading.unload     = false;
  long   iterations[2];
  double pairs[2];
  for (const bool preconditioned : {false, true})
    {
      DemSystem system = make_em_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), 0.3);
      MinimiserSettings s;
      s.preconditioned           = preconditioned;
      s.increment                = 0.01;
      s.continue_unconverged     = true; // plain FIRE may run out of budget: count it
      iterations[preconditioned] = run_quasi_static(system, loading, s, {}).iterations;
      pairs[preconditioned]      = system.pair_fraction();
    }
  EXPECT_GT(pairs[1], 0.3); // the pattern formed, with stiff contacts
  EXPECT_LT(iterations[1], iterations[0])
      << "plain " << iterations[0] << ", preconditioned " << iterations[1];
}

TEST(MinimiserRun, UnconvergedStepStopsWithStrainAndResidual)
{
  LoadingSettings loading;
  loading.max_strain = 0.02;
  // The run's one-line error (empty: it converged).
  const auto error_of = [&](const MinimiserSettings &settings) {
    DemSystem system = small_crystal_system(0.0);
    try
      {
        run_quasi_static(system, loading, settings, {});
      }
    catch (const NumericalError &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  MinimiserSettings s;
  s.max_iterations    = 3;
  s.increment         = 0.01;
  const std::string m = error_of(s);
  EXPECT_NE(m.find("did not converge at strain"), std::string::npos) << m;
  EXPECT_NE(m.find("residual"), std::string::npos) << m;
  EXPECT_NE(m.find("raise Minimiser/max iterations"), std::string::npos) << m;
  // FIRE finding no descent says so, not that the budget ran out.
  MinimiserSettings stalling = s;
  stalling.max_iterations    = 1000;
  stalling.max_uphill        = 0;
  const std::string stalled  = error_of(stalling);
  EXPECT_NE(stalled.find("did not converge at strain"), std::string::npos) << stalled;
  EXPECT_NE(stalled.find("without descent"), std::string::npos) << stalled;
  EXPECT_EQ(stalled.find("raise Minimiser/max iterations"), std::string::npos) << stalled;
  EXPECT_NE(stalled.find("try Minimiser/method = lbfgs"), std::string::npos) << stalled;
  // L-BFGS short of a tolerance it cannot reach, and its FIRE polish
  // stalling: no advice to take L-BFGS.
  stalling.method          = MinimiserMethod::lbfgs;
  stalling.tolerance       = 1e-300;
  const std::string polish = error_of(stalling);
  EXPECT_NE(polish.find("its FIRE polish"), std::string::npos) << polish;
  EXPECT_EQ(polish.find("method = lbfgs"), std::string::npos) << polish;
  // With continue unconverged the run goes on and marks the steps.
  DemSystem again        = small_crystal_system(0.0);
  s.continue_unconverged = true;
  long       unmarked = 0, marked = 0;
  EmObserver observer;
  observer.row = [&](const EmRow &r, const DemSystem &) { (r.converged ? unmarked : marked)++; };
  const auto stats = run_quasi_static(again, loading, s, observer);
  EXPECT_EQ(stats.unconverged, marked);
  EXPECT_GT(marked, 0);
}

TEST(MinimiserRun, DemAndMinimiserGiveTheSameStressForTheSameConfiguration)
{
  const Crystal   crystal = published_crystal(4, 5, 0.2, 1e-2);
  DemSystem       em = make_em_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), 0.3);
  DemSettings     dem_settings;
  ContactSettings contact; // friction 0.01, damping: at rest they do nothing
  DemSystem       dem =
      make_dem_system(crystal, {1.05e-9, 2.15e-9}, published_laws(crystal), contact, dem_settings);
  em.measure();
  dem.measure();
  const double gap = em.walls().gap();
  EXPECT_GT(em.row(gap).stress_kPa, 0.1);
  EXPECT_DOUBLE_EQ(em.row(gap).stress_kPa, dem.row(gap).stress_kPa);
  EXPECT_DOUBLE_EQ(em.row(gap).stress_micro_kPa, dem.row(gap).stress_micro_kPa);
  EXPECT_DOUBLE_EQ(em.row(gap).elastic_J, dem.row(gap).elastic_J);
}

// A state gone non-finite is an error, never a row: a particle at NaN
// touches nothing, so its stress alone could look fine.
TEST(MinimiserRun, AStateThatGoesNonFiniteIsAnErrorNotARow)
{
  DemSystem system = small_crystal_system(0.0);
  system.measure();
  const double gap = system.walls().gap();
  EXPECT_NO_THROW(system.row(gap));
  system.particles().x[3] = NAN;
  system.measure();
  EXPECT_TRUE(std::isfinite(system.driven_wall_force())) << "the stress alone looks fine";
  try
    {
      system.row(gap);
      ADD_FAILURE() << "a row of a state with a NaN position";
    }
  catch (const NumericalError &e)
    {
      EXPECT_NE(std::string(e.what()).find("particle 3 at a non-finite position"),
                std::string::npos)
          << e.what();
    }
}
