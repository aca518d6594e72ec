// `softcrystal table SCENE.prm`: the contact table a scene needs, from FE.
//  - chi053 from nothing: every kind served, three FE cells (two wall runs
//    serving wall and identical-pair rows exactly, one rubber-rigid run for
//    rubber-PTFE), each row's curve next to the table; nothing recomputed
//    the second time; a changed c1 of rubber reruns the rubber rows only;
//  - similarity: a material with rubber's K/c1 (c1 and K doubled) and a
//    crystal twice the size are served from the rubber rows without FE, and
//    agree with rows computed by FE within 1 %;
//  - a pipeline killed during the FE stage loses nothing: the rerun
//    resumes and the table (and the results) equal an uninterrupted run's;
//  - two MPI ranks give the table of one;
//  - Contact/coupling saturation = fe: the coupling calibration's FE cells
//    and fit, kept while valid, refused by the DEM when stale, refitted
//    from the same cells.
#include "common/files.h"
#include "common/prm_text.h"
#include "fit/contact_table.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <set>
#include <thread>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  const std::string exe = std::string(SOFTCRYSTAL_BINARY_DIR) + "/pipeline/softcrystal";

  /// A folder with chi053.prm pointing at fe-table.csv, and materials.prm.
  fs::path workspace(const std::string &name, const std::string &scene_extra = "",
                     const std::string &materials_extra = "")
  {
    const fs::path folder = fs::temp_directory_path() / ("softcrystal_table_" + name);
    fs::remove_all(folder);
    fs::create_directories(folder);
    std::string       scene     = read_file(source_path("scenes/chi053.prm"));
    const std::string published = "set table    = published-table.csv";
    scene.replace(scene.find(published), published.size(), "set table    = fe-table.csv");
    write_file_atomically(folder / "chi053.prm", with_overrides(scene, prm_entries(scene_extra)));
    write_file_atomically(folder / "materials.prm",
                          with_overrides(read_file(source_path("scenes/materials.prm")),
                                         prm_entries(materials_extra)));
    return folder;
  }

  std::string run(const std::string &arguments, const fs::path &folder, int *code = nullptr)
  {
    const fs::path    out = folder / "stdout.txt";
    const std::string line =
        "cd '" + folder.string() +
        "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 CI=1 " + arguments +
        " > stdout.txt 2> stderr.txt";
    const int status = WEXITSTATUS(std::system(line.c_str()));
    if (code)
      *code = status;
    else
      EXPECT_EQ(status, 0) << read_file(folder / "stderr.txt");
    return read_file(out);
  }

  double force(const ContactTable &table, const ContactKind &kind, const double delta)
  {
    return table.lookup(kind, Plane::stress, 9).law.force(delta);
  }
} // namespace

TEST(TableCommand, Chi053FromNothingThenCachedThenOnlyTheChangedMaterial)
{
  const fs::path    folder = workspace("chi053");
  const std::string first  = run(exe + " table chi053.prm", folder);
  EXPECT_NE(first.find("(3 FE runs"), std::string::npos) << first;
  const ContactTable table = ContactTable::read(folder / "fe-table.csv");
  for (const auto &kind :
       {ContactKind::pair("rubber", 5.1, "rubber", 5.1),
        ContactKind::pair("rubber", 5.1, "ptfe", 2.7), ContactKind::pair("ptfe", 2.7, "ptfe", 2.7),
        ContactKind::wall("rubber", 5.1), ContactKind::wall("ptfe", 2.7)})
    EXPECT_GT(force(table, kind, 0.5), 0) << kind.label();
  for (const char *curve : {"rubber5.1-wall.csv", "ptfe2.7-wall.csv", "rubber5.1-rigid2.7.csv"})
    EXPECT_TRUE(fs::exists(folder / "fe-table-curves" / curve)) << curve;
  EXPECT_NE(read_file(folder / "fe-table.csv").find("ptfe taken rigid"), std::string::npos);
  // The identical-pair row is exactly the wall run: F_pair(d) = F_wall(d / 2).
  EXPECT_NEAR(force(table, ContactKind::pair("rubber", 5.1, "rubber", 5.1), 2.0) /
                  force(table, ContactKind::wall("rubber", 5.1), 1.0),
              1, 1e-12);

  const std::string second = run(exe + " table chi053.prm", folder);
  EXPECT_NE(second.find("(0 FE runs"), std::string::npos) << second;

  const std::string ptfe_row_before = [&] {
    const ContactTable before = ContactTable::read(folder / "fe-table.csv");
    for (const auto &row : before.rows())
      if (row.kind.same_as(ContactKind::pair("ptfe", 2.7, "ptfe", 2.7)))
        return row.source + exact_string(row.law.k1());
    return std::string();
  }();
  std::string materials = read_file(folder / "materials.prm");
  materials.replace(materials.find("set c1      = 0.0609"), 20, "set c1      = 0.0700");
  write_file_atomically(folder / "materials.prm", materials);
  const std::string third = run(exe + " table chi053.prm", folder);
  EXPECT_NE(third.find("(2 FE runs"), std::string::npos) << third; // rubber wall, rubber-rigid
  EXPECT_NE(third.find("ptfe:2.7-ptfe:2.7: in table"), std::string::npos) << third;
  bool               found = false;
  const ContactTable after = ContactTable::read(folder / "fe-table.csv");
  for (const auto &row : after.rows())
    if (row.kind.same_as(ContactKind::pair("ptfe", 2.7, "ptfe", 2.7)))
      {
        found = true;
        EXPECT_EQ(row.source + exact_string(row.law.k1()), ptfe_row_before);
      }
  EXPECT_TRUE(found);
  fs::remove_all(folder);
}

