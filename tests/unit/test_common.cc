// The shared rules of common/: the .prm text checks and edits, the curve
// rows that refuse non-finite values, file reading (byte-order mark,
// directories), the output-folder lock and starting a program without a
// shell.
#include "common/curve_rows.h"
#include "common/errors.h"
#include "common/files.h"
#include "common/output_lock.h"
#include "common/load_path.h"
#include "common/prm_text.h"
#include "common/process.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  /// The InputError message of `work`, or "" if it does not throw one.
  template <class Work>
  std::string input_error(const Work &work)
  {
    try
      {
        work();
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  fs::path fresh_folder(const std::string &name)
  {
    const fs::path folder = fs::temp_directory_path() / ("softcrystal_common_" + name);
    fs::remove_all(folder);
    return folder;
  }
} // namespace

TEST(PrmText, RepeatedEntriesAndSubsectionsAreRefusedWithBothLines)
{
  const std::string good =
      "subsection A\n  set x = 1 # one\n  subsection B\n    set x = 2\n  end\nend\n"
      "subsection C\n  set x = 3\nend\n";
  EXPECT_NO_THROW(check_prm_text(good, "f.prm"));
  EXPECT_EQ(
      input_error([] { check_prm_text("subsection A\nset x = 1\nset x = 2\nend\n", "f.prm"); }),
      "f.prm:3: 'set x' in 'A' repeats line 2 (allowed: each entry once)");
  EXPECT_NE(input_error([] {
              check_prm_text("subsection A\nset x = 1\nend\nsubsection A\nset y = 1\nend\n",
                             "f.prm");
            }).find("f.prm:4: subsection 'A' repeats line 1"),
            std::string::npos);
  EXPECT_NE(input_error([] {
              check_prm_text("subsection A\nset x = 1\n", "f.prm");
            }).find("f.prm:1: subsection 'A' has no 'end'"),
            std::string::npos);
  EXPECT_NE(input_error([] { check_prm_text("end\n", "f.prm"); }).find("'end' without"),
            std::string::npos);
  // The same name in two different subsections is two entries.
  EXPECT_NO_THROW(
      check_prm_text("subsection A\nset x = 1\nend\nsubsection B\nset x = 1\nend\n", "f"));
  // '#' starts a comment: a commented-out repetition is no repetition.
  EXPECT_NO_THROW(check_prm_text("subsection A\nset x = 1\n# set x = 2\nend\n", "f"));
}

TEST(PrmText, OverridesEditInPlaceAndOpenOnlyWhatIsMissing)
{
  const std::string base = "# scene\nsubsection Crystal\n  set nx = 8\nend\nsubsection Materials\n"
                           "  set library = m.prm\nend\n";
  const std::string edited = with_overrides(base, {{"Crystal/nx", "3"},
                                                   {"Crystal/ny", "4"},
                                                   {"Loading/max strain", "0.1"},
                                                   {"Materials/rubber2/c1", "0.2"}});
  EXPECT_NO_THROW(check_prm_text(edited, "edited"));
  const auto                                             entries  = prm_entries(edited);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"Crystal/nx", "3"},
      {"Crystal/ny", "4"},
      {"Materials/rubber2/c1", "0.2"},
      {"Materials/library", "m.prm"},
      {"Loading/max strain", "0.1"}};
  for (const auto &entry : expected)
    EXPECT_NE(std::find(entries.begin(), entries.end(), entry), entries.end()) << entry.first;
  EXPECT_EQ(entries.size(), expected.size()) << edited;
  EXPECT_EQ(edited.find("set nx = 8"), std::string::npos) << "replaced, not appended";
  EXPECT_EQ(edited.rfind("# scene", 0), 0u) << "comments kept";
  EXPECT_NE(input_error([&] {
              with_overrides(base, {{"Output/folder", "a#b"}});
            }).find("'#'"),
            std::string::npos);
}

