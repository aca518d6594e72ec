// `softcrystal run`: stages skip when their inputs are unchanged, a change
// of the loading rate reruns only the DEM, a run killed during a stage
// resumes at that stage and ends with the same results as an uninterrupted
// run (half-written stage folders never look finished), and --convergence
// puts error against run time of every stage into the report.  Which source
// edits change which stage's code hash: tests/cmake/stage_code_versions.cmake.
#include "common/files.h"
#include "common/prm_text.h"
#include "common/version.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  const std::string binary = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";

  fs::path prepare(const std::string &name, const std::string &speed)
  {
    const fs::path folder = fs::temp_directory_path() / ("softcrystal_run_" + name);
    fs::remove_all(folder);
    fs::create_directories(folder);
    for (const std::string f : {"materials.prm", "published-table.csv"})
      fs::copy_file(source_path("scenes/" + f), folder / f);
    std::ofstream(folder / "small.prm") << with_overrides(
        read_file(source_path("scenes/chi053.prm")), {{"Crystal/nx", "4"},
                                                      {"Crystal/ny", "5"},
                                                      {"Loading/wall speed", speed},
                                                      {"Minimiser/increment", "0.01"}});
    return folder;
  }

  std::string run(const fs::path &folder)
  {
    const std::string log    = (folder / "run.log").string();
    const int         status = std::system(("cd '" + folder.string() + "' && '" + binary +
                                    "' run small.prm --no-pictures > '" + log + "' 2>&1")
                                               .c_str());
    EXPECT_EQ(WEXITSTATUS(status), 0) << read_file(log);
    return read_file(log);
  }

  bool stage_line(const std::string &log, const std::string &stage, const std::string &what)
  {
    return log.find("stage " + stage + ": " + what) != std::string::npos;
  }
} // namespace

TEST(Run, SkipsUnchangedStagesAndRerunsOnlyWhatAChangeTouches)
{
  const fs::path    folder = prepare("cache", "20");
  const std::string first  = run(folder);
  EXPECT_TRUE(stage_line(first, "dem", "ran")) << first;
  EXPECT_TRUE(stage_line(first, "em", "ran")) << first;
  EXPECT_TRUE(fs::exists(folder / "out/small/REPORT.md"));
  // The report and the DEM's and the minimiser's provenance name the
  // contact model used.
  EXPECT_NE(
      read_file(folder / "out/small/REPORT.md")
          .find("Contact model of the DEM and the minimiser: pair: each contact its pair law"),
      std::string::npos);
  for (const char *stage : {"dem", "em"})
    EXPECT_NE(
        read_file(folder / "out/small" / stage / "provenance.txt").find("contact model: pair"),
        std::string::npos)
        << stage;
  const std::string dem_before = read_file(folder / "out/small/dem/stress_strain.csv");

  // Tests assert what ran, never how long it took (a loaded or sanitized
  // machine is slower): every stage skipped, the results untouched.
  const std::string second = run(folder);
  EXPECT_TRUE(stage_line(second, "table", "skipped")) << second;
  EXPECT_TRUE(stage_line(second, "dem", "skipped")) << second;
  EXPECT_TRUE(stage_line(second, "em", "skipped")) << second;
  EXPECT_EQ(read_file(folder / "out/small/dem/stress_strain.csv"), dem_before);

  // The loading rate matters to the DEM only.
  std::string scene = read_file(folder / "small.prm");
  scene.replace(scene.rfind("set wall speed = 20"), 19, "set wall speed = 25");
  std::ofstream(folder / "small.prm") << scene;
  const std::string third = run(folder);
  EXPECT_TRUE(stage_line(third, "dem", "ran")) << third;
  EXPECT_TRUE(stage_line(third, "em", "skipped")) << third;
  EXPECT_NE(read_file(folder / "out/small/dem/stress_strain.csv"), dem_before);

  // A material constant reaches both (it changes the masses of the DEM and,
  // through the table, would change the FE rows).
  std::string materials = read_file(folder / "materials.prm");
  materials.replace(materials.find("1.05e-9"), 7, "1.10e-9");
  std::ofstream(folder / "materials.prm") << materials;
  const std::string fourth = run(folder);
  EXPECT_TRUE(stage_line(fourth, "dem", "ran")) << fourth;
  EXPECT_TRUE(stage_line(fourth, "em", "ran")) << fourth;
  fs::remove_all(folder);
}

