// The bands stage end to end (pipeline/bands_stage.cc) on a small ch. 6
// crystal (6 x 6 disks, the published ch. 6 laws, to 6 % and back):
// - `softcrystal bands` writes gaps.csv with its exact header, states.csv
//   for both cells, the listed states' dispersion and cell files and the
//   figures; every value finite (the writer refuses others);
// - the undeformed crystal's centre cell and the periodic crystal's cell are
//   both the square 1 + 1 cell and have the same complete gaps (1 %);
// - a gap edge in Hz is the w~ edge times c / A; rigid translations have
//   zero frequency at Gamma in every listed state of both cells;
// - `softcrystal run` on a scene with a Bands subsection runs the stage,
//   reports it, and skips it the second time.
#include "common/files.h"
#include "common/process.h"
#include "common/prm_text.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  const std::string binary = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";

  fs::path prepare(const std::string &name)
  {
    const fs::path folder = fs::temp_directory_path() / ("softcrystal_bands_" + name);
    fs::remove_all(folder);
    fs::create_directories(folder);
    for (const std::string f : {"materials.prm", "published-table-ch6.csv"})
      fs::copy_file(source_path("scenes/" + f), folder / f);
    std::ofstream(folder / "small.prm") << with_overrides(
        read_file(source_path("scenes/phonon.prm")), {{"Crystal/nx", "6"},
                                                      {"Crystal/ny", "6"},
                                                      {"Loading/max strain", "0.06"},
                                                      {"Minimiser/increment", "0.005"},
                                                      {"Bands/strains", "0, 0.05"},
                                                      {"Bands/zone grid", "8"},
                                                      {"Bands/path points", "8"},
                                                      {"Bands/periodic size", "4"}});
    return folder;
  }

  CsvRows rows_of(const fs::path &file) { return parse_csv(read_file(file), file.string()); }
} // namespace

