// The walkthroughs of docs/ run as the page says, so that they cannot go
// stale.  One generic driver; each page that holds a `<!-- walkthrough -->`
// line is a case.  For a page:
//   1. a sandbox that looks like the project folder to the page's commands:
//      build/ is the build tree (linked), scenes/ and docs/ are copies, and
//      results/ holds the curated CSV and text files the scenes read (no
//      figures), so that nothing a command writes reaches the source tree;
//   2. the page's substitutions, `<!-- ci-file DEST SOURCE -->`: the sandbox's
//      DEST becomes a copy of the source tree's SOURCE (a smaller crystal in
//      place of the page's scene, or a file the page assumes an earlier step
//      made); the page says in its text that CI runs it smaller;
//   3. every command of every ```sh block, in order, from the sandbox, each
//      started with an argument vector (a page's command is split into
//      words like a shell does, with quotes and `\` continuations, but a
//      command with a pipe, redirection, `;`, `&&`, `$` or a backquote is
//      refused: the pages hold commands a user can paste, nothing a shell
//      must interpret); each must exit 0;
//   4. every output path the page promises, each `out/...` in backquotes in
//      its text (a `*` or a `<placeholder>` matches any name part), must exist.
// The README's ```sh commands must be commands of the pages (so they run too).
#include "common/files.h"
#include "common/process.h"
#include "test_paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fnmatch.h>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace softcrystal;

namespace
{
  struct Page
  {
    std::string name; ///< the file name without .md
  };
  void PrintTo(const Page &page, std::ostream *os) { *os << page.name; }

  std::vector<Page> pages()
  {
    std::vector<Page> result;
    for (const auto &entry : fs::directory_iterator(source_path("docs")))
      if (entry.path().extension() == ".md" &&
          read_file(entry.path()).find("<!-- walkthrough -->") != std::string::npos)
        result.push_back({entry.path().stem().string()});
    std::sort(result.begin(), result.end(),
              [](const Page &a, const Page &b) { return a.name < b.name; });
    return result;
  }

  /// Words of one command line, split like a shell (quotes, backslashes);
  /// empty for a comment or blank line.  Shell syntax is an error.
  std::vector<std::string> words_of(const std::string &line)
  {
    std::vector<std::string> words;
    std::string              word;
    bool                     in_word = false;
    for (std::size_t i = 0; i < line.size(); ++i)
      {
        const char c = line[i];
        if (c == '\'' || c == '"')
          {
            const std::size_t end = line.find(c, i + 1);
            if (end == std::string::npos)
              throw std::runtime_error("unclosed quote in: " + line);
            word += line.substr(i + 1, end - i - 1);
            in_word = true;
            i       = end;
          }
        else if (c == '\\' && i + 1 < line.size())
          {
            word += line[++i];
            in_word = true;
          }
        else if (c == ' ' || c == '\t')
          {
            if (in_word)
              words.push_back(word);
            word.clear();
            in_word = false;
          }
        else if (c == '#' && !in_word)
          break;
        else if (std::string("|&;<>$`()").find(c) != std::string::npos)
          throw std::runtime_error(std::string("shell syntax '") + c + "' in: " + line);
        else
          {
            word += c;
            in_word = true;
          }
      }
    if (in_word)
      words.push_back(word);
    return words;
  }

  /// A command's words again as one line, for messages.
  std::string command_line(const std::vector<std::string> &words)
  {
    std::string line;
    for (const auto &word : words)
      line += (line.empty() ? "" : " ") + word;
    return line;
  }

  /// The commands of the page's ```sh blocks, continuation lines joined.
  std::vector<std::vector<std::string>> commands_of(const std::string &text)
  {
    std::vector<std::vector<std::string>> commands;
    std::istringstream                    in(text);
    std::string                           line, pending;
    bool                                  in_block = false;
    while (std::getline(in, line))
      {
        if (!in_block)
          {
            in_block = line == "```sh";
            continue;
          }
        if (line == "```")
          {
            in_block = false;
            continue;
          }
        if (!line.empty() && line.back() == '\\')
          {
            pending += line.substr(0, line.size() - 1) + " ";
            continue;
          }
        const auto words = words_of(pending + line);
        pending.clear();
        if (!words.empty())
          commands.push_back(words);
      }
    return commands;
  }

  /// (DEST, SOURCE) of each `<!-- ci-file DEST SOURCE -->`.
  std::vector<std::pair<std::string, std::string>> substitutions_of(const std::string &text)
  {
    std::vector<std::pair<std::string, std::string>> result;
    const std::regex                                 pattern(R"(<!-- ci-file (\S+) (\S+) -->)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), pattern);
         it != std::sregex_iterator(); ++it)
      result.emplace_back((*it)[1], (*it)[2]);
    return result;
  }

