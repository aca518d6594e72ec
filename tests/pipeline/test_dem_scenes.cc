// Generic driver of scene cases (tests/data/dem_scenes.csv): each case runs
// `softcrystal dem` or `softcrystal em` on a shipped scene with overrides, then checks the
// exit code and metrics of stress_strain.csv (pattern formation, stress
// drops, reversibility) -- the physics targets of the brief, section 7.
#include "common/files.h"
#include "common/prm_text.h"
#include "dem/analysis.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  struct Case
  {
    std::string name, command, scene, overrides, hard_ratio, expect, checks;
  };
  void PrintTo(const Case &c, std::ostream *os) { *os << c.name; }

  std::vector<Case> cases()
  {
    std::vector<Case> result;
    const auto        file = source_path("tests/data/dem_scenes.csv");
    for (const auto &row : parse_csv(read_file(file), file.string()).rows)
      {
        const auto &f = row.fields;
        result.push_back({f[0], f[1], f[2], f[3], f[4], f[5], f[6]});
      }
    return result;
  }

  /// The largest |stress / FE stress - 1| over the FE crystal's loading
  /// states from 1 % strain to the run's largest (results/<scene>/
  /// comparison.csv, fe_kPa), the run's stress interpolated linearly.
  double fe_error(const std::string &scene, const std::vector<double> &strain,
                  const std::vector<double> &stress)
  {
    const fs::path file =
        source_path("results/" + fs::path(scene).stem().string() + "/comparison.csv");
    const CsvRows csv    = parse_csv(read_file(file), file.string());
    const auto    column = [&](const std::string &name) {
      return std::size_t(std::find(csv.header.begin(), csv.header.end(), name) -
                            csv.header.begin());
    };
    const std::size_t at_strain = column("strain"), at_fe = column("fe_kPa");
    double            worst = 0, last_strain = -1;
    for (const auto &row : csv.rows)
      {
        const double s = std::stod(row.fields[at_strain]);
        if (s <= last_strain) // unloading
          break;
        last_strain = s;
        if (s < 0.01 - 1e-9 || s > strain.back() + 1e-9)
          continue;
        const std::size_t k =
            std::lower_bound(strain.begin(), strain.end(), s - 1e-9) - strain.begin();
        if (k == 0 || k >= strain.size())
          continue;
        const double t = (s - strain[k - 1]) / (strain[k] - strain[k - 1]);
        const double value =
            std::abs(t) < 1e-12 ? stress[k - 1] : stress[k - 1] + t * (stress[k] - stress[k - 1]);
        worst = std::max(worst, std::abs(value / std::stod(row.fields[at_fe]) - 1));
      }
    return worst;
  }

  int run(const std::string &command)
  {
    const int status = std::system(command.c_str());
    return WEXITSTATUS(status);
  }

  /// Rows of a stress_strain.csv as columns by name.
  std::map<std::string, std::vector<std::string>> read_columns(const fs::path &file)
  {
    const CsvRows                                   csv = parse_csv(read_file(file), file.string());
    std::map<std::string, std::vector<std::string>> columns;
    for (const auto &row : csv.rows)
      for (std::size_t i = 0; i < csv.header.size(); ++i)
        columns[csv.header[i]].push_back(row.fields[i]);
    return columns;
  }

  /// A table for the scene's radii from the published soft-soft law and a
  /// hard/soft stiffness ratio (test data, see the CSV's header).
  void write_generated_table(const fs::path &folder, const std::string &scene, const double ratio)
  {
    const std::string listing = (folder / "check.txt").string();
    run("cd '" + folder.string() + "' && '" + SOFTCRYSTAL_BINARY_DIR +
        "/pipeline/softcrystal' check " + scene + " > " + listing);
    const double       k1 = 1.3458, k2 = 0.1264, alpha = 2.9792; // published soft-soft
    std::ostringstream table;
    table << "# softcrystal contact table, schema 1\n"
          << "material_a,radius_a_mm,material_b,radius_b_mm,k1,k2,alpha,delta_min_mm,"
             "delta_max_mm,rms_rel_error,plane,thickness_mm,source\n";
    const std::regex   pair("contact (\\w+):([0-9.]+)-(\\w+):([0-9.]+): ");
    std::istringstream in(read_file(listing));
    std::string        line;
    while (std::getline(in, line))
      {
        std::smatch m;
        if (!std::regex_search(line, m, pair))
          continue;
        const int    hard   = (m[1] == "ptfe") + (m[3] == "ptfe");
        const double factor = hard == 0 ? 1 : hard == 2 ? ratio : 2 * ratio / (1 + ratio);
        table << m[1] << ',' << m[2] << ',' << m[3] << ',' << m[4] << ',' << factor * k1 << ','
              << factor * k2 << ',' << alpha << ",,,,stress,9,test:series-spring ratio " << ratio
              << '\n';
      }
    std::ofstream(folder / "generated-table.csv") << table.str();
  }
} // namespace

