// `softcrystal fe-crystal` end to end:
//  - scenes/fe-small.prm (4 x 3 + 3 x 2 disks) to 5 % strain and back:
//    the DEM's columns and snapshots, the VTU collection, force balance
//    (bottom-wall = top-wall force within 1.5 % once loaded), a small
//    stabilisation energy;
//  - the same crystal to 25 %: through the pattern transformation, the
//    walls in balance within 1 %, small disks pairing up as in the DEM of
//    the same scene, and the same curve and pairing strain with half the
//    stabilisation;
//  - a 2 x 2 + 1 crystal to 6 %: the same curve under mpirun -np 2 as in
//    one process, and with the stabilisation halved (it does not set the
//    answer);
//  - the same crystal with Newton held to 8 iterations: carried by the
//    raised stabilisation to the same curve (without it the run fails);
//  - `softcrystal run` reruns the FE crystal for a new mu, not for a new
//    loading rate; under mpirun it runs the FE crystal on both ranks and
//    the DEM and the report once, with the files of one process.
#include "common/files.h"
#include "common/prm_text.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <future>
#include <cmath>
#include <filesystem>
#include <regex>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  const std::string exe = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";

  int run(const std::string &command, const fs::path &err)
  {
    const std::string line = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 CI=1 " +
                             command + " > /dev/null 2> '" + err.string() + "'";
    return WEXITSTATUS(std::system(line.c_str()));
  }

  std::vector<double> column(const CsvRows &rows, const std::string &name,
                             const std::string &phase = "")
  {
    std::vector<double> values;
    for (const auto &row : rows.rows)
      if (phase.empty() || row.fields[rows.column("phase")] == phase)
        values.push_back(std::stod(row.fields[rows.column(name)]));
    return values;
  }

  /// fe-small.prm with absolute paths, the settings in `extra` (prm text) set.
  fs::path small_scene(const fs::path &folder, const std::string &crystal, const std::string &extra)
  {
    std::string text = read_file(source_path("scenes/fe-small.prm"));
    text             = std::regex_replace(text, std::regex("materials\\.prm"),
                                          source_path("scenes/materials.prm").string());
    text = std::regex_replace(text, std::regex("\\.\\./results/default/contact-table\\.csv"),
                              source_path("results/default/contact-table.csv").string());
    if (!crystal.empty())
      text = std::regex_replace(text, std::regex("  set nx = 4\n  set ny = 3\n"), crystal);
    const fs::path file = folder / "scene.prm";
    write_file_atomically(file, with_overrides(text, prm_entries(extra)));
    return file;
  }

  /// The 2 x 2 + 1 crystal to 6 % in strain steps of 2 %, `fe_settings`
  /// added to its FE crystal section, run as folder/name/out under
  /// `launcher` (empty: one process); the exit code.
  int run_tiny_crystal(const fs::path &folder, const std::string &name,
                       const std::string &fe_settings, const std::string &launcher = "")
  {
    fs::create_directories(folder / name);
    const fs::path scene =
        small_scene(folder / name, "  set nx = 2\n  set ny = 2\n",
                    "subsection Loading\n  set max strain = 0.06\n  set unload = false\nend\n"
                    "subsection FE crystal\n  set strain step = 0.02\n" +
                        fe_settings + "end\n");
    return run(launcher + exe + " fe-crystal '" + scene.string() + "' --no-pictures --out '" +
                   (folder / name / "out").string() + "'",
               folder / name / "err");
  }
} // namespace

