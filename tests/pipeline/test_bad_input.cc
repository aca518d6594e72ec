// Generic driver for bad-input cases (tests/data/bad_input.csv): each case
// edits one shipped file (scene, materials or table) in a temporary copy of
// scenes/, runs `softcrystal check|run|dem`, and expects exit code 2, a
// single line "error: ..." on stderr containing the expected text, and no
// results written.
#include "common/files.h"
#include "common/process.h"
#include "common/prm_text.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  struct Case
  {
    std::string name, command, file, find, replace, expect;
  };

  void PrintTo(const Case &c, std::ostream *os) { *os << c.name; }

  std::string unpipe(std::string text)
  {
    // '|' stands for ',' and "\n" for a new line inside a field (the CSV
    // has no quoting).
    for (char &c : text)
      if (c == '|')
        c = ',';
    for (std::size_t at = 0; (at = text.find("\\n", at)) != std::string::npos;)
      text.replace(at, 2, "\n");
    return text;
  }

  std::vector<Case> cases()
  {
    std::vector<Case> result;
    const auto        file = source_path("tests/data/bad_input.csv");
    for (const auto &row : parse_csv(read_file(file), file.string()).rows)
      result.push_back({row.fields[0], unpipe(row.fields[1]), row.fields[2], unpipe(row.fields[3]),
                        unpipe(row.fields[4]), unpipe(row.fields[5])});
    return result;
  }

  struct CommandResult
  {
    int         exit_code;
    std::string stderr_text;
  };

  CommandResult run_softcrystal(const std::string &arguments, const fs::path &folder)
  {
    const fs::path    err     = folder / "stderr.txt";
    const std::string command = "cd '" + folder.string() + "' && '" + SOFTCRYSTAL_BINARY_DIR +
                                "/pipeline/softcrystal' " + arguments + " > /dev/null 2> '" +
                                err.string() + "'";
    const int status = std::system(command.c_str());
    return {WEXITSTATUS(status), read_file(err)};
  }
} // namespace

class BadInput : public ::testing::TestWithParam<Case>
{
};

TEST_P(BadInput, RefusedWithOneLineAndExitCodeTwo)
{
  const Case    &c      = GetParam();
  const fs::path folder = fs::temp_directory_path() / ("softcrystal_bad_" + c.name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  // kind -> (name in the case folder, shipped source)
  const std::map<std::string, std::pair<std::string, std::string>> files = {
      {"scene", {"chi053.prm", "scenes/chi053.prm"}},
      {"materials", {"materials.prm", "scenes/materials.prm"}},
      {"table", {"published-table.csv", "scenes/published-table.csv"}},
      {"curve", {"curve.csv", "tests/ref/contact_wall_rubber5.csv"}}};
  for (const auto &[kind, file] : files)
    {
      const auto &[name, shipped] = file;
      std::string text            = read_file(source_path(shipped));
      if (kind == c.file)
        {
          const auto at = text.find(c.find);
          ASSERT_NE(at, std::string::npos) << c.name << ": '" << c.find << "' not in " << name;
          text.replace(at, c.find.size(), c.replace);
        }
      std::ofstream(folder / name) << text;
    }
  // A bare subcommand gets the scene; a full command line runs as it is.
  const bool          bare = c.command.find(' ') == std::string::npos;
  const CommandResult run  = run_softcrystal(bare ? c.command + " chi053.prm" : c.command, folder);
  EXPECT_EQ(run.exit_code, 2) << c.name << ": " << run.stderr_text;
  EXPECT_EQ(run.stderr_text.rfind("error: ", 0), 0u) << run.stderr_text;
  EXPECT_EQ(std::count(run.stderr_text.begin(), run.stderr_text.end(), '\n'), 1) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find(c.expect), std::string::npos)
      << c.name << ": got " << run.stderr_text << " expected " << c.expect;
  // Nothing half-written: no output folder in the case's folder.
  EXPECT_FALSE(fs::exists(folder / "out")) << c.name;
  EXPECT_FALSE(fs::exists(folder / "results")) << c.name;
  fs::remove_all(folder);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(cases()),
                         [](const auto &info) { return info.param.name; });

TEST(CheckCommand, Chi053Summary)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_check";
  fs::create_directories(folder);
  const std::string out     = (folder / "out.txt").string();
  const std::string command = std::string("'") + SOFTCRYSTAL_BINARY_DIR +
                              "/pipeline/softcrystal' check '" +
                              source_path("scenes/chi053.prm").string() + "' > " + out;
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string text = read_file(out);
  EXPECT_NE(text.find("particles: 143"), std::string::npos) << text;
  EXPECT_NE(text.find("box_mm: 87.42 x 109.48"), std::string::npos) << text;
  EXPECT_NE(text.find("chi: 0.5294"), std::string::npos) << text;
  EXPECT_NE(text.find("contact kinds: 5"), std::string::npos) << text;
  for (const std::string kind : {"rubber:5.1-rubber:5.1", "ptfe:2.7-rubber:5.1",
                                 "ptfe:2.7-ptfe:2.7", "rubber:5.1-wall", "ptfe:2.7-wall"})
    EXPECT_NE(text.find("contact " + kind + ": "), std::string::npos) << kind;
  EXPECT_NE(text.find("missing rows: 0"), std::string::npos) << text;
  fs::remove_all(folder);
}

