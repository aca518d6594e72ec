// FE crystal against DEM and minimiser (see comparison.h).
#include "pipeline/comparison.h"

#include "common/errors.h"
#include "common/files.h"
#include "pipeline/figures.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <vector>

namespace softcrystal
{
  namespace
  {
    struct Curve
    {
      std::vector<double> strain, stress;

      /// Linear interpolation; NaN outside the curve.
      double at(const double x) const
      {
        for (std::size_t k = 1; k < strain.size(); ++k)
          if (x >= strain[k - 1] - 1e-12 && x <= strain[k] + 1e-12)
            {
              const double span = strain[k] - strain[k - 1];
              const double t    = span > 0 ? (x - strain[k - 1]) / span : 0;
              return stress[k - 1] + t * (stress[k] - stress[k - 1]);
            }
        return NAN;
      }
    };

    /// The loading branch of a stress_strain.csv (empty if it is absent).
    Curve loading_curve(const std::filesystem::path &file)
    {
      Curve curve;
      if (!std::filesystem::exists(file))
        return curve;
      const CsvRows rows   = parse_csv(read_file(file), file.string());
      const long    strain = rows.column("strain"), stress = rows.column("stress_kPa"),
                 phase = rows.column("phase");
      for (const auto &row : rows.rows)
        if (row.fields[phase] == "loading")
          {
            curve.strain.push_back(std::stod(row.fields[strain]));
            curve.stress.push_back(std::stod(row.fields[stress]));
          }
      return curve;
    }

    std::string number(const double x)
    {
      if (!std::isfinite(x))
        return "";
      char text[32];
      std::snprintf(text, sizeof text, "%.6g", x);
      return text;
    }
  } // namespace

  void write_comparison(const std::filesystem::path &out, const std::set<std::string> &stages,
                        const bool pictures)
  {
    const Curve fe = loading_curve(out / "fe-crystal" / "stress_strain.csv");
    if (fe.strain.empty())
      throw InputError((out / "fe-crystal").string(), "no FE crystal stress-strain curve",
                       "the fe-crystal stage run first");
    struct Run
    {
      const char *stage = "", *name = "";
      bool  pair_law_twin = false; ///< stages.registry `pair-law-beside`: absent under the pair law
      Curve curve;
      std::string model; ///< its provenance's contact model line
      double      first_parting = NAN, largest = 0, largest_at = NAN;
    };
    const auto run_of = [](const char *stage, const char *name, const bool pair_law_twin) {
      Run run;
      run.stage         = stage;
      run.name          = name;
      run.pair_law_twin = pair_law_twin;
      return run;
    };
    std::vector<Run> runs = {run_of("dem", "DEM", false), run_of("em", "minimiser", false),
                             run_of("dem-pair", "DEM with the pair law", true),
                             run_of("em-pair", "minimiser with the pair law", true)};
    for (Run &run : runs)
      {
        if (stages.count(run.stage) == 0)
          continue; // a folder left by an earlier run of another scene setting
        run.curve                        = loading_curve(out / run.stage / "stress_strain.csv");
        const std::filesystem::path file = out / run.stage / "provenance.txt";
        if (std::filesystem::exists(file))
          {
            const std::string text = read_file(file), tag = "contact model: ";
            const auto        at = text.find(tag);
            if (at != std::string::npos)
              run.model = text.substr(at + tag.size(), text.find('\n', at) - at - tag.size());
          }
      }
    std::ostringstream csv, summary;
    csv << "strain,fe_kPa,dem_kPa,em_kPa,dem_vs_fe,em_vs_fe,dem_pair_kPa,em_pair_kPa,"
           "dem_pair_vs_fe,em_pair_vs_fe\n";
    for (std::size_t k = 0; k < fe.strain.size(); ++k)
      {
        const double x = fe.strain[k], f = fe.stress[k];
        double       stress[4], relative[4];
        for (std::size_t o = 0; o < runs.size(); ++o)
          {
            Run &run    = runs[o];
            stress[o]   = run.curve.at(x);
            relative[o] = x >= 0.01 && f > 0 ? (stress[o] - f) / f : NAN;
            if (!std::isfinite(relative[o]))
              continue;
            if (std::isnan(run.first_parting) && std::abs(relative[o]) > 0.1)
              run.first_parting = x;
            if (std::abs(relative[o]) > std::abs(run.largest))
              {
                run.largest    = relative[o];
                run.largest_at = x;
              }
          }
        csv << number(x) << ',' << number(f);
        for (const int o : {0, 1})
          csv << ',' << number(stress[o]);
        for (const int o : {0, 1})
          csv << ',' << number(relative[o]);
        for (const int o : {2, 3})
          csv << ',' << number(stress[o]);
        for (const int o : {2, 3})
          csv << ',' << number(relative[o]);
        csv << '\n';
      }
    for (const Run &run : runs)
      {
        if (run.curve.strain.empty())
          {
            if (!run.pair_law_twin)
              summary << run.name << ": not run\n";
            continue;
          }
        summary << run.name << " vs FE: ";
        if (std::isnan(run.first_parting))
          summary << "within 10 % at every strain >= 0.01";
        else
          summary << "parts by more than 10 % from strain " << number(run.first_parting);
        summary << "; largest difference " << number(100 * run.largest) << " % at strain "
                << number(run.largest_at) << '\n';
        if (!run.model.empty())
          summary << "  contact model: " << run.model << '\n';
      }
    write_file_atomically(out / "comparison.csv", csv.str());
    write_file_atomically(out / "comparison.txt", summary.str());
    make_figures("comparison", out / "comparison.csv", pictures);
  }
} // namespace softcrystal