TEST(FeCrystalCommand, SmallCrystalToFivePercentAndBack)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_small";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path scene = small_scene(
      folder, "", "subsection Loading\n  set max strain = 0.05\n  set unload = true\nend\n");
  ASSERT_EQ(
      run(exe + " fe-crystal '" + scene.string() + "' --out '" + (folder / "out").string() + "'",
          folder / "err"),
      0)
      << read_file(folder / "err");
  const fs::path out  = folder / "out";
  const CsvRows  rows = parse_csv(read_file(out / "stress_strain.csv"), "stress_strain.csv");
  EXPECT_EQ(rows.header_line.rfind("strain,stress_kPa,", 0), 0u);
  for (const char *name : {"newton_iterations", "stabilisation_energy_fraction", "pair_fraction"})
    EXPECT_GE(rows.column(name), 0) << name;

  const std::vector<double> strain        = column(rows, "strain", "loading"),
                            top           = column(rows, "stress_kPa", "loading"),
                            bottom        = column(rows, "stress_bottom_kPa", "loading"),
                            side_friction = column(rows, "side_friction_kPa", "loading"),
                            pairs         = column(rows, "pair_fraction", "loading"),
                            stabilisation =
                                column(rows, "stabilisation_energy_fraction", "loading");
  ASSERT_FALSE(strain.empty());
  EXPECT_NEAR(strain.back(), 0.05, 1e-9);
  for (std::size_t k = 0; k < strain.size(); ++k)
    {
      if (strain[k] >= 0.02)
        {
          // Vertical balance: the side walls carry friction (mu = 0.01).
          EXPECT_NEAR((bottom[k] + side_friction[k]) / top[k], 1, 0.015) << "strain " << strain[k];
          EXPECT_GT(side_friction[k], 0) << "strain " << strain[k];
        }
    }
  for (std::size_t k = 1; k < strain.size(); ++k)
    EXPECT_GT(top[k], top[k - 1]) << "strain " << strain[k];
  EXPECT_EQ(pairs.size(), strain.size());
  EXPECT_LT(stabilisation.back(), 0.05);
  const std::vector<double> unloading = column(rows, "strain", "unloading");
  ASSERT_FALSE(unloading.empty());
  EXPECT_NEAR(unloading.back(), 0, 1e-9);
  // Friction and the stabilisation only dissipate: unloading runs below
  // loading at the same strain, and over the cycle the top wall's net work
  // is what they dissipated plus what is still stored.
  const std::vector<double> unloading_stress = column(rows, "stress_kPa", "unloading");
  for (std::size_t u = 0; u + 1 < unloading.size(); ++u)
    for (std::size_t k = 0; k < strain.size(); ++k)
      if (std::abs(strain[k] - unloading[u]) < 1e-9 && strain[k] > 0)
        {
          EXPECT_LT(unloading_stress[u], top[k]) << "strain " << strain[k];
        }
  const auto last = [&](const char *name) { return column(rows, name).back(); };
  EXPECT_GT(last("friction_J"), 0);
  // (Within 1 % of the work at 5 %: the trapezoids' error; measured 0.3 %.)
  const std::vector<double> work = column(rows, "wall_work_J");
  EXPECT_NEAR(last("elastic_J") + last("dissipated_J") + last("friction_J"), last("wall_work_J"),
              0.01 * *std::max_element(work.begin(), work.end()));

  for (const char *label : {"initial", "eps05", "unloaded"})
    {
      EXPECT_TRUE(fs::exists(out / "snapshots" / (std::string(label) + ".csv"))) << label;
      EXPECT_TRUE(fs::exists(out / "vtu" / ("crystal_" + std::string(label) + "_000.pvtu")))
          << label;
    }
  for (const char *name :
       {"vtu/crystal.pvd", "shape_factor.csv", "timing.txt", "stress_strain.png"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  EXPECT_FALSE(
      fs::exists(out / "stress_strain.partial.csv")); // kept only while running or after a failure
  // Snapshot rows: one per disk, the DEM's columns.
  const CsvRows snapshot = parse_csv(read_file(out / "snapshots" / "eps05.csv"), "eps05.csv");
  EXPECT_EQ(snapshot.rows.size(), 18u);
  EXPECT_GE(snapshot.column("x_mm"), 0);
  fs::remove_all(folder);
}

TEST(FeCrystalCommand, SmallCrystalReachesTwentyFivePercentAndPairsUpAsTheDem)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_small_25";
  fs::remove_all(folder);
  fs::create_directories(folder);
  // Coarser than the scene's 0.3 r rims, for CI's time: the same
  // transformation (measured: 25 % in about 3 minutes).
  const auto scene = [&](const std::string &name, const double stabilisation) {
    fs::create_directories(folder / name);
    return small_scene(
        folder / name, "",
        "subsection Loading\n  set max strain = 0.25\n  set unload = false\nend\n"
        "subsection FE crystal\n  set boundary size = 0.4\n  set strain step = 0.0125\n"
        "  set stabilisation = " +
            std::to_string(stabilisation) + "\nend\n");
  };
  // The two FE runs side by side (the test's wall time is CI's longest).
  const auto fe_run = [&](const std::string &name, const double stabilisation) {
    const fs::path prm = scene(name, stabilisation);
    return std::async(std::launch::async, [&folder, name, prm] {
      return run(exe + " fe-crystal '" + prm.string() + "' --no-pictures --out '" +
                     (folder / name / "out").string() + "'",
                 folder / name / "err");
    });
  };
  auto full = fe_run("fe", 0.05), halved = fe_run("half", 0.025);
  ASSERT_EQ(full.get(), 0) << read_file(folder / "fe" / "err");
  ASSERT_EQ(halved.get(), 0) << read_file(folder / "half" / "err");
  ASSERT_EQ(run(exe + " dem '" + scene("dem", 0.05).string() + "' --no-pictures --out '" +
                    (folder / "dem" / "out").string() + "'",
                folder / "dem" / "err"),
            0)
      << read_file(folder / "dem" / "err");
  const CsvRows fe   = parse_csv(read_file(folder / "fe" / "out" / "stress_strain.csv"), "fe");
  const CsvRows half = parse_csv(read_file(folder / "half" / "out" / "stress_strain.csv"), "half");
  const CsvRows dem  = parse_csv(read_file(folder / "dem" / "out" / "stress_strain.csv"), "dem");
  const std::vector<double> strain = column(fe, "strain"), top = column(fe, "stress_kPa"),
                            bottom        = column(fe, "stress_bottom_kPa"),
                            pairs         = column(fe, "pair_fraction"),
                            side_friction = column(fe, "side_friction_kPa"),
                            stabilisation = column(fe, "stabilisation_energy_fraction");
  ASSERT_FALSE(strain.empty());
  EXPECT_NEAR(strain.back(), 0.25, 1e-9);
  for (std::size_t k = 0; k < strain.size(); ++k)
    {
      if (strain[k] >= 0.02)
        {
          EXPECT_NEAR((bottom[k] + side_friction[k]) / top[k], 1, 0.01) << "strain " << strain[k];
        }
    }
  for (std::size_t k = 1; k < strain.size(); ++k)
    EXPECT_GT(top[k], top[k - 1]) << "strain " << strain[k];
  EXPECT_LT(stabilisation.back(), 0.05);
  // No pairs before the transformation, pairs at 25 %: in both models.
  const std::vector<double> dem_pairs = column(dem, "pair_fraction", "loading");
  ASSERT_FALSE(dem_pairs.empty());
  EXPECT_EQ(pairs.front(), 0.0);
  EXPECT_EQ(dem_pairs.front(), 0.0);
  EXPECT_GT(dem_pairs.back(), 0.3);
  EXPECT_GT(pairs.back(), 0.3);
  EXPECT_TRUE(fs::exists(folder / "fe" / "out" / "snapshots" / "eps25.csv"));
  // Half the stabilisation, through the transformation: the same curve
  // and the pairs at the same strain.  Measured with the PTFE disks rigid
  // (the default): within 1.0 % at every state but one, 6.25 %, in the
  // snap at 5-6.25 %, where the stabilisation's viscous force holds 3.3 %
  // of the stress (meshed PTFE disks: within 0.6 % everywhere).
  const std::vector<double> half_top   = column(half, "stress_kPa"),
                            half_pairs = column(half, "pair_fraction");
  ASSERT_EQ(half_top.size(), top.size());
  unsigned off_by_more_than_1_5_percent = 0;
  for (std::size_t k = 1; k < top.size(); ++k)
    {
      EXPECT_NEAR(half_top[k] / top[k], 1, 0.04) << "strain " << strain[k];
      off_by_more_than_1_5_percent += std::abs(half_top[k] / top[k] - 1) > 0.015;
      EXPECT_EQ(half_pairs[k] > 0.3, pairs[k] > 0.3) << "strain " << strain[k];
    }
  EXPECT_LE(off_by_more_than_1_5_percent, 1u);
  fs::remove_all(folder);
}

