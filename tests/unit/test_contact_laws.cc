// One generic driver for every contact law (LAMMPS unittest/force-styles:
// one driver, one data file per case).  Each file in tests/data/laws/ names a
// law and its parameters; for each, at each listed overlap d:
//   f(d) = dphi/dd and kn(d) = df/dd by central differences (energy is the
//   primitive), response() and force_and_stiffness() equal the single calls,
//   phi = f = kn = 0 for d <= 0, onset_stiffness() = lim kn(d) as d -> 0+,
//   the table-row parameters rebuild the same law;
// and, through the DEM's one contact loop: the force on every particle of a
// small compressed packing is -dU/dx of the loop's energy (pairs and walls),
// and the DEM and the minimiser give the same stress and energy on the same
// static configuration.
#include "common/files.h"
#include "dem/disk_compliance.h"
#include "dem/minimiser.h"
#include "dem_helpers.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;
using namespace softcrystal;
using namespace softcrystal::testing;

namespace
{
  struct LawCase
  {
    std::string                        name;
    std::map<std::string, std::string> entries;
    std::vector<double>                overlaps;
  };
  void PrintTo(const LawCase &c, std::ostream *os) { *os << c.name; }

  std::vector<LawCase> law_cases()
  {
    std::vector<LawCase> cases;
    for (const auto &entry : fs::directory_iterator(source_path("tests/data/laws")))
      {
        if (entry.path().extension() != ".law")
          continue;
        LawCase c;
        c.name = entry.path().stem().string();
        for (char &ch : c.name)
          if (ch == '-')
            ch = '_';
        std::istringstream in(read_file(entry.path()));
        for (std::string line; std::getline(in, line);)
          {
            line = trim(line);
            if (line.empty() || line[0] == '#')
              continue;
            const auto eq                       = line.find('=');
            c.entries[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
          }
        std::istringstream values(c.entries.at("overlaps"));
        for (double d; values >> d;)
          c.overlaps.push_back(d);
        cases.push_back(c);
      }
    std::sort(cases.begin(), cases.end(),
              [](const LawCase &a, const LawCase &b) { return a.name < b.name; });
    return cases;
  }

  template <class Law>
  Law law_of(const LawCase &c)
  {
    std::array<double, 3> values{};
    const auto            names = Law::parameter_names();
    for (std::size_t k = 0; k < names.size(); ++k)
      values[k] = std::stod(c.entries.at(names[k]));
    return Law::from_parameters(values);
  }

  /// Central difference of g at d with a step that suits d's scale.
  template <class G>
  double derivative(const G &g, const double d)
  {
    const double h = 1e-5 * d;
    return (g(d + h) - g(d - h)) / (2 * h);
  }

  /// A 2 x 2 + 1 packing of the case's law, compressed between walls.
  Particles packing() { return two_by_two_plus_one(); }

  /// Walls that press on the outer disks (overlaps 0.02-0.04 mm).
  Domain tight_box() { return Domain::box({3.99, 3.98}); }

  /// The contact models the loop offers: the pair law alone, and the
  /// multi-contact model (multi_contact.h) on top of it, with disks as
  /// soft as real ones against their pair laws (E' t = 2.5 x the law's
  /// stiffness at 0.1 mm), so that the coupling changes the forces by
  /// several per cent; and that model with its coupling saturated (a small
  /// F0, so that the saturated loads differ from the forces: F = -dE/dx
  /// must still hold); and the saturated model with its kernel seen from the
  /// centre (the first model's frame, disk_compliance.h).
  const std::vector<std::string> models = {"pair", "multi-contact", "multi-contact saturated",
                                           "multi-contact saturated centre"};

  LawSet laws_of(const LawCase &c, const std::string &model)
  {
    const PowerLawContact law  = law_of<PowerLawContact>(c);
    LawSet                laws = uniform_laws(law);
    if (model != "pair")
      {
        const DiskCompliance disk{2.5 * law.stiffness(0.1), 0.49};
        laws.multi_contact.enabled   = true;
        laws.multi_contact.disk      = {disk, disk};
        laws.multi_contact.thickness = 1;
        laws.multi_contact.reach     = 0.05;
        if (model.rfind("multi-contact saturated", 0) == 0)
          laws.multi_contact.saturation = 0.05; // F0 = 0.05 E' t R: u' well below 1 here
        if (model == "multi-contact saturated centre")
          laws.multi_contact.frame = KernelFrame::centre;
      }
    return laws;
  }

  /// The packing in its box with the case's law everywhere, frictionless
  /// and undamped: its forces are the gradient of its energy.
  DemSystem frictionless_packing(const LawCase &c, const std::string &model)
  {
    ForceSettings frictionless;
    frictionless.friction      = 0;
    frictionless.damping_ratio = 0;
    return DemSystem(packing(), tight_box(), laws_of(c, model), frictionless, 0.2);
  }
} // namespace

class ContactLaw : public ::testing::TestWithParam<LawCase>
{
};

void expect_force_is_minus_energy_gradient(DemSystem system);
void expect_dem_and_minimiser_agree(const LawCase &c, const std::string &model);

TEST_P(ContactLaw, ForceAndStiffnessAreDerivativesOfTheEnergy)
{
  const PowerLawContact law = law_of<PowerLawContact>(GetParam());
  for (const double d : GetParam().overlaps)
    {
      const double force = law.force(d), stiffness = law.stiffness(d);
      ASSERT_GT(force, 0) << "d = " << d << ": a law must repel";
      EXPECT_NEAR(derivative([&](double x) { return law.energy(x); }, d), force, 1e-7 * force)
          << "d = " << d;
      EXPECT_NEAR(derivative([&](double x) { return law.force(x); }, d), stiffness,
                  1e-7 * stiffness)
          << "d = " << d;
      const ContactResponse   r  = law.response(d);
      const ForceAndStiffness fs = law.force_and_stiffness(d);
      EXPECT_DOUBLE_EQ(r.energy, law.energy(d));
      EXPECT_DOUBLE_EQ(r.force, force);
      EXPECT_DOUBLE_EQ(r.stiffness, stiffness);
      EXPECT_DOUBLE_EQ(fs.force, force);
      EXPECT_DOUBLE_EQ(fs.stiffness, stiffness);
    }
}

TEST_P(ContactLaw, NothingWithoutOverlapAndTheOnsetIsTheLimit)
{
  const PowerLawContact law = law_of<PowerLawContact>(GetParam());
  for (const double d : {0.0, -1e-9, -0.5})
    {
      EXPECT_EQ(law.energy(d), 0);
      EXPECT_EQ(law.force(d), 0);
      EXPECT_EQ(law.stiffness(d), 0);
      EXPECT_EQ(law.response(d).force, 0);
    }
  const double tiny = 1e-12;
  EXPECT_NEAR(law.stiffness(tiny), law.onset_stiffness(), 1e-5 * law.stiffness(1e-2) + 1e-12);
}

TEST_P(ContactLaw, TableParametersRebuildTheSameLaw)
{
  const PowerLawContact law   = law_of<PowerLawContact>(GetParam());
  const PowerLawContact again = PowerLawContact::from_parameters(law.parameters());
  for (const double d : GetParam().overlaps)
    EXPECT_EQ(law.energy(d), again.energy(d));
  EXPECT_FALSE(law.describe().empty());
  EXPECT_EQ(law.describe().find('\n'), std::string::npos) << "one line";
}

// The one contact loop, with this law on every pair and wall: the force on
// each particle is minus the gradient of the loop's own energy, with each
// contact model.
TEST_P(ContactLaw, TheContactLoopsForceIsMinusTheGradientOfItsEnergy)
{
  for (const std::string &model : models)
    {
      SCOPED_TRACE(model);
      expect_force_is_minus_energy_gradient(frictionless_packing(GetParam(), model));
    }
}

void expect_force_is_minus_energy_gradient(DemSystem system)
{
  system.measure();
  ASSERT_GT(system.summary().contacts, 8) << "pairs and walls both loaded";
  const Particles at_rest = system.particles();
  const double    h       = 1e-7;
  const auto      energy  = [&](std::size_t i, bool along_x, double shift) {
    Particles &p = system.particles();
    p            = at_rest;
    (along_x ? p.x[i] : p.y[i]) += shift;
    return system.measure().elastic_energy;
  };
  for (std::size_t i = 0; i < at_rest.size(); ++i)
    for (const bool along_x : {true, false})
      {
        const double gradient = (energy(i, along_x, h) - energy(i, along_x, -h)) / (2 * h);
        system.particles()    = at_rest;
        system.measure();
        const double force = along_x ? system.particles().fx[i] : system.particles().fy[i];
        const double scale = std::abs(system.summary().normal_force_sum) / 4;
        EXPECT_NEAR(force, -gradient, 1e-5 * scale) << "particle " << i << (along_x ? " x" : " y");
      }
}

// The DEM and the minimiser share the loop: on the same static configuration
// they give the same stress and energy, and the minimiser's state is one the
// DEM holds at rest (no net force beyond the minimiser's tolerance); with
// each contact model.
TEST_P(ContactLaw, TheDemAndTheMinimiserAgreeOnAStaticConfiguration)
{
  for (const std::string &model : models)
    {
      SCOPED_TRACE(model);
      expect_dem_and_minimiser_agree(GetParam(), model);
    }
}

void expect_dem_and_minimiser_agree(const LawCase &c, const std::string &model)
{
  DemSystem         em   = frictionless_packing(c, model);
  const LawSet      laws = laws_of(c, model);
  MinimiserSettings settings;
  settings.tolerance           = 1e-9;
  const MinimiserResult result = minimise(em, settings);
  ASSERT_TRUE(result.converged) << "residual " << result.residual;
  em.measure();

  ForceSettings damped; // friction and damping: at rest they add nothing
  damped.friction      = 0.3;
  damped.damping_ratio = 0.2;
  DemSystem dem(em.particles(), tight_box(), laws, damped, 0.2);
  for (int k = 0; k < 10; ++k)
    dem.step(1e-3 * dem.critical_step());
  dem.measure();
  const double gap = em.walls().gap();
  EXPECT_NEAR(dem.row(gap).stress_kPa, em.row(gap).stress_kPa, 1e-6 * em.row(gap).stress_kPa);
  EXPECT_NEAR(dem.row(gap).elastic_J, em.row(gap).elastic_J, 1e-6 * em.row(gap).elastic_J);
  const double mean = dem.summary().normal_force_sum / dem.summary().contacts;
  for (std::size_t i = 0; i < dem.particles().size(); ++i)
    EXPECT_LT(std::hypot(dem.particles().fx[i], dem.particles().fy[i]), 1e-6 * mean) << i;
}

INSTANTIATE_TEST_SUITE_P(Cases, ContactLaw, ::testing::ValuesIn(law_cases()),
                         [](const auto &info) { return info.param.name; });