  /// Every `out/...` in backquotes in the page's text (not its code blocks).
  std::set<std::string> promised_outputs(const std::string &text)
  {
    std::set<std::string> result;
    std::istringstream    in(text);
    std::string           line;
    bool                  in_block = false;
    const std::regex      pattern(R"(`(out/[^`\s]+)`)");
    while (std::getline(in, line))
      {
        if (line.rfind("```", 0) == 0)
          in_block = !in_block;
        if (in_block)
          continue;
        for (auto it = std::sregex_iterator(line.begin(), line.end(), pattern);
             it != std::sregex_iterator(); ++it)
          result.insert((*it)[1]);
      }
    return result;
  }

  /// Whether `promised` (a relative path, `*` or a `<placeholder>` in any
  /// part) names a file or folder under `root`.
  bool exists_matching(const fs::path &root, const std::string &promised)
  {
    // A placeholder such as <scene> stands for any name, like `*`.
    const fs::path        pattern    = std::regex_replace(promised, std::regex("<[^>/]*>"), "*");
    std::vector<fs::path> candidates = {root};
    for (const auto &part : pattern)
      {
        std::vector<fs::path> next;
        for (const auto &folder : candidates)
          if (part.string().find('*') == std::string::npos)
            {
              if (fs::exists(folder / part))
                next.push_back(folder / part);
            }
          else if (fs::is_directory(folder))
            for (const auto &entry : fs::directory_iterator(folder))
              if (fnmatch(part.c_str(), entry.path().filename().c_str(), 0) == 0)
                next.push_back(entry.path());
        candidates = next;
      }
    return !candidates.empty();
  }

  /// The sandbox: build/ linked, scenes/ and docs/ copied, results/ without
  /// its figures and VTU files.
  fs::path make_sandbox(const std::string &name)
  {
    const fs::path sandbox = fs::temp_directory_path() / ("softcrystal_walkthrough_" + name);
    fs::remove_all(sandbox);
    fs::create_directories(sandbox);
    fs::create_directory_symlink(SOFTCRYSTAL_BINARY_DIR, sandbox / "build");
    for (const char *folder : {"scenes", "docs"})
      fs::copy(source_path(folder), sandbox / folder, fs::copy_options::recursive);
    const std::set<std::string> kept = {".csv", ".prm", ".txt", ".key", ".files", ".md"};
    for (const auto &entry : fs::recursive_directory_iterator(source_path("results")))
      if (entry.is_regular_file() && kept.count(entry.path().extension().string()))
        {
          const fs::path target =
              sandbox / "results" / fs::relative(entry.path(), source_path("results"));
          fs::create_directories(target.parent_path());
          fs::copy_file(entry.path(), target);
        }
    return sandbox;
  }

  class Walkthrough : public testing::TestWithParam<Page>
  {
  };
} // namespace

TEST(WalkthroughPages, CommandsAreSplitLikeAShellAndShellSyntaxIsRefused)
{
  EXPECT_EQ(words_of("a 'b c' \"d\" e\\ f  # comment"),
            (std::vector<std::string>{"a", "b c", "d", "e f"}));
  EXPECT_TRUE(words_of("   # only a comment").empty());
  for (const char *bad : {"a | b", "a > f", "a; b", "a && b", "echo $HOME", "a `b`"})
    EXPECT_THROW(words_of(bad), std::runtime_error) << bad;
  EXPECT_EQ(commands_of("text\n```sh\na \\\n  b\n\nc # x\n```\n```\nnot run\n```\n"),
            (std::vector<std::vector<std::string>>{{"a", "b"}, {"c"}}));
  EXPECT_EQ(promised_outputs("see `out/a/b.csv` and `out/x/*.png`\n```\n`out/no`\n```\n"),
            (std::set<std::string>{"out/a/b.csv", "out/x/*.png"}));
  const fs::path root = fs::temp_directory_path() / "softcrystal_walkthrough_match";
  fs::remove_all(root);
  fs::create_directories(root / "out" / "s1" / "em");
  EXPECT_TRUE(exists_matching(root, "out/<scene>/em"));
  EXPECT_TRUE(exists_matching(root, "out/s*/em/"));
  EXPECT_FALSE(exists_matching(root, "out/<scene>/dem"));
  EXPECT_FALSE(exists_matching(root, "out/s2/em"));
  fs::remove_all(root);
}

TEST(WalkthroughPages, EveryPageIsFound)
{
  // README promises four walkthroughs; a page that lost its marker would
  // silently stop being run.
  std::set<std::string> names;
  for (const auto &page : pages())
    names.insert(page.name);
  EXPECT_EQ(names, (std::set<std::string>{"band-gaps", "compression-study", "fe-against-dem",
                                          "new-material"}));
}