TEST(FeCrystalCommand, TwoRanksAndHalfTheStabilisationGiveTheSameCurve)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_ranks";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const auto curve = [&](const std::string &name, const std::string &launcher,
                         const double stabilisation) {
    EXPECT_EQ(run_tiny_crystal(folder, name,
                               "  set stabilisation = " + std::to_string(stabilisation) + "\n",
                               launcher),
              0)
        << read_file(folder / name / "err");
    const fs::path file = folder / name / "out" / "stress_strain.csv";
    if (!fs::exists(file))
      return std::vector<double>();
    // The top wall is the only source of energy: the strain energy never
    // exceeds its work (a state that did was a folded disk, 20x the work,
    // from an extrapolated relaxation; it went unseen for a session).
    const auto                table      = parse_csv(read_file(file), file.string());
    const std::vector<double> elastic    = column(table, "elastic_J"),
                              work       = column(table, "wall_work_J"),
                              dissipated = column(table, "dissipated_J"),
                              friction   = column(table, "friction_J");
    for (std::size_t k = 1; k < elastic.size(); ++k)
      {
        EXPECT_LE(elastic[k], work[k]) << name << " state " << k;
        EXPECT_NEAR((elastic[k] + dissipated[k] + friction[k]) / work[k], 1, 0.1)
            << name << " state " << k;
        EXPECT_GT(friction[k], 0) << name << " state " << k; // the scene's mu = 0.01, as the DEM's
      }
    return column(table, "stress_kPa");
  };
  const std::vector<double> one  = curve("one", "", 0.01);
  const std::vector<double> two  = curve("two", "mpirun -np 2 --oversubscribe ", 0.01);
  const std::vector<double> half = curve("half", "", 0.005);
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), one.size());
  ASSERT_EQ(half.size(), one.size());
  for (std::size_t k = 1; k < one.size(); ++k)
    {
      // Two ranks: the same equations, assembled in another order, and the
      // same sub-steps; Newton stops at a residual <= 1e-4 of the top-wall
      // force (equilibrium tolerance), so the curves agree to that.
      EXPECT_NEAR(two[k] / one[k], 1, 1e-4) << k;
      // Half the stabilisation: the answer moves by less than 2 %.
      if (k >= 2)
        {
          EXPECT_NEAR(half[k] / one[k], 1, 0.02) << k;
        }
    }
  fs::remove_all(folder);
}