// A stage is trusted only while its result files are as it wrote them: a
// truncated or deleted result reruns its stage (and the report keeps every
// section), the others stay cached.
TEST(Run, AStageWhoseResultFilesChangedOrWentMissingRunsAgain)
{
  const fs::path folder = prepare("integrity", "20");
  run(folder);
  const fs::path    results = folder / "out/small";
  const std::string dem     = read_file(results / "dem/stress_strain.csv");
  const std::string em      = read_file(results / "em/stress_strain.csv");
  write_file_atomically(results / "dem/stress_strain.csv", dem.substr(0, dem.size() / 2));
  fs::remove(results / "em/stress_strain.csv");
  const std::string again = run(folder);
  EXPECT_TRUE(stage_line(again, "table", "skipped")) << again;
  EXPECT_TRUE(stage_line(again, "dem", "ran")) << again;
  EXPECT_TRUE(stage_line(again, "em", "ran")) << again;
  EXPECT_EQ(read_file(results / "dem/stress_strain.csv"), dem);
  EXPECT_EQ(read_file(results / "em/stress_strain.csv"), em);
  EXPECT_NE(read_file(results / "REPORT.md").find("## Energy minimisation"), std::string::npos);
  // Restored, they are trusted again.
  EXPECT_TRUE(stage_line(run(folder), "dem", "skipped"));
  fs::remove_all(folder);
}

