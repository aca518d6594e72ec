// `softcrystal study STUDY.prm`: a small chi sweep expands into scenes,
// runs each through the pipeline with one shared FE table, and writes a
// summary; under `mpirun -np 2` the scenes are shared among the ranks and
// the summary is the same (each scene runs on one rank, the table is
// shared, so the numbers agree to the digit); a bad sweep is refused.
#include "common/files.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  const std::string exe = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";

  int run(const std::string &arguments, const fs::path &folder)
  {
    const std::string line =
        "cd '" + folder.string() +
        "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 CI=1 " + arguments +
        " > stdout.txt 2> stderr.txt";
    return WEXITSTATUS(std::system(line.c_str()));
  }

  /// The summary without its wall-time column.
  std::vector<std::string> summary_rows(const fs::path &file)
  {
    std::vector<std::string> rows;
    for (const auto &row : parse_csv(read_file(file), file.string()).rows)
      {
        std::string line;
        for (std::size_t k = 0; k + 1 < row.fields.size(); ++k)
          line += row.fields[k] + ",";
        rows.push_back(line);
      }
    return rows;
  }
} // namespace

TEST(StudyCommand, SweepRunsEveryScene_TwoRanksGiveTheSameSummary)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_study";
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const char *name : {"default.prm", "materials.prm"})
    fs::copy_file(source_path(std::string("scenes/") + name), folder / name);
  write_file_atomically(folder / "tiny.prm",
                        "subsection Study\n  set base scene = default.prm\n"
                        "  set fixed = Crystal/nx = 3; Crystal/ny = 3; Output/stages = em; "
                        "Minimiser/method = lbfgs; Loading/max strain = 0.15\n"
                        "  set sweep = Crystal/chi = 0.5, 0.6\n  set table = shared.csv\nend\n");
  ASSERT_EQ(run(exe + " study tiny.prm --out one --no-pictures", folder), 0)
      << read_file(folder / "stderr.txt");
  EXPECT_NE(read_file(folder / "stdout.txt").find("FE cells"), std::string::npos);
  const auto one = summary_rows(folder / "one" / "summary.csv");
  ASSERT_EQ(one.size(), 2u);
  const CsvRows rows = parse_csv(read_file(folder / "one" / "summary.csv"), "summary");
  for (const auto &row : rows.rows)
    {
      EXPECT_GT(std::stod(row.fields[rows.column("peak_stress_kPa")]), 0);
      const double pairs = std::stod(row.fields[rows.column("pair_fraction_at_max_strain")]);
      EXPECT_TRUE(pairs >= 0 && pairs <= 1);
      EXPECT_GE(std::stoi(row.fields[rows.column("stress_drops")]), 0);
    }
  EXPECT_TRUE(fs::exists(folder / "one" / "tiny-0" / "em" / "stress_strain.csv"));
  EXPECT_TRUE(fs::exists(folder / "shared.csv")); // the one table of the study

  ASSERT_EQ(run("mpirun -np 2 --oversubscribe " + exe + " study tiny.prm --out two --no-pictures",
                folder),
            0)
      << read_file(folder / "stderr.txt");
  const std::string log = read_file(folder / "stdout.txt");
  EXPECT_EQ(log.find("FE cells"), std::string::npos) << "the shared table should serve every row";
  EXPECT_NE(log.find("rank 1:"), std::string::npos) << log;
  EXPECT_EQ(summary_rows(folder / "two" / "summary.csv"), one);
  fs::remove_all(folder);
}

TEST(StudyCommand, ABadSweepIsRefusedWithExitCodeTwo)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_study_bad";
  fs::remove_all(folder);
  fs::create_directories(folder);
  fs::copy_file(source_path("scenes/default.prm"), folder / "default.prm");
  fs::copy_file(source_path("scenes/materials.prm"), folder / "materials.prm");
  write_file_atomically(folder / "bad.prm", "subsection Study\n  set base scene = default.prm\n"
                                            "  set sweep = chi = 0.5:0.6\nend\n");
  EXPECT_EQ(run(exe + " study bad.prm --out out", folder), 2);
  const std::string err = read_file(folder / "stderr.txt");
  EXPECT_NE(err.find("Subsection/entry = values"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(folder / "out" / "summary.csv"));
  fs::remove_all(folder);
}
