// Stage keys derived from what each stage reads (pipeline/stages.registry):
// every declared scene entry is changed in turn to another valid value, and
// exactly the keyed stages that tests/data/stage_reads.txt lists for it get
// a new key (the `table` stage: exactly when the table rows used change,
// and its consumers with it).  Then the converse, by running the stages: a
// DEM or minimiser result does not change when an entry that stage does
// not read changes (so a key that leaves an entry out leaves out nothing
// the result depends on).  And the registry itself: its reads name declared
// entries, its consumed stages come before, its stages are the ones
// Output/stages offers.
#include "common/files.h"
#include "common/prm_text.h"
#include "pipeline/stage_registry.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  struct Expectation
  {
    std::string           pattern;
    std::set<std::string> stages;
  };

  std::vector<Expectation> read_expectations()
  {
    std::vector<Expectation> list;
    std::istringstream       in(read_file(source_path("tests/data/stage_reads.txt")));
    std::string              line;
    while (std::getline(in, line))
      {
        if (trim(line).empty() || trim(line)[0] == '#')
          continue;
        const auto         bar = line.find('|');
        Expectation        e{trim(line.substr(0, bar)), {}};
        std::istringstream stages(line.substr(bar + 1));
        for (std::string s; stages >> s;)
          e.stages.insert(s);
        list.push_back(e);
      }
    return list;
  }

  /// The stages tests/data/stage_reads.txt lists for `path`.
  std::set<std::string> expected_stages(const std::vector<Expectation> &list,
                                        const std::string              &path)
  {
    for (const Expectation &e : list)
      if (e.pattern == path ||
          (e.pattern.size() > 2 && e.pattern.compare(e.pattern.size() - 2, 2, "/*") == 0 &&
           path.rfind(e.pattern.substr(0, e.pattern.size() - 1), 0) == 0))
        return e.stages;
    ADD_FAILURE() << path
                  << " matches no line of tests/data/stage_reads.txt: say which stages read it";
    return {};
  }

  /// A small crystal with a table that has plane-stress and plane-strain
  /// rows, in a folder of its own; the materials library and the table
  /// also as copies at other paths (same contents).
  struct Fixture
  {
    fs::path    folder, scene_file;
    std::string base_text;

    explicit Fixture(const std::string &name)
    {
      folder = fs::temp_directory_path() / ("softcrystal_stage_keys_" + name);
      fs::remove_all(folder);
      fs::create_directories(folder);
      // Two more materials, copies of rubber and ptfe under other names, and
      // table rows for them, for plane strain and for a 10 mm crystal, so
      // that material, plane and thickness can change to ones it serves.
      const std::string library = read_file(source_path("scenes/materials.prm"));
      const std::string more    = std::regex_replace(
             std::regex_replace(library, std::regex("subsection rubber"), "subsection soft"),
             std::regex("subsection ptfe"), "subsection hard");
      for (const std::string f : {"materials.prm", "materials-copy.prm"})
        std::ofstream(folder / f) << with_overrides(library, prm_entries(more));
      std::string           table = read_file(source_path("scenes/published-table.csv"));
      std::istringstream    in(table);
      std::string           more_rows, line;
      std::set<std::string> rows_seen;
      while (std::getline(in, line))
        if (line.find(",stress,") != std::string::npos && line[0] != '#')
          for (const std::string soft : {"rubber", "soft"})
            for (const std::string hard : {"ptfe", "hard"})
              {
                const std::string row = std::regex_replace(
                    std::regex_replace(line, std::regex("rubber"), soft), std::regex("ptfe"), hard);
                if (!rows_seen.insert(row).second)
                  continue;
                for (const std::string plane : {",stress,", ",strain,"})
                  for (const std::string thickness : {"9,", "10,"})
                    {
                      const std::string variant =
                          std::regex_replace(row, std::regex(",stress,9,"), plane + thickness);
                      if (variant != line)
                        more_rows += variant + '\n';
                    }
              }
      table += more_rows;
      for (const std::string f : {"table.csv", "table-copy.csv"})
        std::ofstream(folder / f) << table;
      base_text  = with_overrides(read_file(source_path("scenes/chi053.prm")),
                                  {{"Materials/library", "materials.prm"},
                                   {"Contact/table", "table.csv"},
                                   {"Crystal/nx", "2"},
                                   {"Crystal/ny", "2"},
                                   {"Loading/max strain", "0.04"},
                                   {"Loading/wall speed", "20"},
                                   {"DEM/output interval", "0.004"},
                                   {"Minimiser/increment", "0.01"}});
      scene_file = folder / "scene.prm";
      std::ofstream(scene_file) << base_text;
    }

    Scene scene_with(const std::string &path, const std::string &value) const
    {
      const fs::path file = folder / "changed.prm";
      std::ofstream(file) << with_overrides(base_text, {{path, value}});
      return read_scene(file);
    }

    ~Fixture() { fs::remove_all(folder); }
  };

  std::string value_of(const Scene &scene, const std::string &path)
  {
    for (const auto &[p, v] : scene.entries)
      if (p == path)
        return v;
    return "<absent>";
  }

  /// Values to try in place of `value`, most likely valid first.
  std::vector<std::string> alternatives(const std::string &path, const std::string &value)
  {
    static const std::map<std::string, std::vector<std::string>> special = {
        {"Crystal/chi", {"0.53", "0.6"}},
        {"Crystal/thickness", {"10"}},
        {"Crystal/periodic", {"x", "xy"}},
        {"Crystal/large material", {"soft"}},
        {"Crystal/small material", {"hard"}},
        {"Contact/table", {"table-copy.csv"}},
        {"Contact/plane", {"strain"}},
        {"Contact/model", {"multi-contact"}},
        {"Contact/kernel frame", {"centre"}},
        {"FE crystal/contact active set", {"frozen"}},
        {"Materials/library", {"materials-copy.prm"}},
        {"Minimiser/method", {"lbfgs"}},
        {"Output/folder", {"elsewhere"}},
        {"Output/stages", {"em", "dem, em, fe-crystal"}},
        {"Bands/cells", {"centre", "periodic"}},
        {"Bands/strains", {"0, 0.02", "0.01"}}};
    if (const auto it = special.find(path); it != special.end())
      return it->second;
    if (value == "true" || value == "false")
      return {value == "true" ? "false" : "true"};
    char        *end = nullptr;
    const double v   = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0')
      return {};
    std::vector<std::string> values;
    for (const double candidate :
         {v * 1.01, v * 0.99, v * 1.25, v * 0.8, v + 1, v - 1, 0.5, 1.0, 1e-3})
      values.push_back(exact_string(candidate));
    return values;
  }

  struct Change
  {
    Scene                              scene;
    std::map<std::string, std::string> keys;
  };

  /// The scene with `path` changed to the first valid alternative whose
  /// keys can be taken (the table serves the crystal), or nothing.
  std::optional<Change> changed(const Fixture &fixture, const Scene &base, const std::string &path,
                                std::string *why = nullptr)
  {
    for (const std::string &value : alternatives(path, value_of(base, path)))
      try
        {
          Scene scene = fixture.scene_with(path, value);
          if (value_of(scene, path) == value_of(base, path))
            continue;
          std::map<std::string, std::string> keys = stage_keys(scene);
          return Change{std::move(scene), std::move(keys)};
        }
      catch (const std::exception &e)
        {
          if (why) // not valid here: the next one
            *why += "\n  " + value + ": " + e.what();
        }
    return std::nullopt;
  }
} // namespace