// Two runs into one output folder: the second is refused at once and names
// the first; the first finishes with every file.
TEST(Run, ASecondRunIntoTheSameFolderIsRefusedWhileTheFirstRuns)
{
  const fs::path    folder    = prepare("locked", "4");
  const std::string first_log = (folder / "first.log").string();
  const std::string started   = "cd '" + folder.string() + "' && ('" + binary +
                              "' run small.prm --no-pictures > '" + first_log +
                              "' 2>&1 & echo $! > pid)";
  ASSERT_EQ(std::system(started.c_str()), 0);
  // Wait for the first to hold the lock (it writes its pid into the lock file).
  const fs::path lock = folder / "out/small/.softcrystal.lock";
  for (int k = 0; k < 200 && !(fs::exists(lock) && fs::file_size(lock) > 0); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  const std::string second_log = (folder / "second.log").string();
  const int         status     = std::system(("cd '" + folder.string() + "' && '" + binary +
                                  "' run small.prm --no-pictures > '" + second_log + "' 2>&1")
                                                 .c_str());
  const std::string second     = read_file(second_log);
  EXPECT_EQ(WEXITSTATUS(status), 2) << second;
  EXPECT_NE(second.find("in use by another softcrystal run (pid "), std::string::npos) << second;
  const std::string pid = trim(read_file(folder / "pid"));
  std::system(("while kill -0 " + pid + " 2>/dev/null; do sleep 0.05; done").c_str());
  EXPECT_TRUE(fs::exists(folder / "out/small/dem/stress_strain.csv")) << read_file(first_log);
  EXPECT_TRUE(fs::exists(folder / "out/small/em/stress_strain.csv")) << read_file(first_log);
  fs::remove_all(folder);
}

TEST(Run, KilledDuringAStageResumesThereWithTheSameResult)
{
  const fs::path reference = prepare("reference", "4");
  run(reference);
  const std::string expected = read_file(reference / "out/small/dem/stress_strain.csv");

  const fs::path    folder   = prepare("killed", "4");
  const std::string pid_file = (folder / "pid").string();
  std::system(("cd '" + folder.string() + "' && ('" + binary +
               "' run small.prm --no-pictures > run.log 2>&1 & echo $! > '" + pid_file + "')")
                  .c_str());
  // Wait until the DEM stage has started, then terminate the run.
  for (int k = 0; k < 200 && !fs::exists(folder / "out/small/dem.partial"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string pid = read_file(pid_file);
  std::system(("kill -TERM " + pid + "; while kill -0 " + pid + " 2>/dev/null; do sleep 0.05; done")
                  .c_str());
  ASSERT_TRUE(fs::exists(folder / "out/small/table/stage.key"));
  EXPECT_FALSE(fs::exists(folder / "out/small/dem/stage.key"))
      << "the DEM stage finished before the kill: make it longer";

  const std::string resumed = run(folder);
  EXPECT_TRUE(stage_line(resumed, "table", "skipped")) << resumed;
  EXPECT_TRUE(stage_line(resumed, "dem", "ran")) << resumed;
  EXPECT_FALSE(fs::exists(folder / "out/small/dem.partial"));
  EXPECT_EQ(read_file(folder / "out/small/dem/stress_strain.csv"), expected);
  fs::remove_all(folder);
  fs::remove_all(reference);
}

TEST(Run, ConvergenceAddsErrorAgainstRunTimeOfEveryStageToTheReport)
{
  // A 3 x 3 crystal, fast loading, L-BFGS: DEM and minimiser comparison runs.
  const fs::path folder = prepare("convergence", "8.0");
  write_file_atomically(
      folder / "small.prm",
      with_overrides(read_file(folder / "small.prm"),
                     {{"Crystal/nx", "3"}, {"Crystal/ny", "3"}, {"Minimiser/method", "lbfgs"}}));
  const std::string log = (folder / "run.log").string();
  const int         status =
      std::system(("cd '" + folder.string() + "' && CI=1 '" + binary +
                   "' run small.prm --no-pictures --convergence > '" + log + "' 2>&1")
                      .c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << read_file(log);
  EXPECT_TRUE(stage_line(read_file(log), "convergence", "ran")) << read_file(log);
  for (const std::string stage : {"dem", "em"})
    {
      const fs::path csv  = folder / "out" / "small" / "convergence" / (stage + ".csv");
      const CsvRows  rows = parse_csv(read_file(csv), csv.string());
      ASSERT_EQ(rows.rows.size(), 3u) << stage; // reference, a cheaper variant, the scene
      EXPECT_EQ(rows.rows[0].fields[0], "reference");
      EXPECT_EQ(std::stod(rows.rows[0].fields[rows.column("rms_rel_error")]), 0.0);
      for (const auto &row : rows.rows)
        {
          const double rms = std::stod(row.fields[rows.column("rms_rel_error")]);
          const double max = std::stod(row.fields[rows.column("max_rel_error")]);
          EXPECT_TRUE(rms >= 0 && rms <= max && max < 0.2) << stage << " " << row.fields[0];
          EXPECT_GT(std::stod(row.fields[rows.column("wall_s")]), 0) << stage;
        }
    }
  const std::string report = read_file(folder / "out" / "small" / "REPORT.md");
  EXPECT_NE(report.find("### DEM: the scene, twice the loading rate"), std::string::npos);
  EXPECT_NE(report.find("### Energy minimisation"), std::string::npos);
  EXPECT_NE(report.find("## Settings"), std::string::npos);
  fs::remove_all(folder);
}

TEST(Run, EachCachedStageHasItsOwnCodeHash)
{
  const std::string dem = stage_code_version("dem"), em = stage_code_version("em"),
                    fe = stage_code_version("fe-crystal");
  EXPECT_EQ(dem.size(), 16u);
  EXPECT_NE(dem, em);
  EXPECT_NE(dem, fe);
  EXPECT_NE(em, fe);
  EXPECT_THROW(stage_code_version("report"), std::logic_error);
}