TEST(FeCrystalCommand, SubStepsThatFailAreCarriedByRaisedStabilisationToTheSameCurve)
{
  // The 2 x 2 + 1 crystal to 6 % in sub-steps of 2 %, Newton held to 8
  // iterations and no step cuts: without raising the stabilisation the
  // run fails at 2 -> 4 %; raised (x 4, 16, 64, then lowered again about
  // the states reached) it must end at the unrestricted run's states.
  // Measured: within 0.07 %.  (With the PTFE disk meshed the unrestricted
  // run itself raised it once, from 4 to 6 %, where the crystal snaps: its
  // stress doubles; with it rigid, the default, it passes unraised.)
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_raised";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const std::string restricted = "  set max newton iterations = 8\n  set max step cuts = 0\n";
  ASSERT_EQ(run_tiny_crystal(folder, "free", ""), 0) << read_file(folder / "free" / "err");
  EXPECT_EQ(run_tiny_crystal(folder, "never", restricted + "  set max stabilisation raises = 0\n"),
            1);
  EXPECT_NE(read_file(folder / "never" / "err").find("no convergence from strain 0.02 to 0.04"),
            std::string::npos)
      << read_file(folder / "never" / "err");
  ASSERT_EQ(run_tiny_crystal(folder, "raised", restricted), 0)
      << read_file(folder / "raised" / "err");

  const auto table = [&](const std::string &name) {
    const fs::path file = folder / name / "out" / "stress_strain.csv";
    return parse_csv(read_file(file), file.string());
  };
  const CsvRows             free = table("free"), raised = table("raised");
  const std::vector<double> free_stress     = column(free, "stress_kPa"),
                            raised_stress   = column(raised, "stress_kPa"),
                            raised_bottom   = column(raised, "stress_bottom_kPa"),
                            raised_friction = column(raised, "side_friction_kPa");
  ASSERT_EQ(free_stress.size(), 4u);
  ASSERT_EQ(raised_stress.size(), free_stress.size());
  for (std::size_t k = 1; k < free_stress.size(); ++k)
    {
      EXPECT_NEAR(raised_stress[k] / free_stress[k], 1, 2e-3) << "state " << k;
      // The walls balance: top = bottom + the side walls' friction.
      EXPECT_NEAR((raised_bottom[k] + raised_friction[k]) / raised_stress[k], 1, 0.01)
          << "state " << k;
    }
  const std::vector<double> raised_substeps = column(raised, "raised_substeps"),
                            fraction        = column(raised, "stabilisation_energy_fraction");
  EXPECT_GE(std::accumulate(raised_substeps.begin(), raised_substeps.end(), 0.0), 2.0);
  // The raised stabilisation dissipates more on the way (measured 41 % of
  // the strain energy at 6 % with the PTFE disk rigid, 21 % meshed): the
  // path, not the states.
  EXPECT_LT(fraction.back(), 0.5);
  fs::remove_all(folder);
}