TEST(TableCommand, SimilarityServesNewMaterialsAndSizesWithinOnePercentOfFe)
{
  // "rubber2": c1 and K doubled (same K/c1): F = 2 F_rubber, no FE run.
  const std::string rubber2 = "subsection Materials\n  subsection rubber2\n    set c1 = 0.1218\n"
                              "    set K = 12.1\n    set density = 1.05e-9\n  end\nend\n";
  const fs::path    folder  = workspace("similar", "", rubber2);
  run(exe + " table chi053.prm", folder);
  std::string scene = read_file(folder / "chi053.prm");
  // The same crystal in rubber2, then the rubber crystal at twice the size.
  write_file_atomically(folder / "rubber2.prm",
                        with_overrides(scene, {{"Crystal/large material", "rubber2"}}));
  write_file_atomically(folder / "double.prm",
                        with_overrides(scene, {{"Crystal/R", "10.2"}, {"Crystal/r", "5.4"}}));
  const std::string scaled = run(exe + " table rubber2.prm", folder);
  EXPECT_NE(scaled.find("(0 FE runs"), std::string::npos) << scaled;
  EXPECT_NE(scaled.find("scaled from"), std::string::npos) << scaled;
  const std::string sized = run(exe + " table double.prm", folder);
  EXPECT_NE(sized.find("(0 FE runs"), std::string::npos) << sized;
  const ContactTable served = ContactTable::read(folder / "fe-table.csv");

  // The same rows computed by FE, in fresh tables.
  run(exe + " table rubber2.prm --out fe-rubber2.csv", folder);
  run(exe + " table double.prm --out fe-double.csv", folder);
  const ContactTable computed2       = ContactTable::read(folder / "fe-rubber2.csv");
  const ContactTable computed_double = ContactTable::read(folder / "fe-double.csv");
  for (const double delta : {0.2, 0.5, 1.0, 1.5})
    {
      for (const auto &kind :
           {ContactKind::pair("rubber2", 5.1, "rubber2", 5.1), ContactKind::wall("rubber2", 5.1),
            ContactKind::pair("rubber2", 5.1, "ptfe", 2.7)})
        EXPECT_NEAR(force(served, kind, delta) / force(computed2, kind, delta), 1, 0.01)
            << kind.label() << " at " << delta;
      for (const auto &kind : {ContactKind::pair("rubber", 10.2, "rubber", 10.2),
                               ContactKind::pair("rubber", 10.2, "ptfe", 5.4),
                               ContactKind::pair("ptfe", 5.4, "ptfe", 5.4)})
        EXPECT_NEAR(force(served, kind, 2 * delta) / force(computed_double, kind, 2 * delta), 1,
                    0.01)
            << kind.label() << " at " << 2 * delta;
    }
  fs::remove_all(folder);
}