TEST(StageRegistry, ReadsNameDeclaredEntriesAndConsumedStagesComeFirst)
{
  const Fixture         fixture("registry");
  const Scene           scene = read_scene(fixture.scene_file);
  std::set<std::string> seen;
  for (const StageDefinition &stage : stage_registry())
    {
      for (const std::string &item : stage.reads)
        EXPECT_NO_THROW(entries_read(item, scene)) << stage.name << " reads " << item;
      for (const std::string &consumed : stage.consumes)
        EXPECT_EQ(seen.count(consumed), 1u) << stage.name << " consumes " << consumed;
      EXPECT_NE(stage.run, nullptr);
      EXPECT_EQ(seen.insert(stage.name).second, true) << "two stages " << stage.name;
      if (stage.kind == StageKind::keyed)
        {
          EXPECT_FALSE(stage.reads.empty())
              << stage.name << " reads nothing: its key would never change";
        }
    }
  EXPECT_EQ(selectable_stages(), (std::vector<std::string>{"dem", "em", "fe-crystal"}));
  EXPECT_EQ(curve_stages(),
            (std::vector<std::string>{"dem", "em", "dem-pair", "em-pair", "fe-crystal"}));
  EXPECT_THROW(find_stage("bands-not-yet"), std::logic_error);
  EXPECT_THROW(entries_read("DEM/no such entry", scene), std::logic_error);
  // A number is one value however it is written.
  EXPECT_EQ(value_of(fixture.scene_with("DEM/skin", "1e-1"), "DEM/skin"),
            value_of(fixture.scene_with("DEM/skin", "0.10"), "DEM/skin"));
}