TEST(FeCrystalCommand, TheRunRerunsTheFeCrystalWhenFrictionChangesNotWhenTheLoadingRateDoes)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_cache";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const auto run_with = [&](const std::string &friction, const std::string &speed,
                            const std::string &fe_settings = "") {
    small_scene(
        folder, "  set nx = 2\n  set ny = 2\n",
        "subsection Loading\n  set max strain = 0.02\n  set unload = false\n  set wall speed = " +
            speed + "\nend\nsubsection Contact\n  set friction = " + friction +
            "\nend\nsubsection FE crystal\n  set strain step = 0.02\n" + fe_settings +
            "end\n"
            "subsection Output\n  set stages = fe-crystal\nend\n");
    const std::string line =
        "cd '" + folder.string() + "' && CI=1 " + exe + " run scene.prm --no-pictures > log 2> err";
    EXPECT_EQ(WEXITSTATUS(std::system(line.c_str())), 0) << read_file(folder / "err");
    return read_file(folder / "log");
  };
  EXPECT_NE(run_with("0.01", "1").find("stage fe-crystal: ran"), std::string::npos);
  EXPECT_NE(run_with("0.01", "2").find("stage fe-crystal: skipped"),
            std::string::npos); // the DEM's only
  EXPECT_NE(run_with("0.02", "2").find("stage fe-crystal: ran"), std::string::npos); // the FE's too
  // Every solver setting of the scene's FE crystal section is in its key
  // (each run changes one more).
  std::string settings;
  for (const char *setting :
       {"  set max newton iterations = 40\n", "  set max stabilisation raises = 2\n",
        "  set max step cuts = 6\n", "  set penetration tolerance = 0.02\n"})
    {
      settings += setting;
      EXPECT_NE(run_with("0.02", "2", settings).find("stage fe-crystal: ran"), std::string::npos)
          << setting;
    }
  fs::remove_all(folder);
}

