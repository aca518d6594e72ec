// `softcrystal contact` end to end: the files it writes, the same curve
// under `mpirun -np 2` as in one process, and a numerical failure that
// exits 1 with one line, the partial curve saved and no curve.csv.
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

  int run(const std::string &command, const fs::path &err)
  {
    // Root may start MPI jobs here (CI containers run as root); quiet.
    const std::string line = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 CI=1 " +
                             command + " > /dev/null 2> '" + err.string() + "'";
    return WEXITSTATUS(std::system(line.c_str()));
  }

  std::vector<double> forces(const fs::path &file, const std::string &column = "force_N")
  {
    const CsvRows rows = parse_csv(read_file(file), file.string());
    EXPECT_GE(rows.column(column), 0) << column << " in " << file;
    std::vector<double> result;
    for (const auto &row : rows.rows)
      result.push_back(std::stod(row.fields[rows.column(column)]));
    return result;
  }

  /// Runs `softcrystal contact <args>` on one and on two ranks into
  /// folder/one and folder/two; the curves must agree to 1e-6.
  void expect_two_ranks_agree_with_one(const std::string &args, const fs::path &folder,
                                       const std::size_t  points,
                                       const std::string &column = "force_N")
  {
    for (const std::string ranks : {"one", "two"})
      {
        const std::string launcher = ranks == "two" ? "mpirun -np 2 --oversubscribe " : "";
        ASSERT_EQ(
            run(launcher + exe + " contact " + args + " --out '" + (folder / ranks).string() + "'",
                folder / (ranks + ".err")),
            0)
            << read_file(folder / (ranks + ".err"));
      }
    const auto one = forces(folder / "one" / "curve.csv", column),
               two = forces(folder / "two" / "curve.csv", column);
    ASSERT_EQ(one.size(), points);
    ASSERT_EQ(two.size(), one.size());
    for (std::size_t k = 0; k < one.size(); ++k)
      EXPECT_NEAR(two[k] / one[k], 1, 1e-6) << k;
  }
} // namespace

TEST(ContactCommand, WritesTheCurveFitTimingAndVtuAndTwoRanksAgreeWithOne)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_contact_cli";
  fs::remove_all(folder);
  fs::create_directories(folder);
  expect_two_ranks_agree_with_one("--body rubber:5 --wall --points 10", folder, 10);
  for (const char *name :
       {"curve.csv", "fit.txt", "timing.txt", "cell.pvd", "mesh.msh", "cell_010.pvtu"})
    EXPECT_TRUE(fs::exists(folder / "one" / name)) << name;
  EXPECT_TRUE(fs::exists(folder / "two" / "cell_010.1.vtu")); // one piece per rank
  EXPECT_NE(read_file(folder / "one" / "fit.txt").find("k1="), std::string::npos);
  EXPECT_NE(read_file(folder / "two" / "fit.txt").find("ranks=2"), std::string::npos);
  fs::remove_all(folder);
}

TEST(ContactCommand, TwoRanksGiveThePairCurveOfOne)
{
  // Two deformable bodies: contact nodes and master faces on different ranks.
  const fs::path folder = fs::temp_directory_path() / "softcrystal_contact_pair_cli";
  fs::remove_all(folder);
  fs::create_directories(folder);
  expect_two_ranks_agree_with_one("--body rubber:5 --body ptfe:2.65 --points 4 --no-vtu", folder,
                                  4);
  fs::remove_all(folder);
}

TEST(ContactCommand, MultiContactCellWritesAForcePerIndenterAndTwoRanksAgree)
{
  // The cell: a rubber disk, four rigid indenters, the pair at 0
  // and 180 degrees held while 90 and 270 press (the bulge loads them).
  const fs::path folder = fs::temp_directory_path() / "softcrystal_contact_multi_cli";
  fs::remove_all(folder);
  fs::create_directories(folder);
  expect_two_ranks_agree_with_one("--body rubber:5.1 --indenter rigid:2.7 --angles 0,90,180,270 "
                                  "--held 0,180 --delta-max 0.25 --points 4 --no-vtu",
                                  folder, 4, "force_90_N");
  const CsvRows rows =
      parse_csv(read_file(folder / "one" / "curve.csv"), (folder / "one" / "curve.csv").string());
  EXPECT_EQ(rows.header_line, "overlap_mm,force_0_N,force_90_N,force_180_N,force_270_N,pin_force_"
                              "N,elastic_energy_mJ,max_penetration_mm,newton_iterations,uzawa_"
                              "iterations,substeps");
  const auto held   = forces(folder / "one" / "curve.csv", "force_0_N"),
             moving = forces(folder / "one" / "curve.csv", "force_90_N");
  for (std::size_t k = 0; k < held.size(); ++k)
    {
      EXPECT_GT(held[k], 0) << k;
      EXPECT_LT(held[k], moving[k]) << k;
    }
  EXPECT_NE(read_file(folder / "one" / "summary.txt").find("held=0,180"), std::string::npos);
  EXPECT_TRUE(fs::exists(folder / "one" / "timing.txt"));
  fs::remove_all(folder);
}

