// `softcrystal study STUDY.prm [--out DIR]`: a parameter study.  The study
// file names a base scene, settings fixed for every scene and a sweep:
//
//   subsection Study
//     set base scene = default.prm                        # relative to the study file
//     set fixed      = Crystal/nx = 4; Crystal/ny = 5; Output/stages = em
//     set sweep      = Crystal/chi = 0.45:0.65:5          # start:end:count, or a, b, c;
//   end                                                   # several (';') form a grid
//
// Each point of the sweep is a scene (the base text with the settings
// appended, which override it) run through the pipeline (pipeline.h), all
// sharing one FE contact table (DIR/contact-table.csv), so each contact
// kind is computed once.  Under `mpirun -np N` the FE rows are computed
// first by all ranks together, then the scenes are shared among the ranks
// (scene k on rank k mod N); rank 0 writes DIR/summary.csv (peak stress,
// pair fraction at the largest strain, stress drops, reversibility against
// the swept parameters) and DIR/summary.png; when the scenes have a bands
// stage, also DIR/gaps.csv (each scene's complete gaps at its listed states,
// beside the swept values) and DIR/gaps.png (the gap edges against the first
// swept parameter, one panel per state).
#include "pipeline/commands.h"
#include "common/files.h"
#include "common/prm_text.h"
#include "dem/analysis.h"
#include "pipeline/figures.h"
#include "pipeline/pipeline.h"
#include "pipeline/table_stage.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    namespace fs = std::filesystem;

    struct Setting
    {
      std::string              path; ///< Subsection/.../entry
      std::vector<std::string> values;
    };

    /// "A/b = 1, 2; C/d = 0:1:3" -> settings (values expanded).  A fixed
    /// setting (`expand` false) keeps its whole value, lists included:
    /// "Bands/strains = 0, 0.25" is one value of one entry.
    std::vector<Setting> parse_settings(const std::string &text, const std::string &where,
                                        const bool expand = true)
    {
      std::vector<Setting> settings;
      std::stringstream    items(text);
      std::string          item;
      while (std::getline(items, item, ';'))
        {
          if (trim(item).empty())
            continue;
          const auto equals = item.find('=');
          if (equals == std::string::npos ||
              trim(item.substr(0, equals)).find('/') == std::string::npos)
            throw InputError(where, "'" + trim(item) + "'",
                             "Subsection/entry = values (a list a, b or a range start:end:count)");
          Setting     s{trim(item.substr(0, equals)), {}};
          std::string values = trim(item.substr(equals + 1));
          if (!expand)
            s.values.push_back(values);
          else if (std::count(values.begin(), values.end(), ':') == 2)
            {
              std::stringstream range(values);
              std::string       a, b, n;
              std::getline(range, a, ':');
              std::getline(range, b, ':');
              std::getline(range, n, ':');
              const double start = parse_double(a, where, s.path),
                           end   = parse_double(b, where, s.path);
              const double count = parse_double(n, where, s.path + " count");
              if (!(count >= 1 && count <= 1000 && count == std::floor(count)))
                throw InputError(where, s.path + " count = " + trim(n), "an integer 1 to 1000");
              for (int k = 0; k < count; ++k)
                s.values.push_back(
                    short_string(count == 1 ? start : start + (end - start) * k / (count - 1)));
            }
          else
            {
              std::stringstream list(values);
              std::string       value;
              while (std::getline(list, value, ','))
                if (!trim(value).empty())
                  s.values.push_back(trim(value));
            }
          if (s.values.empty() || s.values.front().empty())
            throw InputError(where, s.path + ": no values", "at least one value");
          settings.push_back(s);
        }
      return settings;
    }

    /// "subsection A ... set b = v ... end" for one setting.
    struct StudyScene
    {
      std::string              name;
      std::vector<std::string> values; ///< of the swept settings
      fs::path                 file, out;
    };

    struct Metrics
    {
      double      peak_stress_kPa = NAN, pair_fraction = NAN, reversibility = NAN;
      int         stress_drops = -1;
      std::string stage;
    };

    /// From the scene's minimiser run if there is one, else its DEM run.
    Metrics metrics_of(const fs::path &out)
    {
      Metrics m;
      for (const std::string stage : {"em", "dem"})
        {
          const fs::path file = out / stage / "stress_strain.csv";
          if (!fs::exists(file))
            continue;
          const CsvRows rows   = parse_csv(read_file(file), file.string());
          const long    strain = rows.column("strain"), stress = rows.column("stress_kPa"),
                     pairs = rows.column("pair_fraction"), phase = rows.column("phase");
          std::vector<double> loading;
          double              largest_strain = -1;
          for (const auto &row : rows.rows)
            {
              if (row.fields[phase] != "loading")
                continue;
              loading.push_back(std::stod(row.fields[stress]));
              if (std::stod(row.fields[strain]) > largest_strain)
                {
                  largest_strain  = std::stod(row.fields[strain]);
                  m.pair_fraction = std::stod(row.fields[pairs]);
                }
            }
          m.stage = stage;
          m.peak_stress_kPa =
              loading.empty() ? NAN : *std::max_element(loading.begin(), loading.end());
          m.stress_drops = count_stress_drops(loading);
          m.reversibility =
              timing_value(out / stage / "timing.txt", "reversibility_rms_per_lattice_constant");
          return m;
        }
      return m;
    }

    std::string number_or_empty(const double value)
    {
      return std::isfinite(value) ? exact_string(value) : "";
    }
  } // namespace

  void add_study_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string study, out;
      bool        no_pictures = false;
    };
    auto  o = std::make_shared<Options>();
    auto *cmd =
        app.add_subcommand("study", "a parameter study of scenes (MPI: scenes shared among ranks)");
    cmd->add_option("study", o->study, "study .prm file")->required();
    cmd->add_option("--out", o->out, "output folder (default out/<study name>)");
    cmd->add_flag("--no-pictures", o->no_pictures, "CSV only");
    cmd->callback([&action, o] {
      action = [o] {
        const MPI_Comm           comm       = MPI_COMM_WORLD;
        const unsigned           rank       = dealii::Utilities::MPI::this_mpi_process(comm);
        const unsigned           ranks      = dealii::Utilities::MPI::n_mpi_processes(comm);
        const fs::path           study_file = o->study;
        dealii::ParameterHandler prm;
        prm.enter_subsection("Study");
        prm.declare_entry("base scene", "", dealii::Patterns::Anything(),
                          "scene file, relative to the study");
        prm.declare_entry("fixed", "", dealii::Patterns::Anything(), "settings of every scene");
        prm.declare_entry("sweep", "", dealii::Patterns::Anything(), "the swept settings (a grid)");
        prm.declare_entry("table", "", dealii::Patterns::Anything(),
                          "shared contact table (default <out>/contact-table.csv)");
        prm.leave_subsection();
        try
          {
            prm.parse_input(study_file.string(), "", false, true);
          }
        catch (const std::exception &)
          {
            throw InputError(study_file.string(), "unreadable study file or unknown entry",
                             "subsection Study with base scene, fixed, sweep, table");
          }
        prm.enter_subsection("Study");
        const fs::path folder =
            study_file.has_parent_path() ? study_file.parent_path() : fs::path(".");
        const fs::path base = folder / trim(prm.get("base scene"));
        const auto fixed = parse_settings(prm.get("fixed"), study_file.string() + ": fixed", false);
        const auto sweep = parse_settings(prm.get("sweep"), study_file.string() + ": sweep");
        const std::string table_name = trim(prm.get("table"));
        prm.leave_subsection();
        if (sweep.empty())
          throw InputError(study_file.string() + ": sweep", "empty", "at least one swept setting");
        const std::string name = study_file.stem().string();
        const fs::path    out  = o->out.empty() ? fs::path("out") / name : fs::path(o->out);
        const fs::path table = table_name.empty() ? out / "contact-table.csv" : folder / table_name;
        const Scene    base_scene = read_scene(base); // validates the base

        // The grid of scenes: base text, then the fixed settings, the swept
        // values, and the paths made absolute.
        std::vector<StudyScene>  scenes;
        std::vector<std::size_t> index(sweep.size(), 0);
        for (;;)
          {
            StudyScene s;
            s.name = name + "-" + std::to_string(scenes.size());
            std::vector<std::pair<std::string, std::string>> settings;
            for (const auto &f : fixed)
              settings.push_back({f.path, f.values.front()});
            for (std::size_t k = 0; k < sweep.size(); ++k)
              {
                s.values.push_back(sweep[k].values[index[k]]);
                settings.push_back({sweep[k].path, sweep[k].values[index[k]]});
              }
            s.out  = out / s.name;
            s.file = out / "scenes" / (s.name + ".prm");
            if (!base_scene.library.empty())
              settings.push_back({"Materials/library", fs::absolute(base_scene.library).string()});
            settings.push_back({"Contact/table", fs::absolute(table).string()});
            settings.push_back({"Output/folder", fs::absolute(s.out).string()});
            // The base scene's text with each setting edited in place.
            const std::string text = "# study " + name + ": " + base.string() +
                                     " with its settings\n" +
                                     with_overrides(read_file(base), settings);
            if (rank == 0)
              write_file_atomically(s.file, text);
            scenes.push_back(s);
            std::size_t k = 0;
            while (k < sweep.size() && ++index[k] == sweep[k].values.size())
              index[k++] = 0;
            if (k == sweep.size())
              break;
          }
        MPI_Barrier(comm);

        // FE rows first, all ranks together (each cell once: the table is shared).
        for (const auto &s : scenes)
          {
            TableStageOptions options;
            options.pictures = !o->no_pictures;
            const TableStageReport report =
                update_contact_table(read_scene(s.file), table, options);
            if (rank == 0 && report.fe_runs > 0)
              std::cout << s.name << ": " << report.fe_runs << " FE cells\n";
          }
        on_root(comm, [&] { make_figures("contact-curves", table, !o->no_pictures); });

        // The scenes, shared among the ranks.
        std::vector<double> seconds(scenes.size(), 0.0);
        on_every_rank(comm, [&] {
          for (std::size_t k = rank; k < scenes.size(); k += ranks)
            {
              const auto      start = std::chrono::steady_clock::now();
              PipelineOptions options;
              options.pictures     = !o->no_pictures;
              options.update_table = false;
              options.announce     = false;
              options.comm         = MPI_COMM_SELF; // this scene is this rank's alone
              run_pipeline(read_scene(scenes[k].file), scenes[k].out, options);
              seconds[k] =
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
              std::cout << "rank " << rank << ": " << scenes[k].name << " done (" << std::fixed
                        << std::setprecision(1) << seconds[k] << " s)" << std::endl;
            }
        });
        MPI_Allreduce(MPI_IN_PLACE, seconds.data(), seconds.size(), MPI_DOUBLE, MPI_SUM, comm);
        if (rank != 0)
          return 0;

        std::ostringstream csv;
        csv << "scene";
        for (const auto &s : sweep)
          csv << ',' << s.path;
        csv << ",stage,peak_stress_kPa,pair_fraction_at_max_strain,stress_drops,"
               "reversibility_rms_per_lattice_constant,wall_s\n";
        for (std::size_t k = 0; k < scenes.size(); ++k)
          {
            const Metrics m = metrics_of(scenes[k].out);
            csv << scenes[k].name;
            for (const auto &v : scenes[k].values)
              csv << ',' << v;
            csv << ',' << m.stage << ',' << number_or_empty(m.peak_stress_kPa) << ','
                << number_or_empty(m.pair_fraction) << ',' << m.stress_drops << ','
                << number_or_empty(m.reversibility) << ',' << std::setprecision(3) << seconds[k]
                << '\n';
          }
        write_file_atomically(out / "summary.csv", csv.str());
        make_figures("study", out / "summary.csv", !o->no_pictures);
        std::ostringstream gaps;
        bool               any_gaps = false;
        for (std::size_t k = 0; k < scenes.size(); ++k)
          {
            const fs::path file = scenes[k].out / "bands" / "gaps.csv";
            if (!fs::exists(file))
              continue;
            const CsvRows rows = parse_csv(read_file(file), file.string());
            if (!any_gaps)
              {
                gaps << "scene";
                for (const auto &s : sweep)
                  gaps << ',' << s.path;
                for (const std::string &h : rows.header)
                  gaps << ',' << h;
                gaps << '\n';
                any_gaps = true;
              }
            for (const auto &row : rows.rows)
              {
                if (row.fields.front().rfind("inc", 0) == 0)
                  continue; // the gap map stays in the scene's folder
                gaps << scenes[k].name;
                for (const auto &v : scenes[k].values)
                  gaps << ',' << v;
                for (const std::string &f : row.fields)
                  gaps << ',' << f;
                gaps << '\n';
              }
          }
        if (any_gaps)
          {
            write_file_atomically(out / "gaps.csv", gaps.str());
            make_figures("study-gaps", out / "gaps.csv", !o->no_pictures);
          }
        std::cout << csv.str() << "summary: " << (out / "summary.csv").string() << '\n';
        return 0;
      };
    });
  }
} // namespace softcrystal