TEST(FeCrystalCommand, TheRunUnderMpirunRunsTheFeCrystalOnAllRanksAndTheRestOnce)
{
  // `mpirun -np 2 softcrystal run`: the FE crystal on both ranks, the DEM
  // and the report on rank 0 alone (two ranks writing one DEM folder
  // would race), one stage summary; the same files as one process.
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_mpirun";
  fs::remove_all(folder);
  const auto run_in = [&](const std::string &name, const std::string &launcher) {
    const fs::path dir = folder / name;
    fs::create_directories(dir);
    small_scene(dir, "  set nx = 2\n  set ny = 2\n",
                "subsection Loading\n  set max strain = 0.02\n  set unload = false\nend\n"
                "subsection FE crystal\n  set strain step = 0.02\nend\n"
                "subsection Output\n  set stages = dem, fe-crystal\nend\n");
    const std::string line =
        "cd '" + dir.string() +
        "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 CI=1 " + launcher + exe +
        " run scene.prm --no-pictures --out out > log 2> err";
    EXPECT_EQ(WEXITSTATUS(std::system(line.c_str())), 0) << read_file(dir / "err");
    return dir;
  };
  const fs::path    one = run_in("one", ""), two = run_in("two", "mpirun -np 2 --oversubscribe ");
  const std::string log   = read_file(two / "log");
  const auto        count = [&](const std::string &text) {
    std::size_t n = 0;
    for (std::size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count("stage dem: ran"), 1u) << log;
  EXPECT_EQ(count("stage fe-crystal: ran"), 1u) << log;
  EXPECT_EQ(count("stage summary"), 1u) << log;
  EXPECT_NE(read_file(two / "out" / "fe-crystal" / "timing.txt").find("ranks: 2"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(two / "out" / "REPORT.md"));
  EXPECT_TRUE(fs::exists(two / "out" / "comparison.csv"));
  // The DEM ran once, as in one process: the same file, bit for bit.
  EXPECT_EQ(read_file(two / "out" / "dem" / "stress_strain.csv"),
            read_file(one / "out" / "dem" / "stress_strain.csv"));
  const auto stress = [](const fs::path &dir) {
    const fs::path file = dir / "out" / "fe-crystal" / "stress_strain.csv";
    return column(parse_csv(read_file(file), file.string()), "stress_kPa");
  };
  const std::vector<double> fe_one = stress(one), fe_two = stress(two);
  ASSERT_EQ(fe_one.size(), 2u);
  ASSERT_EQ(fe_two.size(), fe_one.size());
  EXPECT_NEAR(fe_two[1] / fe_one[1], 1, 1e-4); // the equilibrium tolerance, as above
  // A second run under mpirun skips every stage on every rank.
  run_in("two", "mpirun -np 2 --oversubscribe ");
  EXPECT_NE(read_file(two / "log").find("stage fe-crystal: skipped"), std::string::npos);
  EXPECT_NE(read_file(two / "log").find("stage dem: skipped"), std::string::npos);
  fs::remove_all(folder);
}

TEST(FeCrystalCommand, BesideAMultiContactModelTheRunComparesThePairLawWithTheFeToo)
{
  // A multi-contact scene with the FE crystal: the stages dem-pair and
  // em-pair run the same DEM and minimiser with the pair law, and the
  // comparison and the report show both models against the FE.  Under the
  // pair law they do not run, and their folders left from before are not
  // read.
  const fs::path folder = fs::temp_directory_path() / "softcrystal_fe_both_models";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const auto run_with = [&](const std::string &model) {
    small_scene(folder, "  set nx = 2\n  set ny = 2\n",
                "subsection Loading\n  set max strain = 0.04\n  set unload = false\nend\n"
                "subsection Contact\n  set model = " +
                    model +
                    "\n  set coupling saturation = 1\nend\n"
                    "subsection FE crystal\n  set strain step = 0.02\nend\n"
                    "subsection Output\n  set stages = dem, em, fe-crystal\nend\n");
    const std::string line = "cd '" + folder.string() + "' && CI=1 " + exe +
                             " run scene.prm --no-pictures --out out > log 2> err";
    EXPECT_EQ(WEXITSTATUS(std::system(line.c_str())), 0) << read_file(folder / "err");
    return read_file(folder / "log");
  };
  const std::string multi = run_with("multi-contact");
  for (const char *stage : {"dem", "em", "dem-pair", "em-pair", "fe-crystal"})
    EXPECT_NE(multi.find("stage " + std::string(stage) + ": ran"), std::string::npos)
        << stage << "\n"
        << multi;
  const fs::path out        = folder / "out";
  const CsvRows  comparison = parse_csv(read_file(out / "comparison.csv"), "comparison.csv");
  ASSERT_EQ(comparison.rows.size(), 3u); // 0, 2, 4 %
  const auto value = [&](const CsvRows &rows, const std::size_t k, const char *name) {
    const std::string &field = rows.rows[k].fields[rows.column(name)];
    return field.empty() ? NAN : std::stod(field);
  };
  // The pair-law columns are the pair-law stages' curves at the FE states
  // (the FE's strains are among the minimiser's increments: exactly), and
  // the coupled disks are stiffer than independent contacts.
  const CsvRows em_pair =
      parse_csv(read_file(out / "em-pair" / "stress_strain.csv"), "em-pair stress_strain.csv");
  const auto em_pair_at = [&](const double strain) -> double {
    for (std::size_t k = 0; k < em_pair.rows.size(); ++k)
      if (std::abs(value(em_pair, k, "strain") - strain) < 1e-9)
        return value(em_pair, k, "stress_kPa");
    ADD_FAILURE() << "no minimiser increment at strain " << strain;
    return NAN;
  };
  for (std::size_t k = 1; k < 3; ++k)
    {
      EXPECT_GT(value(comparison, k, "em_kPa"), 1.05 * value(comparison, k, "em_pair_kPa"));
      EXPECT_GT(value(comparison, k, "dem_kPa"), 1.05 * value(comparison, k, "dem_pair_kPa"));
      EXPECT_NEAR(value(comparison, k, "em_pair_vs_fe"),
                  value(comparison, k, "em_pair_kPa") / value(comparison, k, "fe_kPa") - 1, 1e-5);
      const double minimised = em_pair_at(value(comparison, k, "strain"));
      EXPECT_NEAR(value(comparison, k, "em_pair_kPa"), minimised, 1e-5 * minimised);
    }
  EXPECT_NE(read_file(out / "em-pair" / "provenance.txt").find("contact model: pair"),
            std::string::npos);
  const std::string summary = read_file(out / "comparison.txt");
  EXPECT_NE(summary.find("minimiser with the pair law vs FE: "), std::string::npos) << summary;
  EXPECT_NE(summary.find("contact model: multi-contact"), std::string::npos) << summary;
  const std::string report = read_file(out / "REPORT.md");
  EXPECT_NE(report.find("| (DEM, pair law - FE) / FE | (minimiser, pair law - FE) / FE |"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("## DEM with the pair law"), std::string::npos);

  // The pair law alone: no twins, their old folders not read, the FE kept.
  const std::string pair = run_with("pair");
  EXPECT_EQ(pair.find("stage dem-pair"), std::string::npos) << pair;
  EXPECT_NE(pair.find("stage fe-crystal: skipped"), std::string::npos) << pair;
  const CsvRows alone = parse_csv(read_file(out / "comparison.csv"), "comparison.csv");
  for (std::size_t k = 1; k < 3; ++k)
    {
      EXPECT_TRUE(std::isnan(value(alone, k, "dem_pair_kPa")));
      EXPECT_NEAR(value(alone, k, "em_kPa"), value(comparison, k, "em_pair_kPa"),
                  1e-9 * value(comparison, k, "em_pair_kPa"));
    }
  EXPECT_EQ(read_file(out / "comparison.txt").find("pair law vs FE"), std::string::npos);
  EXPECT_EQ(read_file(out / "REPORT.md").find("pair law - FE"), std::string::npos);
  fs::remove_all(folder);
}
