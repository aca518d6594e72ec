// `softcrystal run [SCENE.prm] [--out DIR]`: the pipeline for one scene
// (default scenes/default.prm): table (FE curves and fits for the rows the
// scene's table lacks, table_stage.h) -> DEM and/or minimiser -> report,
// each stage skipped when its inputs are unchanged (stages.h), and a stage
// summary at the end.
#include "pipeline/commands.h"
#include "common/files.h"
#include "common/version.h"
#include "dem/contact_laws.h"
#include "pipeline/figures.h"
#include "pipeline/comparison.h"
#include "pipeline/convergence.h"
#include "pipeline/pipeline.h"
#include "pipeline/stage_registry.h"
#include "pipeline/table_stage.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>

#ifndef SOFTCRYSTAL_SOURCE_DIR
#define SOFTCRYSTAL_SOURCE_DIR "."
#endif

namespace softcrystal
{
  namespace
  {
    /// A column of a Markdown table made from a CSV file: its header name,
    /// the label shown, and how a field is written.
    struct TableColumn
    {
      std::string                                     name, label;
      std::function<std::string(const std::string &)> format;
    };

    /// A field as it stands in the file.
    std::string as_written(const std::string &field) { return field; }

    /// A number to 4 significant digits; anything else as written.
    std::string four_digits(const std::string &field)
    {
      char        *end   = nullptr;
      const double value = std::strtod(field.c_str(), &end);
      if (field.empty() || !end || *end != '\0')
        return field;
      std::ostringstream text;
      text << std::setprecision(4) << value;
      return text.str();
    }

    /// A fraction in percent, one decimal (empty stays empty).
    std::string percent(const std::string &fraction)
    {
      if (fraction.empty())
        return fraction;
      std::ostringstream text;
      text << std::fixed << std::setprecision(1) << 100 * std::stod(fraction) << " %";
      return text.str();
    }

    /// A CSV file as a Markdown table: the given columns (a column the file
    /// lacks stays empty), or all of them to 4 significant digits.
    std::string markdown_table(const std::filesystem::path &file,
                               std::vector<TableColumn>     columns = {})
    {
      const CsvRows rows = parse_csv(read_file(file), file.string());
      if (columns.empty())
        for (const auto &name : split_csv_line(rows.header_line))
          columns.push_back({name, name, four_digits});
      std::ostringstream md;
      md << "|";
      for (const auto &column : columns)
        md << ' ' << column.label << " |";
      md << "\n|";
      for (std::size_t k = 0; k < columns.size(); ++k)
        md << "---|";
      md << '\n';
      for (const auto &row : rows.rows)
        {
          md << '|';
          for (const auto &column : columns)
            {
              const long at = rows.column(column.name);
              md << ' ' << column.format(at < 0 ? std::string() : row.fields[at]) << " |";
            }
          md << '\n';
        }
      return md.str();
    }

    /// comparison.csv: the nominal stress of each at the FE crystal's
    /// loading states, and the differences in percent; the pair-law runs
    /// beside a multi-contact model where they ran.
    std::string comparison_table(const std::filesystem::path &file)
    {
      std::vector<TableColumn> columns = {{"strain", "strain", as_written},
                                          {"fe_kPa", "FE [kPa]", as_written},
                                          {"dem_kPa", "DEM [kPa]", as_written},
                                          {"em_kPa", "minimiser [kPa]", as_written},
                                          {"dem_vs_fe", "(DEM - FE) / FE", percent},
                                          {"em_vs_fe", "(minimiser - FE) / FE", percent}};
      const CsvRows            rows    = parse_csv(read_file(file), file.string());
      for (const auto &[name, label] :
           {std::pair<std::string, std::string>{"dem_pair", "DEM, pair law"},
            {"em_pair", "minimiser, pair law"}})
        {
          const long at = rows.column(name + "_vs_fe");
          if (at >= 0 && std::any_of(rows.rows.begin(), rows.rows.end(),
                                     [at](const auto &row) { return !row.fields[at].empty(); }))
            columns.push_back({name + "_vs_fe", "(" + label + " - FE) / FE", percent});
        }
      return markdown_table(file, columns);
    }

