// FE crystal against DEM and minimiser (see comparison.h).
#include "pipeline/comparison.h"

#include "common/errors.h"
#include "common/files.h"
#include "pipeline/figures.h"

#include <cmath>
#include <cstdio>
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

  void write_comparison(const std::filesystem::path &out, const bool pictures)
  {
    const Curve fe  = loading_curve(out / "fe-crystal" / "stress_strain.csv");
    const Curve dem = loading_curve(out / "dem" / "stress_strain.csv");
    const Curve em  = loading_curve(out / "em" / "stress_strain.csv");
    if (fe.strain.empty())
      throw InputError((out / "fe-crystal").string(), "no FE crystal stress-strain curve",
                       "the fe-crystal stage run first");
    std::ostringstream csv, summary;
    csv << "strain,fe_kPa,dem_kPa,em_kPa,dem_vs_fe,em_vs_fe\n";
    struct Parting
    {
      double first = NAN, largest = 0, at = NAN;
    };
    Parting parting[2];
    for (std::size_t k = 0; k < fe.strain.size(); ++k)
      {
        const double x = fe.strain[k], f = fe.stress[k];
        const double others[2] = {dem.at(x), em.at(x)};
        double       relative[2];
        for (int o = 0; o < 2; ++o)
          {
            relative[o] = x >= 0.01 && f > 0 ? (others[o] - f) / f : NAN;
            if (!std::isfinite(relative[o]))
              continue;
            if (std::isnan(parting[o].first) && std::abs(relative[o]) > 0.1)
              parting[o].first = x;
            if (std::abs(relative[o]) > std::abs(parting[o].largest))
              {
                parting[o].largest = relative[o];
                parting[o].at      = x;
              }
          }
        csv << number(x) << ',' << number(f) << ',' << number(others[0]) << ',' << number(others[1])
            << ',' << number(relative[0]) << ',' << number(relative[1]) << '\n';
      }
    const char *names[2]   = {"DEM", "minimiser"};
    const bool  present[2] = {!dem.strain.empty(), !em.strain.empty()};
    for (int o = 0; o < 2; ++o)
      {
        if (!present[o])
          {
            summary << names[o] << ": not run\n";
            continue;
          }
        summary << names[o] << " vs FE: ";
        if (std::isnan(parting[o].first))
          summary << "within 10 % at every strain >= 0.01";
        else
          summary << "parts by more than 10 % from strain " << number(parting[o].first);
        summary << "; largest difference " << number(100 * parting[o].largest) << " % at strain "
                << number(parting[o].at) << '\n';
      }
    write_file_atomically(out / "comparison.csv", csv.str());
    write_file_atomically(out / "comparison.txt", summary.str());
    make_figures("comparison", out / "comparison.csv", pictures);
  }
} // namespace softcrystal