class DemScene : public ::testing::TestWithParam<Case>
{
};

TEST_P(DemScene, RunsAndMeetsItsTargets)
{
  const Case    &c      = GetParam();
  const fs::path folder = fs::temp_directory_path() / ("softcrystal_dem_" + c.name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const std::string name : {"materials.prm", "published-table.csv"})
    fs::copy_file(source_path("scenes/" + name), folder / name);
  // The FE-fitted table of the default scene's materials (fe-small's), and
  // its multi-contact calibration (fe-small's `coupling saturation = fe`).
  fs::copy_file(source_path("results/default/contact-table.csv"), folder / "fe-table.csv");
  fs::copy_file(source_path("results/default/contact-table-coupling.csv"),
                folder / "fe-table-coupling.csv");
  std::vector<std::pair<std::string, std::string>> overrides;
  std::stringstream                                in(c.overrides);
  for (std::string setting; std::getline(in, setting, ';');)
    {
      const auto eq = setting.find('=');
      overrides.push_back({trim(setting.substr(0, eq)), trim(setting.substr(eq + 1))});
    }
  std::string scene = with_overrides(read_file(source_path("scenes/" + c.scene)), overrides);
  if (!c.hard_ratio.empty())
    {
      std::ofstream(folder / "scene.prm") << scene;
      write_generated_table(folder, "scene.prm", std::stod(c.hard_ratio));
      scene = with_overrides(scene, {{"Contact/table", "generated-table.csv"}});
    }
  std::ofstream(folder / "scene.prm") << scene;
  const std::string err = (folder / "stderr.txt").string();
  const int         code =
      run("cd '" + folder.string() + "' && '" + SOFTCRYSTAL_BINARY_DIR + "/pipeline/softcrystal' " +
          c.command + " scene.prm --out out --no-pictures > /dev/null 2> " + err);
  const std::string message = read_file(err);
  if (c.expect == "blowup")
    {
      EXPECT_EQ(code, 1) << message;
      EXPECT_NE(message.find("error: numerical failure: DEM blow-up at t = "), std::string::npos)
          << message;
      EXPECT_NE(message.find("likely cause: time step too large"), std::string::npos) << message;
      EXPECT_FALSE(fs::exists(folder / "out" / "stress_strain.csv"));
      EXPECT_TRUE(fs::exists(folder / "out" / "stress_strain.partial.csv"));
      return;
    }
  ASSERT_EQ(code, 0) << message;
  auto                columns = read_columns(folder / "out" / "stress_strain.csv");
  std::vector<double> stress, strain, pairs;
  std::vector<double> loading_stress, loading_strain;
  for (std::size_t k = 0; k < columns["strain"].size(); ++k)
    {
      strain.push_back(std::stod(columns["strain"][k]));
      stress.push_back(std::stod(columns["stress_kPa"][k]));
      pairs.push_back(std::stod(columns["pair_fraction"][k]));
      ASSERT_TRUE(std::isfinite(stress.back()));
      if (columns["phase"][k] == "loading")
        {
          loading_stress.push_back(stress.back());
          loading_strain.push_back(strain.back());
        }
    }
  const std::size_t at_max = std::max_element(strain.begin(), strain.end()) - strain.begin();
  std::map<std::string, double> metric = {
      {"max_pair", pairs[at_max]},
      {"final_pair", pairs.back()},
      {"drops", static_cast<double>(count_stress_drops(loading_stress))},
      {"peak_kPa", *std::max_element(stress.begin(), stress.end())}};
  if (c.checks.find("fe_error") != std::string::npos)
    metric["fe_error"] = fe_error(c.scene, loading_strain, loading_stress);
  std::istringstream checks(c.checks);
  std::string        check;
  const std::regex   form("(\\w+)(>=|<=|<|>)([-0-9.e]+)");
  while (std::getline(checks, check, ';'))
    {
      std::smatch m;
      ASSERT_TRUE(std::regex_match(check, m, form)) << "bad check " << check;
      ASSERT_TRUE(metric.count(m[1])) << "unknown metric " << m[1];
      const double      value = metric[m[1]], bound = std::stod(m[3]);
      const std::string op = m[2];
      const bool        ok = op == ">="   ? value >= bound
                             : op == "<=" ? value <= bound
                             : op == "<"  ? value < bound
                                          : value > bound;
      EXPECT_TRUE(ok) << c.name << ": " << m[1] << " = " << value << ", wanted " << op << bound;
    }
  fs::remove_all(folder);
}

INSTANTIATE_TEST_SUITE_P(Cases, DemScene, ::testing::ValuesIn(cases()),
                         [](const auto &info) { return info.param.name; });