TEST(CurveRows, FormatsLikePrintfAndRefusesWhatIsNotFinite)
{
  const CurveRows rows("test.csv", {{"strain", "%.9g"}, {"count", "%ld"}, {"phase", "%s"}});
  EXPECT_EQ(rows.header(), "strain,count,phase");
  EXPECT_EQ(rows.row({0.25, 12L, std::string("loading")}), "0.25,12,loading");
  for (const double bad : {NAN, INFINITY, -INFINITY})
    {
      try
        {
          rows.row({bad, 1L, std::string("loading")});
          ADD_FAILURE() << bad << " written";
        }
      catch (const NumericalError &e)
        {
          EXPECT_NE(std::string(e.what()).find("test.csv: strain = "), std::string::npos)
              << e.what();
        }
    }
}

TEST(ReadFile, ByteOrderMarkIsNotTextAndADirectoryIsNamed)
{
  const fs::path folder = fresh_folder("read");
  fs::create_directories(folder);
  write_file_atomically(folder / "bom.txt", "\xEF\xBB\xBFhello\n");
  EXPECT_EQ(read_file(folder / "bom.txt"), "hello\n");
  EXPECT_NE(input_error([&] { read_file(folder); }).find("is a directory (allowed: a file)"),
            std::string::npos);
  EXPECT_NE(input_error([&] { read_file(folder / "missing"); }).find("no such file"),
            std::string::npos);
  fs::remove_all(folder);
}

TEST(OutputLock, ASecondWriterIsRefusedUntilTheFirstIsDone)
{
  const fs::path folder = fresh_folder("lock");
  {
    fs::create_directories(folder / "results");
    const OutputLock  first(folder / "results");
    const std::string refused = input_error([&] { OutputLock second(folder / "results"); });
    EXPECT_NE(refused.find("in use by another softcrystal run (pid "), std::string::npos)
        << refused;
  }
  EXPECT_NO_THROW(OutputLock again(folder / "results"));
  fs::remove_all(folder);
}

TEST(OutputLock, AFolderItCreatedAndNothingFilledIsRemovedAgain)
{
  const fs::path folder = fresh_folder("lock_created");
  {
    const OutputLock lock(folder / "a" / "b");
    EXPECT_TRUE(fs::is_directory(folder / "a" / "b"));
  }
  EXPECT_FALSE(fs::exists(folder)) << "nothing was written: nothing is left";
  {
    const OutputLock lock(folder / "a");
    write_file_atomically(folder / "a" / "result.csv", "x\n");
  }
  EXPECT_TRUE(fs::exists(folder / "a" / "result.csv")) << "results stay";
  fs::remove_all(folder);
}

TEST(RunProcess, ArgumentsReachTheProgramAsTheyAreWithoutAShell)
{
  const fs::path    folder  = fresh_folder("process");
  const std::string hostile = (folder / "q'; touch PWNED; echo '").string();
  fs::create_directories(folder);
  const ProcessResult result = run_process({"printf", "%s|", hostile, "$HOME", "*"});
  ASSERT_TRUE(result.ok()) << result.start_error;
  EXPECT_EQ(result.output, hostile + "|$HOME|*|");
  EXPECT_FALSE(fs::exists(folder / "PWNED"));
  const ProcessResult failing =
      run_process({"sh", "-c", "echo first; echo 'the reason' >&2; exit 3"});
  EXPECT_EQ(failing.exit_code, 3);
  EXPECT_EQ(failing.last_line(), "the reason");
  const ProcessResult missing = run_process({"/nonexistent/program"});
  EXPECT_FALSE(missing.started);
  EXPECT_FALSE(missing.start_error.empty());
  fs::remove_all(folder);
}