TEST(TableCommand, APipelineKilledInTheFeStageResumesToTheSameTable)
{
  // `softcrystal run` on a small crystal (minimiser only): SIGTERM once the
  // FE stage has written its first row, then run again.
  const std::string small = "subsection Crystal\n  set nx = 3\n  set ny = 3\nend\n"
                            "subsection Output\n  set stages = em\nend\n"
                            "subsection Minimiser\n  set method = lbfgs\nend\n";
  const fs::path    whole = workspace("whole", small);
  run(exe + " run chi053.prm --no-pictures", whole);
  const fs::path    folder  = workspace("killed", small);
  const std::string command = "cd '" + folder.string() + "' && exec " + exe +
                              " run chi053.prm --no-pictures > /dev/null 2>&1 & echo $!";
  FILE *pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  int pid = 0;
  ASSERT_EQ(fscanf(pipe, "%d", &pid), 1);
  pclose(pipe);
  for (int i = 0; i < 6000 && !fs::exists(folder / "fe-table.csv");
       ++i) // up to 60 s (a loaded CI machine)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ::kill(pid, SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(fs::exists(folder / "fe-table.csv")) << "the kill came before the first row";
  const std::size_t rows_at_kill = ContactTable::read(folder / "fe-table.csv").rows().size();
  EXPECT_LT(rows_at_kill, ContactTable::read(whole / "fe-table.csv").rows().size())
      << "the kill came after the FE stage finished";
  EXPECT_FALSE(fs::exists(folder / "out" / "chi053" / "em")); // never reached
  const std::string resumed = run(exe + " run chi053.prm --no-pictures", folder);
  EXPECT_NE(resumed.find("stage fe-table: ran"), std::string::npos) << resumed;
  EXPECT_EQ(read_file(folder / "fe-table.csv"), read_file(whole / "fe-table.csv"));
  EXPECT_EQ(read_file(folder / "out" / "chi053" / "em" / "stress_strain.csv"),
            read_file(whole / "out" / "chi053" / "em" / "stress_strain.csv"));
  fs::remove_all(whole);
  fs::remove_all(folder);
}

TEST(TableCommand, TwoRanksGiveTheTableOfOne)
{
  const fs::path one = workspace("one_rank"), two = workspace("two_ranks");
  run(exe + " table chi053.prm", one);
  run("mpirun -np 2 --oversubscribe " + exe + " table chi053.prm", two);
  const ContactTable a = ContactTable::read(one / "fe-table.csv"),
                     b = ContactTable::read(two / "fe-table.csv");
  ASSERT_EQ(a.rows().size(), b.rows().size());
  for (std::size_t k = 0; k < a.rows().size(); ++k)
    for (const double delta : {0.1, 0.5, 1.0})
      EXPECT_NEAR(a.rows()[k].law.force(delta) / b.rows()[k].law.force(delta), 1, 1e-6)
          << a.rows()[k].kind.label();
  fs::remove_all(one);
  fs::remove_all(two);
}

TEST(TableCommand, ConvergenceReportsForceErrorAgainstRunTimePerCell)
{
  const fs::path folder = workspace("convergence");
  run(exe + " table chi053.prm --convergence --levels 0,1 --no-pictures", folder);
  const fs::path csv  = folder / "fe-table-convergence.csv";
  const CsvRows  rows = parse_csv(read_file(csv), csv.string());
  ASSERT_EQ(rows.rows.size(), 6u); // three cells, two levels
  for (const auto &row : rows.rows)
    {
      const bool finest = row.fields[rows.column("level")] == "1";
      for (const char *column : {"rel_error_1", "rel_error_2", "rel_error_3"})
        {
          const double error = std::stod(row.fields[rows.column(column)]);
          if (finest)
            EXPECT_EQ(error, 0.0);
          else
            EXPECT_LT(error, 0.01) << row.fields[0] << " " << column; // the 1 % goal at level 0
        }
      EXPECT_GT(std::stod(row.fields[rows.column("wall_s")]), 0);
    }
  fs::remove_all(folder);
}

TEST(TableCommand, AServedPublishedTableIsLeftUntouched)
{
  const fs::path folder = fs::temp_directory_path() / "softcrystal_table_published";
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const char *name : {"chi053.prm", "materials.prm", "published-table.csv"})
    fs::copy_file(source_path(std::string("scenes/") + name), folder / name);
  const std::string before = read_file(folder / "published-table.csv");
  const std::string out    = run(exe + " table chi053.prm", folder);
  EXPECT_NE(out.find("(0 FE runs"), std::string::npos) << out;
  EXPECT_EQ(read_file(folder / "published-table.csv"), before); // comments and all
  fs::remove_all(folder);
}