TEST(BandsCommand, WritesGapsStatesAndDispersionOfBothCells)
{
  const fs::path      folder = prepare("command");
  const fs::path      out    = folder / "bands";
  const ProcessResult result =
      run_process({binary, "bands", (folder / "small.prm").string(), "--out", out.string()});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(read_file(out / "gaps.csv").substr(0, read_file(out / "gaps.csv").find('\n')),
            "state,strain,cell,lower,upper,lower_hz,upper_hz");
  for (const std::string state : {"initial", "eps05", "unloaded"})
    for (const std::string file :
         {"dispersion.csv", "dispersion_periodic.csv", "cell.csv", "cell_periodic.csv",
          "dispersion.png", "dispersion_periodic.png"})
      {
        // The unloaded centre of this small crystal is not periodic: its
        // cut is refused (its images would overlap) and said so.
        if (state == "unloaded" && file.find("periodic") == std::string::npos)
          {
            EXPECT_FALSE(fs::exists(out / state / file));
            continue;
          }
        EXPECT_TRUE(fs::exists(out / state / file)) << state << "/" << file;
      }
  EXPECT_NE(read_file(out / "summary.md").find("- unloaded (centre, strain 0): a cell of"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(out / "gap_map.png"));

  // Every increment of both runs is a state (the gap map), each with a cell.
  const CsvRows               states = rows_of(out / "states.csv");
  std::map<std::string, long> per_cell;
  for (const auto &row : states.rows)
    if (row.fields[0].rfind("inc", 0) == 0)
      ++per_cell[row.fields[3]];
  EXPECT_GE(per_cell["centre"], 24); // 12 increments each way
  EXPECT_EQ(per_cell["centre"], per_cell["periodic"]);

  // The undeformed crystal: both cells are the square 1 + 1 cell, and
  // their complete gaps agree (the periodic crystal is the same lattice).
  std::map<std::string, std::vector<std::array<double, 4>>> initial;
  const CsvRows                                             gaps = rows_of(out / "gaps.csv");
  for (const auto &row : gaps.rows)
    if (row.fields[0] == "initial")
      initial[row.fields[2]].push_back({std::stod(row.fields[3]), std::stod(row.fields[4]),
                                        std::stod(row.fields[5]), std::stod(row.fields[6])});
  ASSERT_FALSE(initial["centre"].empty());
  ASSERT_EQ(initial["centre"].size(), initial["periodic"].size());
  for (std::size_t i = 0; i < initial["centre"].size(); ++i)
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(initial["centre"][i][k], initial["periodic"][i][k],
                  0.01 * initial["centre"][i][k]);
  for (const auto &row : states.rows)
    if (row.fields[0] == "initial")
      {
        EXPECT_EQ(row.fields[states.column("particles")], "2") << row.fields[3];
        EXPECT_EQ(row.fields[states.column("periodic")], "1") << row.fields[3];
      }
  // Hz = w~ c / A with A = a = sqrt(2) (R + r) for the square cell and
  // c = sqrt((K + 4 mu / 3) / rho) of the rubber.
  const double a = std::sqrt(2.0) * 7.5, c = std::sqrt((6.05 + 4 * 0.1218 / 3) / 1.05e-9);
  EXPECT_NEAR(initial["centre"][0][2], initial["centre"][0][0] * c / a,
              1e-4 * initial["centre"][0][2]);
  // Every listed state's dispersion starts at Gamma, where the two rigid
  // translations have zero frequency (of both cells, loaded or not).
  for (const std::string state : {"initial", "eps05", "unloaded"})
    for (const std::string file : {"dispersion.csv", "dispersion_periodic.csv"})
      {
        if (!fs::exists(out / state / file))
          continue;
        const CsvRows dispersion = rows_of(out / state / file);
        const auto   &gamma      = dispersion.rows.front().fields;
        EXPECT_EQ(gamma[dispersion.column("label")], "Gamma");
        double top = 0;
        for (std::size_t i = 0; i < dispersion.header.size(); ++i)
          if (dispersion.header[i].find("_hz") != std::string::npos)
            top = std::max(top, std::stod(gamma[i]));
        EXPECT_LT(std::stod(gamma[dispersion.column("f1_hz")]), 1e-6 * top) << state << file;
        EXPECT_LT(std::stod(gamma[dispersion.column("f2_hz")]), 1e-6 * top) << state << file;
      }
}

TEST(BandsCommand, RunsAsAStageOfTheSceneAndIsCached)
{
  const fs::path folder = prepare("stage");
  const auto     run    = [&] {
    const ProcessResult result = run_process({binary, "run", (folder / "small.prm").string(),
                                              "--no-pictures", "--out", (folder / "out").string()});
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return result.output;
  };
  const std::string first = run();
  EXPECT_NE(first.find("stage bands: ran"), std::string::npos) << first;
  const std::string report = read_file(folder / "out" / "REPORT.md");
  EXPECT_NE(report.find("## Band structure"), std::string::npos);
  EXPECT_NE(report.find("| initial | 0 | centre |"), std::string::npos) << report;
  const std::string second = run();
  EXPECT_NE(second.find("stage bands: skipped"), std::string::npos) << second;
  // A scene without a Bands subsection has no bands stage.
  std::ofstream(folder / "plain.prm")
      << with_overrides(read_file(source_path("scenes/chi053.prm")),
                        {{"Crystal/nx", "3"}, {"Crystal/ny", "3"}, {"Output/stages", "em"}});
  fs::copy_file(source_path("scenes/published-table.csv"), folder / "published-table.csv");
  const ProcessResult plain = run_process({binary, "run", (folder / "plain.prm").string(),
                                           "--no-pictures", "--out", (folder / "plain").string()});
  EXPECT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(plain.output.find("stage bands"), std::string::npos) << plain.output;
  EXPECT_FALSE(fs::exists(folder / "plain" / "bands"));
}