    /// The bands stage's part of the report: its summary, the complete gaps
    /// of the listed states, the gap map and the dispersion figures.
    std::string bands_section(const std::filesystem::path &out)
    {
      namespace fs = std::filesystem;
      std::ostringstream md;
      md << "## " << find_stage("bands").title << "\n\n"
         << read_file(out / "bands" / "summary.md") << "\n";
      const CsvRows gaps = parse_csv(read_file(out / "bands" / "gaps.csv"), "bands/gaps.csv");
      md << "Complete gaps of the listed states (w~; Hz):\n\n| state | strain | cell | w~ | Hz "
            "|\n|---|---|---|---|---|\n";
      for (const auto &row : gaps.rows)
        if (row.fields[0].rfind("inc", 0) != 0)
          md << "| " << row.fields[0] << " | " << row.fields[1] << " | " << row.fields[2] << " | "
             << row.fields[3] << " - " << row.fields[4] << " | " << row.fields[5] << " - "
             << row.fields[6] << " |\n";
      md << "\n";
      if (fs::exists(out / "bands" / "gap_map.png"))
        md << "![gap map](bands/gap_map.png)\n\n";
      std::vector<fs::path> figures;
      for (const auto &entry : fs::directory_iterator(out / "bands"))
        if (entry.is_directory())
          for (const std::string name : {"dispersion.png", "dispersion_periodic.png"})
            if (fs::exists(entry.path() / name))
              figures.push_back(fs::relative(entry.path() / name, out));
      std::sort(figures.begin(), figures.end());
      for (const fs::path &figure : figures)
        md << "![" << figure.parent_path().filename().string() << "](" << figure.string() << ") ";
      md << "\n\n```\n" << read_file(out / "bands" / "timing.txt") << "```\n\n";
      return md.str();
    }