TEST(WalkthroughPages, TheReadmesCommandsAreRunByThePages)
{
  // The README repeats each walkthrough's main commands; this keeps them
  // the pages' (which run), word for word.
  std::set<std::vector<std::string>> run;
  for (const auto &page : pages())
    for (const auto &command : commands_of(read_file(source_path("docs/" + page.name + ".md"))))
      run.insert(command);
  const auto readme = commands_of(read_file(source_path("README.md")));
  EXPECT_GE(readme.size(), 4u);
  for (const auto &command : readme)
    EXPECT_TRUE(run.count(command))
        << "README runs a command no walkthrough runs: " << command_line(command);
}

TEST(WalkthroughPages, TheReferenceNamesEveryColumnTheProgramWrites)
{
  // docs/reference.md lists the output files' columns by hand; each row
  // must name every column of the file as the program writes it (the
  // curated runs in results/, which scripts/reproduce-results keeps equal to
  // what the code writes).
  const std::string reference = read_file(source_path("docs/reference.md"));
  const std::vector<std::pair<std::string, std::string>> files = {
      {"`dem/stress_strain.csv`", "results/default/dem/stress_strain.csv"},
      {"`em/stress_strain.csv`", "results/default/em/stress_strain.csv"},
      {"`fe-crystal/stress_strain.csv`", "results/fe-small/fe-crystal/stress_strain.csv"},
      {"`<stage>/shape_factor.csv`", "results/default/dem/shape_factor.csv"},
      {"`<stage>/snapshots/<label>.csv`", "results/default/dem/snapshots/initial.csv"},
      {"`comparison.csv`", "results/fe-small/comparison.csv"},
      {"`bands/gaps.csv`", "results/phonon/bands/gaps.csv"},
      {"`bands/states.csv`", "results/phonon/bands/states.csv"},
      {"The contact table", "results/default/contact-table.csv"},
      {"with its curve", "results/default/contact-table-curves/rubber5.1-wall.csv"},
      {"A study (", "results/study-chi/summary.csv"}};
  for (const auto &[anchor, file] : files)
    {
      const std::size_t at = reference.find(anchor);
      ASSERT_NE(at, std::string::npos) << "docs/reference.md has no " << anchor;
      // The row, or for the paragraphs the sentence, that describes it.
      const std::size_t end  = reference.find(anchor[0] == '`' ? "\n" : ".  ", at);
      const std::string text = reference.substr(at, end - at);
      for (const auto &column : parse_csv(read_file(source_path(file)), file).header)
        {
          if (column == "Crystal/chi") // the study's swept settings
            continue;
          EXPECT_TRUE(std::regex_search(text, std::regex("\\b" + column + "\\b")))
              << "docs/reference.md, " << anchor << ": column " << column << " of " << file
              << " is not named";
        }
    }
}

TEST_P(Walkthrough, CommandsRunAndThePromisedFilesExist)
{
  const fs::path    page    = source_path("docs/" + GetParam().name + ".md");
  const std::string text    = read_file(page);
  const fs::path    sandbox = make_sandbox(GetParam().name);
  for (const auto &[dest, source] : substitutions_of(text))
    {
      ASSERT_TRUE(fs::exists(source_path(source))) << source;
      fs::remove_all(sandbox / dest);
      fs::create_directories((sandbox / dest).parent_path());
      fs::copy(source_path(source), sandbox / dest, fs::copy_options::recursive);
    }
  const auto commands = commands_of(text);
  ASSERT_FALSE(commands.empty()) << page << " has no ```sh block";
  setenv("CI", "1", 1); // no progress lines
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
  const fs::path here = fs::current_path();
  fs::current_path(sandbox);
  for (const auto &command : commands)
    {
      const ProcessResult result = run_process(command);
      ASSERT_TRUE(result.ok()) << command_line(command) << "\nexit " << result.exit_code
                               << result.start_error << "\n"
                               << result.output;
    }
  fs::current_path(here);
  const auto promised = promised_outputs(text);
  EXPECT_FALSE(promised.empty()) << page << " promises no out/ file";
  for (const auto &path : promised)
    EXPECT_TRUE(exists_matching(sandbox, path)) << page << " promises " << path;
  if (!HasFailure()) // a failed page's sandbox stays, to look into
    fs::remove_all(sandbox);
}

INSTANTIATE_TEST_SUITE_P(Docs, Walkthrough, testing::ValuesIn(pages()), [](const auto &info) {
  std::string name = info.param.name;
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
});