TEST(TableCommand, CouplingSaturationFittedToFeCellsThenKeptThenRefittedForANewKappa)
{
  // Contact/coupling saturation = fe on a small chi053: the table stage
  // runs two multi-contact cells (two and four indenters) per contact kind
  // of the rubber disks (a wall, a PTFE disk taken rigid, a rubber disk) on
  // a coarse mesh, and fits beta; the saturated model holds these cells
  // within 3.6 % to 0.2 R at their finer meshes (test_multi_contact_cell.cc),
  // so the fit's error is small, and beta is near the 0.5-1 the cells'
  // tests found.  The DEM takes beta from the file; a change of kappa makes
  // it stale (refused) until the table stage refits it, from the same
  // cells.
  const std::string scene_extra =
      "subsection Crystal\n  set nx = 3\n  set ny = 3\nend\n"
      "subsection Contact\n  set model = multi-contact\n  set coupling saturation = fe\nend\n"
      "subsection FE contact\n  set coupling points = 4\n  set coupling delta max = 0.1\n"
      "  set coupling contact size = 0.05\n  set coupling rim size = 0.15\nend\n"
      "subsection Loading\n  set max strain = 0.03\n  set unload = false\nend\n";
  const fs::path    folder = workspace("coupling", scene_extra);
  const std::string first  = run(exe + " table chi053.prm", folder);
  EXPECT_NE(first.find("fitted to 3 FE cells (6 run now)"), std::string::npos) << first;
  const CsvRows fit = parse_csv(read_file(folder / "fe-table-coupling.csv"), "coupling");
  ASSERT_EQ(fit.rows.size(), 4u);
  const auto field = [&](const std::size_t row, const std::string &column) {
    return fit.rows[row].fields[std::size_t(fit.column(column))];
  };
  EXPECT_EQ(field(0, "cell"), "all");
  std::set<std::string> cells;
  for (std::size_t r = 1; r < 4; ++r)
    cells.insert(field(r, "cell"));
  EXPECT_EQ(cells,
            (std::set<std::string>{"rubber5.1-rigid2.7", "rubber5.1-rubber5.1", "rubber5.1-wall"}));
  const double beta = std::stod(field(0, "beta"));
  EXPECT_GT(beta, 0.3);
  EXPECT_LT(beta, 1.5);
  EXPECT_LT(std::stod(field(0, "rms_rel_error")), 0.02);
  EXPECT_LT(std::stod(field(0, "max_rel_error")), 0.03);
  for (const std::string &cell : cells)
    for (const char *n : {"-x2.csv", "-x4.csv"})
      EXPECT_TRUE(fs::exists(folder / "fe-table-curves" / (cell + n))) << cell << n;

  const std::string second = run(exe + " table chi053.prm", folder);
  EXPECT_NE(second.find("beta = " + short_string(beta) + " kept"), std::string::npos) << second;
  EXPECT_NE(second.find("(0 FE runs"), std::string::npos) << second;

  run(exe + " dem chi053.prm --out dem --no-pictures", folder);
  const std::string provenance = read_file(folder / "dem" / "provenance.txt");
  EXPECT_NE(provenance.find("coupling saturation " + short_string(beta) +
                            " fitted to FE multi-contact cells"),
            std::string::npos)
      << provenance;
  // The PTFE disks, which the cells took rigid, are rigid in the DEM's
  // coupling too (the table's rule).
  EXPECT_NE(provenance.find("ptfe disks rigid (the table's rule"), std::string::npos) << provenance;

  // A calibration file is shared like a scene: one without a column the
  // DEM needs is refused with the column's name, not read past its end.
  const fs::path    calibration = folder / "fe-table-coupling.csv";
  const std::string fitted      = read_file(calibration);
  std::string       renamed     = fitted;
  renamed.replace(renamed.find("max_rel_error"), 13, "max_error");
  write_file_atomically(calibration, renamed);
  int broken = 0;
  run(exe + " dem chi053.prm --out dem --no-pictures", folder, &broken);
  EXPECT_EQ(broken, 2);
  EXPECT_NE(read_file(folder / "stderr.txt").find("no column max_rel_error"), std::string::npos)
      << read_file(folder / "stderr.txt");
  write_file_atomically(calibration, fitted);

  // kappa enters the model the fit solves: the file is stale for kappa = 0.9.
  write_file_atomically(folder / "chi053.prm", with_overrides(read_file(folder / "chi053.prm"),
                                                              {{"Contact/kappa", "0.9"}}));
  int refused = 0;
  run(exe + " dem chi053.prm --out dem --no-pictures", folder, &refused);
  EXPECT_EQ(refused, 2);
  EXPECT_NE(read_file(folder / "stderr.txt").find("was computed for other inputs"),
            std::string::npos)
      << read_file(folder / "stderr.txt");
  EXPECT_EQ(read_file(folder / "dem" / "provenance.txt"), provenance) << "the refused run wrote";
  const std::string refit = run(exe + " table chi053.prm", folder);
  EXPECT_NE(refit.find("fitted to 3 FE cells (0 run now)"), std::string::npos) << refit;
  const CsvRows again = parse_csv(read_file(folder / "fe-table-coupling.csv"), "coupling");
  EXPECT_NE(again.rows[0].fields[std::size_t(again.column("beta"))], field(0, "beta"));
  run(exe + " dem chi053.prm --out dem --no-pictures", folder);
  fs::remove_all(folder);
}