    std::string report_text(const Scene &scene, const std::vector<StageReport> &stages,
                            const std::filesystem::path &out)
    {
      namespace fs = std::filesystem;
      std::ostringstream md;
      md << "# " << scene.name << "\n\nScene `" << scene.file.string() << "`, code "
         << code_version() << ". Written by `softcrystal run`.\n\n## Crystal\n\n";
      const Crystal crystal = build_crystal(scene.crystal);
      md << "- " << crystal.count(Species::large) << " large " << crystal.material[0]
         << " disks R = " << crystal.radius[0] << " mm, " << crystal.count(Species::small)
         << " small " << crystal.material[1] << " disks r = " << crystal.radius[1]
         << " mm (chi = " << scene.crystal.chi() << ")\n- box " << crystal.box.width << " x "
         << crystal.box.height << " mm, thickness " << crystal.thickness << " mm, plane "
         << to_string(scene.contact.plane) << "\n- loading to " << scene.loading.max_strain
         << " strain at " << scene.loading.wall_speed << " mm/s"
         << (scene.loading.unload ? ", then unloading" : "") << "\n\n## Contact laws used\n\n"
         << "| contact | k1 [N/mm] | k2 [N/mm^alpha] | alpha | source |\n|---|---|---|---|---|\n";
      const ContactTable table = scene.contact_table();
      const LawSet       laws  = scene.laws(table, crystal);
      for (std::size_t i = 0; i < laws.laws.size(); ++i)
        md << "| " << laws.labels[i] << " | " << laws.laws[i].k1() << " | " << laws.laws[i].k2()
           << " | " << laws.laws[i].alpha() << " | " << laws.sources[i] << " |\n";
      md << "\nContact model of the DEM and the minimiser: " << laws.model_description() << ".\n\n";
      const fs::path table_file = scene.contact.table;
      const fs::path curves_png =
          table_file.parent_path() / (table_file.stem().string() + "-curves.png");
      bool any_fe = false;
      for (const auto &row : table.rows())
        any_fe = any_fe || row.source.rfind("fe:", 0) == 0;
      if (any_fe)
        {
          md << "Table `" << table_file.filename().string()
             << "`: rows computed by the FE contact cell (`softcrystal table`), fitted over"
                " their overlap range:\n\n| row | overlap range [mm] | rms fit error "
                "|\n|---|---|---|\n";
          for (const auto &row : table.rows())
            if (row.source.rfind("fe:", 0) == 0)
              md << "| " << row.kind.label() << " | " << row.delta_min_mm.value_or(0) << " - "
                 << row.delta_max_mm.value_or(0) << " | " << std::setprecision(2)
                 << 100 * row.rms_rel_error.value_or(0) << std::setprecision(6) << " % |\n";
          if (fs::exists(curves_png))
            md << "\nFE force-overlap curves (points) and their fits (lines):\n\n![contact curves]("
               << fs::relative(curves_png, out).string() << ")\n";
          const fs::path convergence =
              table_file.parent_path() / (table_file.stem().string() + "-convergence.png");
          if (fs::exists(convergence))
            md << "\nFE mesh convergence (`softcrystal table --convergence`):\n\n![fe convergence]("
               << fs::relative(convergence, out).string() << ")\n";
          md << "\n";
        }
      else
        md << "No FE rows: the laws come from `" << table_file.filename().string() << "`.\n\n";
      if (fs::exists(out / "stress_strain.png"))
        md << "## Stress-strain\n\n![stress-strain](stress_strain.png)\n\n";
      if (fs::exists(out / "comparison.csv"))
        md << "## FE crystal against DEM and minimiser\n\n![comparison](comparison.png)\n\n```\n"
           << read_file(out / "comparison.txt") << "```\n\n"
           << comparison_table(out / "comparison.csv")
           << "\nThe values: `comparison.csv`. The FE crystal resolves every disk; the DEM and "
              "the minimiser use the contact model "
           << laws.model_description()
           << (laws.multi_contact.enabled
                   ? " (the pair-law columns: each contact its pair law at its own overlap, "
                     "stages dem-pair and em-pair)"
                   : "")
           << ".\n\n";
      for (const std::string &stage : curve_stages())
        {
          const bool this_run = std::any_of(stages.begin(), stages.end(),
                                            [&](const StageReport &s) { return s.name == stage; });
          if (!this_run || !fs::exists(out / stage / "stress_strain.csv"))
            continue; // a folder another setting of the scene left
          md << "## " << find_stage(stage).title << "\n\n";
          md << "![" << stage << " stress-strain](" << stage << "/stress_strain.png) ![" << stage
             << " pair fraction](" << stage << "/pair_fraction.png)\n\n![" << stage
             << " shape factor](" << stage
             << "/shape_factor.png)\n\nSnapshots (0, 15, 25 % strain, unloaded):\n\n";
          for (const std::string label : {"initial", "eps15", "eps25", "unloaded"})
            if (fs::exists(out / stage / "snapshots" / (label + ".png")))
              md << "![" << label << "](" << stage << "/snapshots/" << label << ".png) ";
          md << "\n\n```\n" << read_file(out / stage / "timing.txt") << "```\n\n";
        }
      if (fs::exists(out / "bands" / "summary.md"))
        md << bands_section(out);
      md << "## Stages\n\n| stage | ran | wall time [s] |\n|---|---|---|\n";
      for (const auto &s : stages)
        md << "| " << s.name << " | " << s.note << " | " << std::fixed << std::setprecision(1)
           << s.seconds << " |\n";
      md << "\n## Error against run time\n\n";
      const fs::path fe_convergence =
          table_file.parent_path() / (table_file.stem().string() + "-convergence.csv");
      const std::vector<std::pair<std::string, fs::path>> studies = {
          {"FE contact cells: mesh levels 0, 1, 2 (force error at the three overlaps against level "
           "2)",
           fe_convergence},
          {"DEM: the scene, twice the loading rate, against half the time-step safety factor",
           out / "convergence" / "dem.csv"},
          {"Energy minimisation: the scene's tolerance and 10x looser, against L-BFGS 100x tighter",
           out / "convergence" / "em.csv"}};
      bool any = false;
      for (const auto &[title, csv] : studies)
        {
          if (!fs::exists(csv))
            continue;
          any = true;
          md << "### " << title << "\n\n" << markdown_table(csv) << "\n";
          fs::path png = csv;
          png.replace_extension(".png");
          if (fs::exists(png))
            md << "![" << csv.stem().string() << "](" << fs::relative(png, out).string() << ")\n\n";
        }
      if (!any)
        md << "Not measured by this run: `softcrystal run --convergence` adds it (the benchmarks"
              " `bench/fe_convergence`, `bench/dem_convergence`, `bench/em_convergence` measure"
              " more).\n";
      // The settings: the scene file and its materials library, as read.
      md << "\n## Settings\n\nScene file `" << scene.file.filename().string() << "`:\n\n```\n"
         << read_file(scene.file) << "```\n";
      if (!scene.library.empty())
        md << "\nMaterials (`" << scene.library.filename().string() << "`):\n\n```\n"
           << read_file(scene.library) << "```\n";
      md << "\nEvery other parameter has its default: `softcrystal check --print-parameters`.\n";
      return md.str();
    }
  } // namespace