TEST(CheckCommand, EveryShippedSceneIsValid)
{
  for (const auto &entry : fs::directory_iterator(source_path("scenes")))
    {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() != ".prm" || name == "materials.prm" ||
          name.rfind("study-", 0) == 0)
        continue; // study files are checked by running them (test_study_command.cc)
      const std::string command = std::string("'") + SOFTCRYSTAL_BINARY_DIR +
                                  "/pipeline/softcrystal' check '" + entry.path().string() +
                                  "' > /dev/null";
      EXPECT_EQ(std::system(command.c_str()), 0) << entry.path();
    }
}

namespace
{
  /// A fresh `folder` with the 2 x 2 chi053 crystal as scene.prm (its
  /// materials and published table beside it) and `settings` set in it.
  void tiny_em_scene(const fs::path                                         &folder,
                     const std::vector<std::pair<std::string, std::string>> &settings)
  {
    fs::remove_all(folder);
    fs::create_directories(folder);
    for (const std::string name : {"materials.prm", "published-table.csv"})
      fs::copy_file(source_path("scenes/" + name), folder / name);
    std::vector<std::pair<std::string, std::string>> all = {{"Crystal/nx", "2"},
                                                            {"Crystal/ny", "2"}};
    all.insert(all.end(), settings.begin(), settings.end());
    write_file_atomically(folder / "scene.prm",
                          with_overrides(read_file(source_path("scenes/chi053.prm")), all));
  }
} // namespace

// A folder name is data, never a command: the figure step starts python
// with an argument vector, so shell syntax in Output/folder (a scene is a
// file people share) is one more character of the folder's name.
TEST(FigureStep, ShellSyntaxInTheOutputFolderIsOnlyAName)
{
  const fs::path    folder  = fs::temp_directory_path() / "softcrystal_shell_name";
  const std::string hostile = "out/q'; touch PWNED; echo '";
  tiny_em_scene(
      folder,
      {{"Loading/max strain", "0.02"}, {"Loading/unload", "false"}, {"Output/folder", hostile}});
  const fs::path current = fs::current_path();
  fs::current_path(folder);
  const ProcessResult result = run_process(
      {std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal", "em", "scene.prm"});
  fs::current_path(current);
  EXPECT_TRUE(result.ok()) << result.output;
  EXPECT_FALSE(fs::exists(folder / "PWNED")) << "the folder name was run as a command";
  EXPECT_TRUE(fs::exists(folder / hostile / "em" / "stress_strain.png")) << result.output;
  fs::remove_all(folder);
}

// A figure step that fails is a failed command with the script's reason,
// not a warning and exit 0.
TEST(FigureStep, AFailedFigureFailsTheCommandWithItsReason)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_figure_fails";
  tiny_em_scene(folder, {{"Loading/max strain", "0.01"}});
  fs::create_directories(folder / "out" / "stress_strain.png"); // a folder where the PNG goes
  const ProcessResult result =
      run_process({std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal", "em",
                   (folder / "scene.prm").string(), "--out", (folder / "out").string()});
  EXPECT_TRUE(result.started);
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.last_line().find("error: figures: em figures for"), std::string::npos)
      << result.output;
  EXPECT_NE(result.last_line().find("stress_strain.png"), std::string::npos) << result.output;
  fs::remove_all(folder);
}

// A UTF-8 byte-order mark (some editors write one) is not part of the text:
// a scene, a materials library, a table and a curve with one read as without.
TEST(ByteOrderMark, ScenesTablesAndCurvesWithOneReadAsWithout)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_bom";
  fs::remove_all(folder);
  fs::create_directories(folder);
  const std::string bom = "\xEF\xBB\xBF";
  for (const auto &[name, shipped] : std::vector<std::pair<std::string, std::string>>{
           {"chi053.prm", "scenes/chi053.prm"},
           {"materials.prm", "scenes/materials.prm"},
           {"published-table.csv", "scenes/published-table.csv"},
           {"curve.csv", "tests/ref/contact_wall_rubber5.csv"}})
    write_file_atomically(folder / name, bom + read_file(source_path(shipped)));
  const std::string   exe   = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";
  const ProcessResult check = run_process({exe, "check", (folder / "chi053.prm").string()});
  EXPECT_TRUE(check.ok()) << check.output;
  EXPECT_NE(check.output.find("missing rows: 0"), std::string::npos) << check.output;
  const ProcessResult fit = run_process({exe, "fit", (folder / "curve.csv").string()});
  EXPECT_TRUE(fit.ok()) << fit.output;
  EXPECT_EQ(fit.output.rfind("k1=", 0), 0u) << fit.output;
  fs::remove_all(folder);
}