TEST(StageKeys, EachEntryRerunsExactlyTheStagesThatReadIt)
{
  const Fixture                            fixture("each_entry");
  const std::vector<Expectation>           expectations = read_expectations();
  const Scene                              base         = read_scene(fixture.scene_file);
  const std::map<std::string, std::string> base_keys    = stage_keys(base);
  const std::string                        base_rows    = table_stage_inputs(base);
  ASSERT_GT(base.entries.size(), 70u); // every declared entry, defaults too
  for (const auto &[path, value] : base.entries)
    {
      SCOPED_TRACE(path + " (was '" + value + "')");
      std::string                 why;
      const std::optional<Change> change = changed(fixture, base, path, &why);
      ASSERT_TRUE(change) << "no valid other value found for " << path
                          << ": give it one in alternatives()" << why;
      for (const auto &[other, other_value] : base.entries)
        if (other != path)
          {
            EXPECT_EQ(value_of(change->scene, other), other_value) << "changed too: " << other;
          }
      std::set<std::string> expected     = expected_stages(expectations, path);
      const bool            rows_changed = table_stage_inputs(change->scene) != base_rows;
      if (rows_changed)
        expected.insert({"table", "dem", "em", "dem-pair", "em-pair"});
      for (const auto &[stage, key] : base_keys)
        EXPECT_EQ(change->keys.at(stage) != key, expected.count(stage) > 0)
            << "stage " << stage << (expected.count(stage) ? " kept its key" : " got a new key");
    }
}

TEST(StageKeys, AResultDoesNotDependOnAnEntryItsStageDoesNotRead)
{
  const Fixture                  fixture("independence");
  const std::vector<Expectation> expectations = read_expectations();
  const Scene                    base         = read_scene(fixture.scene_file);
  const auto result = [&](const Scene &scene, const std::string &stage, const std::string &label) {
    const fs::path dir = fixture.folder / (stage + "-" + label);
    fs::remove_all(dir);
    fs::create_directories(dir);
    StageContext context{scene, fixture.folder, false, MPI_COMM_SELF, {}};
    testing::internal::CaptureStdout(); // the stages' summaries
    find_stage(stage).run(context, dir);
    testing::internal::GetCapturedStdout();
    return read_file(dir / "stress_strain.csv") + read_file(dir / "shape_factor.csv");
  };
  int runs = 0;
  for (const std::string stage : {"dem", "em", "dem-pair", "em-pair"})
    {
      const std::string reference = result(base, stage, "base");
      const std::string keys_base = stage_keys(base).at(stage);
      for (const auto &[path, value] : base.entries)
        {
          const std::set<std::string> expected = expected_stages(expectations, path);
          if (expected.count(stage) > 0)
            continue;
          const std::optional<Change> change = changed(fixture, base, path);
          ASSERT_TRUE(change) << path;
          if (change->keys.at(stage) != keys_base)
            continue; // the table rows changed: the stage reruns, rightly
          EXPECT_EQ(result(change->scene, stage, "changed"), reference)
              << stage << "'s result changed with " << path << ", which its key leaves out";
          ++runs;
        }
    }
  EXPECT_GT(runs, 60); // every entry outside each stage's reads, for the two stages
}
