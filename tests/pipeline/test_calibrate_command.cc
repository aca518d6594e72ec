// `softcrystal calibrate TEST.csv` end to end, on the walkthrough's example
// test (docs/examples/silicone-compression.csv, made from c1 = 0.045 MPa,
// K = 4.5 MPa with 1 % scatter):
//  - with K/c1 fixed at the generating 100, c1 comes back within 1 %;
//  - the entry it prints is the one pasted into scenes/silicone.prm and its
//    CI copy (docs/new-material.md says so; a recalibration must update them);
//  - `--add-to FILE` makes a new library that a scene can use, adds to an
//    existing scene keeping every byte it had, and refuses a name already
//    there, leaving the file as it was.
#include "common/files.h"
#include "common/process.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  const std::string exe     = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";
  const std::string example = source_path("docs/examples/silicone-compression.csv").string();

  ProcessResult calibrate(std::vector<std::string> options)
  {
    std::vector<std::string> argv = {exe,   "calibrate", example, "--ratio",
                                     "100", "--density", "1.1e-9"};
    argv.insert(argv.end(), options.begin(), options.end());
    return run_process(argv);
  }

  /// The Materials entry of calibrate's output (the lines after the first).
  std::string printed_entry(const std::string &output)
  {
    return output.substr(output.find('\n') + 1);
  }
} // namespace

TEST(CalibrateCommand, FindsTheGeneratingModulusAndPrintsTheEntryTheWalkthroughPasted)
{
  const ProcessResult result = calibrate({"--materials-name", "silicone"});
  ASSERT_TRUE(result.ok()) << result.output;
  std::smatch match;
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex("c1_MPa=([0-9.e+-]+)")));
  EXPECT_NEAR(std::stod(match[1]), 0.045, 0.01 * 0.045);
  const std::string entry = printed_entry(result.output);
  EXPECT_NE(entry.find("  subsection silicone"), std::string::npos) << entry;
  for (const char *scene : {"scenes/silicone.prm", "tests/data/walkthroughs/silicone.prm"})
    EXPECT_NE(read_file(source_path(scene)).find(entry), std::string::npos)
        << scene << " does not hold the entry calibrate prints:\n"
        << entry;
}

TEST(CalibrateCommand, AddToMakesALibraryOrExtendsAFileKeepingItAndRefusesARepeatedName)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_calibrate";
  fs::remove_all(folder);
  fs::create_directories(folder);

  // A new library, then a scene that uses it.
  const fs::path library = folder / "lib" / "new-materials.prm";
  ProcessResult  result = calibrate({"--materials-name", "silicone", "--add-to", library.string()});
  ASSERT_TRUE(result.ok()) << result.output;
  EXPECT_NE(result.output.find("added to"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find("subsection"), std::string::npos) << "printed as well as written";
  write_file_atomically(folder / "scene.prm",
                        "subsection Materials\n  set library = lib/new-materials.prm\n"
                        "  subsection ptfe\n    set c1 = 168\n    set K = 1670\n"
                        "    set density = 2.15e-9\n  end\nend\n"
                        "subsection Crystal\n  set nx = 3\n  set ny = 3\n"
                        "  set large material = silicone\n  set small material = ptfe\nend\n"
                        "subsection Contact\n  set table = t.csv\nend\n");
  result = run_process({exe, "check", (folder / "scene.prm").string()});
  EXPECT_NE(result.output.find("large silicone"), std::string::npos) << result.output;

  // An existing scene: the entry goes into its Materials, every byte stays.
  const fs::path    scene    = folder / "default.prm";
  const std::string original = read_file(source_path("scenes/default.prm"));
  write_file_atomically(scene, original);
  fs::copy_file(source_path("scenes/materials.prm"), folder / "materials.prm");
  result = calibrate({"--materials-name", "soft2", "--add-to", scene.string()});
  ASSERT_TRUE(result.ok()) << result.output;
  const std::string entry  = printed_entry(calibrate({"--materials-name", "soft2"}).output);
  const std::string edited = read_file(scene);
  const std::size_t at     = edited.find(entry);
  ASSERT_NE(at, std::string::npos) << edited;
  EXPECT_EQ(edited.substr(0, at) + edited.substr(at + entry.size()), original);
  result = run_process({exe, "check", scene.string()});
  EXPECT_TRUE(result.ok()) << result.output;

  // The same name again: refused, the file untouched.
  result = calibrate({"--materials-name", "soft2", "--add-to", scene.string()});
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("material 'soft2' is already in it"), std::string::npos)
      << result.output;
  EXPECT_EQ(read_file(scene), edited);
  fs::remove_all(folder);
}