TEST(ContactCommand, MultiContactCellTakesOneIndenterKindPerAngle)
{
  // A wall at 0 and a rigid disk at 180 degrees, pressed equally: the flat
  // wall carries more than the disk, and the pinned centre takes the
  // difference (the disk's equilibrium).
  const fs::path folder = fs::temp_directory_path() / "softcrystal_contact_mixed";
  fs::remove_all(folder);
  const int code = run(exe +
                           " contact --body rubber:5.1 --indenter wall,rigid:2.7 --angles 0,180 "
                           "--delta-max 0.4 --points 4 --no-vtu --out '" +
                           folder.string() + "'",
                       folder.string() + ".err");
  ASSERT_EQ(code, 0) << read_file(folder.string() + ".err");
  const auto wall = forces(folder / "curve.csv", "force_0_N"),
             disk = forces(folder / "curve.csv", "force_180_N"),
             pin  = forces(folder / "curve.csv", "pin_force_N");
  ASSERT_EQ(wall.size(), 4u);
  for (std::size_t k = 0; k < wall.size(); ++k)
    {
      EXPECT_GT(wall[k], 1.05 * disk[k]) << k;
      EXPECT_NEAR(pin[k], wall[k] - disk[k], 1e-5 * wall[k]) << k; // Newton's tolerance
    }
  EXPECT_NE(read_file(folder / "summary.txt").find("indenter=wall,rigid2.7"), std::string::npos);
  fs::remove_all(folder);
  fs::remove(folder.string() + ".err");
}

TEST(ContactCommand, MultiContactCellTakesDeformableIndentersFromTheLibrary)
{
  // A rubber disk pressed between two rubber disks of the library (half
  // disks, the pair cell's bodies) with a held PTFE disk beside it, which
  // the table's rule takes rigid (the summary names it): the rubber pair is
  // balanced, and the PTFE disk meets the bulge.
  const fs::path folder = fs::temp_directory_path() / "softcrystal_contact_deformable";
  fs::remove_all(folder);
  const int code = run(exe +
                           " contact --body rubber:5.1 --indenter rubber:5.1,ptfe:2.7,rubber:5.1 "
                           "--angles 0,90,180 --held 90 --delta-max 0.2 --points 4 "
                           "--contact-size 0.02 --no-vtu --out '" +
                           folder.string() + "'",
                       folder.string() + ".err");
  ASSERT_EQ(code, 0) << read_file(folder.string() + ".err");
  // Two ranks: the indenters' meshes written by rank 0, read by both.
  const fs::path ranks = folder.string() + "_ranks";
  fs::remove_all(ranks);
  fs::create_directories(ranks);
  expect_two_ranks_agree_with_one("--body rubber:5.1 --indenter rubber:5.1 --angles 0,180 "
                                  "--delta-max 0.2 --points 4 --contact-size 0.02 --no-vtu",
                                  ranks, 4, "force_0_N");
  fs::remove_all(ranks);
  const auto right = forces(folder / "curve.csv", "force_0_N"),
             top   = forces(folder / "curve.csv", "force_90_N"),
             left  = forces(folder / "curve.csv", "force_180_N");
  ASSERT_EQ(right.size(), 4u);
  for (std::size_t k = 0; k < right.size(); ++k)
    {
      EXPECT_GT(right[k], 0) << k;
      EXPECT_NEAR(left[k] / right[k], 1, 2e-3) << k;
      EXPECT_GT(top[k], 0) << k; // the held PTFE disk meets the bulge
      EXPECT_LT(top[k], right[k]) << k;
    }
  const std::string summary = read_file(folder / "summary.txt");
  EXPECT_NE(summary.find("indenter=rubber5.1,ptfe2.7,rubber5.1"), std::string::npos) << summary;
  EXPECT_NE(summary.find("taken_rigid=90"), std::string::npos) << summary;
  fs::remove_all(folder);
  fs::remove(folder.string() + ".err");
}

TEST(ContactCommand, NumericalFailureExitsOneWithThePartialCurve)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_contact_fail";
  fs::remove_all(folder);
  const int         code = run(exe +
                                   " contact --body rubber:5 --wall --points 5 --max-newton 1 "
                                           "--max-step-cuts 2 --no-vtu --out '" +
                                   folder.string() + "'",
                               folder.string() + ".err");
  const std::string err  = read_file(folder.string() + ".err");
  EXPECT_EQ(code, 1) << err;
  EXPECT_EQ(err.rfind("error: numerical failure: ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("curve.partial.csv"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(folder / "curve.partial.csv"));
  EXPECT_FALSE(fs::exists(folder / "curve.csv"));
  fs::remove_all(folder);
  fs::remove(folder.string() + ".err");
}