TEST(PrmText, SubsectionsDirectlyInsideAParent)
{
  const std::string text =
      "subsection Materials\n  set library = m.prm\n  subsection rubber # soft\n"
      "    set c1 = 1\n  end\n  # subsection commented\n  subsection ptfe\n"
      "    subsection inner\n    end\n  end\nend\nsubsection Crystal\nend\n";
  EXPECT_EQ(prm_subsections(text, "Materials"), (std::vector<std::string>{"rubber", "ptfe"}));
  EXPECT_EQ(prm_subsections(text, ""), (std::vector<std::string>{"Materials", "Crystal"}));
  EXPECT_EQ(prm_subsections(text, "Materials/ptfe"), (std::vector<std::string>{"inner"}));
}

TEST(PrmText, ABlockGoesBeforeItsSubsectionsEndAndEveryByteOfTheTextIsKept)
{
  const std::string block = "  subsection c\n    set x = 1\n  end\n";
  // Nested subsections and comments before the end: the block goes before
  // the end of the top-level subsection, nothing else moves.
  const std::string text   = "# a file\nsubsection Materials   # here\n  set library = m.prm\n"
                             "  subsection b\n    set x = 2\n  end\nend\nsubsection Crystal\nend";
  const std::string edited = with_block_in_subsection(text, "f.prm", "Materials", block);
  const std::size_t at     = text.find("end\nsubsection Crystal");
  EXPECT_EQ(edited, text.substr(0, at) + block + text.substr(at));
  EXPECT_EQ(prm_subsections(edited, "Materials"), (std::vector<std::string>{"b", "c"}));
  // No such subsection: opened at the end (after a missing final newline).
  EXPECT_EQ(with_block_in_subsection("subsection Crystal\nend", "f.prm", "Materials", block),
            "subsection Crystal\nend\nsubsection Materials\n" + block + "end\n");
  EXPECT_EQ(with_block_in_subsection("", "f.prm", "Materials", block),
            "subsection Materials\n" + block + "end\n");
  // A subsection named like the parent deeper down is not the parent.
  EXPECT_EQ(with_block_in_subsection("subsection A\n  subsection Materials\n  end\nend\n", "f.prm",
                                     "Materials", block),
            "subsection A\n  subsection Materials\n  end\nend\nsubsection Materials\n" + block +
                "end\n");
  EXPECT_THROW(with_block_in_subsection("subsection A\n", "f.prm", "Materials", block), InputError);
}

TEST(LoadPath, MarksEveryFivePercentUpToTheMaximumStrain)
{
  const LoadPath                  quarter{0.25, true};
  const std::vector<SnapshotMark> marks = quarter.snapshot_marks();
  ASSERT_EQ(marks.size(), 5u);
  EXPECT_EQ(marks.front().label, "eps05");
  EXPECT_EQ(marks.back().label, "eps25");
  EXPECT_DOUBLE_EQ(marks[2].strain, 0.15);
  EXPECT_EQ((LoadPath{0.3, false}.snapshot_marks().back().label), "eps30");
  EXPECT_TRUE((LoadPath{0.04, false}.snapshot_marks().empty()));
  EXPECT_EQ((LoadPath{0.24999, false}.snapshot_marks().size()), 4u);
}

TEST(LoadPath, IncrementsLandOnTheMaximumStrain)
{
  const LoadPath path{0.25, true};
  EXPECT_EQ(path.increments(0.01), 25u);
  EXPECT_EQ(path.increments(0.0099), 25u); // rounded, not floored
  EXPECT_EQ(path.increments(1.0), 1u);     // at least one
  EXPECT_EQ(path.label_at(0.15 + 1e-9, 1e-6), "eps15");
  EXPECT_EQ(path.label_at(0.16, 1e-6), "");
}

TEST(LoadPath, ScheduleGivesEachLabelOnceWhenItsStrainIsReached)
{
  SnapshotSchedule schedule(LoadPath{0.1, true}, 1e-9);
  EXPECT_EQ(schedule.due(0.02), "");
  EXPECT_EQ(schedule.due(0.05 - 1e-12), "eps05"); // within the tolerance
  EXPECT_EQ(schedule.due(0.06), "");              // once only
  EXPECT_EQ(schedule.due(0.2), "eps10");
  EXPECT_EQ(schedule.due(0.3), "");
}