  std::vector<StageReport> run_pipeline(const Scene &scene, const std::filesystem::path &out,
                                        const PipelineOptions &options)
  {
    namespace fs            = std::filesystem;
    const bool     pictures = options.pictures;
    const MPI_Comm comm     = options.comm;
    int            rank     = 0;
    MPI_Comm_rank(comm, &rank);
    // One run per output folder: rank 0 holds the lock for the whole run.
    const auto               lock = lock_on_root(comm, out);
    std::vector<StageReport> stages;
    const auto               announce = [&](const StageReport &r) {
      if (!options.announce || rank != 0)
        return;
      std::cout << "stage " << r.name << ": " << r.note;
      if (r.ran)
        std::cout << " (" << std::fixed << std::setprecision(1) << r.seconds << " s)";
      std::cout << std::endl;
    };

    // The registry's stages in order, each where the scene and the options
    // call for it; the keyed ones skipped while their keys hold.
    const StageContext context{
        scene,
        out,
        pictures,
        comm,
        {{"update-table", options.update_table}, {"convergence", options.convergence}}};
    // A key is taken when its stage's turn comes, after the stages before
    // it ran: the table's rows are read once the FE table is up to date.
    std::map<std::string, std::string> keys;
    for (const StageDefinition &stage : stage_registry())
      {
        if (stage.kind == StageKind::keyed)
          keys[stage.name] = stage_key(stage, scene, keys);
        if (!stage_wanted(stage, scene, context.options))
          continue;
        if (stage.kind == StageKind::keyed)
          stages.push_back(run_stage(
              stage.name, out, keys.at(stage.name),
              [&](const fs::path &folder) { stage.run(context, folder); }, comm, stage.ranks));
        else
          {
            const auto   start = std::chrono::steady_clock::now();
            StageOutcome outcome;
            const auto   work = [&] { outcome = stage.run(context, out); };
            if (stage.ranks == StageRanks::all)
              work(); // collective itself
            else
              on_root(comm, work);
            stages.push_back(
                {stage.name, outcome.ran,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                 outcome.note.empty() ? "ran" : outcome.note});
          }
        announce(stages.back());
      }
    // Report: always rewritten (cheap), from the stages' files.
    const auto start = std::chrono::steady_clock::now();
    on_root(comm, [&] {
      make_figures("report", out, pictures);
      write_file_atomically(out / "REPORT.md", report_text(scene, stages, out));
    });
    stages.push_back(
        {"report", true,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), "ran"});
    return stages;
  }

  void add_run_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string scene, out;
      bool        no_pictures = false, convergence = false;
    };
    auto  o = std::make_shared<Options>();
    auto *cmd =
        app.add_subcommand("run", "the pipeline for one scene (default scenes/default.prm)");
    cmd->add_option("scene", o->scene, "scene .prm file");
    cmd->add_option("--out", o->out, "output folder (default: out/<scene name>)");
    cmd->add_flag("--no-pictures", o->no_pictures, "CSV only");
    cmd->add_flag("--convergence", o->convergence,
                  "also error against run time: FE mesh levels, DEM time step and rate, "
                  "minimiser tolerance (<out>/convergence/, in the report)");
    cmd->callback([&action, o] {
      action = [o] {
        namespace fs  = std::filesystem;
        fs::path file = o->scene;
        if (file.empty())
          file = fs::exists("scenes/default.prm")
                     ? fs::path("scenes/default.prm")
                     : fs::path(SOFTCRYSTAL_SOURCE_DIR) / "scenes" / "default.prm";
        const Scene     scene = read_scene(file);
        const fs::path  out   = o->out.empty() ? scene.output.folder : fs::path(o->out);
        PipelineOptions options;
        options.pictures                      = !o->no_pictures;
        options.convergence                   = o->convergence;
        const std::vector<StageReport> stages = run_pipeline(scene, out, options);
        int                            rank   = 0;
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        if (rank != 0)
          return 0;
        std::cout << "\nstage summary (" << out.string() << "):\n";
        for (const auto &s : stages)
          std::cout << "  " << std::left << std::setw(13) << s.name << std::setw(28) << s.note
                    << std::right << std::fixed << std::setprecision(1) << s.seconds << " s\n";
        return 0;
      };
    });
  }
} // namespace softcrystal
