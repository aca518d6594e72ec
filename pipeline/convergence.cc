// Error against run time of a scene's stages (see convergence.h).
#include "pipeline/convergence.h"

#include "common/files.h"
#include "pipeline/figures.h"
#include "pipeline/stage_registry.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

namespace softcrystal
{

  namespace
  {
    namespace fs = std::filesystem;
    using Branch = std::vector<std::pair<double, double>>; // (strain, stress), sorted

    std::map<std::string, Branch> branches(const fs::path &file)
    {
      const CsvRows rows   = parse_csv(read_file(file), file.string());
      const long    strain = rows.column("strain"), stress = rows.column("stress_kPa"),
                 phase = rows.column("phase");
      std::map<std::string, Branch> out;
      for (const auto &row : rows.rows)
        out[row.fields[phase]].emplace_back(std::stod(row.fields[strain]),
                                            std::stod(row.fields[stress]));
      for (auto &[name, points] : out)
        std::sort(points.begin(), points.end());
      return out;
    }

    double interpolate(const Branch &points, const double x)
    {
      const auto upper =
          std::lower_bound(points.begin(), points.end(), std::make_pair(x, -HUGE_VAL));
      if (upper == points.begin())
        return points.front().second;
      if (upper == points.end())
        return points.back().second;
      const auto   lower = upper - 1;
      const double span  = upper->first - lower->first;
      return span > 0 ? lower->second + (upper->second - lower->second) * (x - lower->first) / span
                      : upper->second;
    }

    struct Variant
    {
      std::string label;
      Scene       scene;
    };

    /// Runs the variants (the first is the reference), compares each with
    /// it, and adds the scene's own run; writes <stage>.csv.
    void compare(const std::string &stage, const std::vector<Variant> &variants,
                 const fs::path &own, const std::string &parameters_header,
                 const std::function<std::string(const Scene &)> &parameters, const Scene &scene,
                 const fs::path &folder, const bool pictures)
    {
      for (const auto &v : variants)
        {
          const fs::path dir = folder / (stage + "-" + v.label);
          fs::create_directories(dir);
          const StageContext context{v.scene, folder, false, MPI_COMM_SELF, {}};
          find_stage(stage).run(context, dir);
        }
      const fs::path reference =
          folder / (stage + "-" + variants.front().label) / "stress_strain.csv";
      std::ostringstream csv;
      csv << "run," << parameters_header << ",wall_s,rms_rel_error,max_rel_error\n";
      const auto row = [&](const std::string &label, const Scene &s, const fs::path &dir) {
        const auto [rms, worst] = stress_curve_error(dir / "stress_strain.csv", reference);
        csv << label << ',' << parameters(s) << ','
            << exact_string(timing_value(dir / "timing.txt", "wall_seconds")) << ','
            << exact_string(rms) << ',' << exact_string(worst) << '\n';
      };
      for (const auto &v : variants)
        row(v.label, v.scene, folder / (stage + "-" + v.label));
      row("scene", scene, own);
      write_file_atomically(folder / (stage + ".csv"), csv.str());
      make_figures("convergence", folder / (stage + ".csv"), pictures);
    }
  } // namespace

  std::pair<double, double> stress_curve_error(const fs::path &curve, const fs::path &reference)
  {
    const auto ref = branches(reference), cur = branches(curve);
    double     peak = 0;
    for (const auto &[name, points] : ref)
      for (const auto &p : points)
        peak = std::max(peak, std::abs(p.second));
    double sum = 0, worst = 0;
    int    n = 0;
    for (const auto &[name, points] : ref)
      {
        const auto other = cur.find(name);
        if (other == cur.end() || points.size() < 2 || other->second.size() < 2)
          continue;
        const double top = std::min(points.back().first, other->second.back().first);
        for (int k = 0; k <= 200; ++k)
          {
            const double x = top * k / 200;
            const double e =
                std::abs(interpolate(other->second, x) - interpolate(points, x)) / peak;
            sum += e * e;
            worst = std::max(worst, e);
            ++n;
          }
      }
    if (n == 0 || !(peak > 0))
      throw NumericalError("convergence: no common strain range between " + curve.string() +
                           " and " + reference.string());
    return {std::sqrt(sum / n), worst};
  }

  void run_convergence(const Scene &scene, const fs::path &out, const bool pictures)
  {
    const fs::path folder = out / "convergence";
    fs::create_directories(folder);
    if (scene.output.stages.count("dem") > 0)
      {
        Scene reference = scene, faster = scene;
        reference.dem.safety      = 0.5 * scene.dem.safety;
        faster.loading.wall_speed = 2 * scene.loading.wall_speed;
        compare(
            "dem", {{"reference", reference}, {"rate-x2", faster}}, out / "dem",
            "safety,wall_speed_mm_s",
            [](const Scene &s) {
              return exact_string(s.dem.safety) + ',' + exact_string(s.loading.wall_speed);
            },
            scene, folder, pictures);
      }
    if (scene.output.stages.count("em") > 0)
      {
        // The reference: L-BFGS (force stop, FIRE polish) 100x tighter; FIRE
        // that tight needs far more iterations than a scene allows.
        Scene reference = scene, looser = scene;
        reference.minimiser.method    = MinimiserMethod::lbfgs;
        reference.minimiser.tolerance = 0.01 * scene.minimiser.tolerance;
        looser.minimiser.tolerance    = 10 * scene.minimiser.tolerance;
        compare(
            "em", {{"reference", reference}, {"tolerance-x10", looser}}, out / "em",
            "tolerance,increment",
            [](const Scene &s) {
              return exact_string(s.minimiser.tolerance) + ',' +
                     exact_string(s.minimiser.increment);
            },
            scene, folder, pictures);
      }
  }

  /// Stage convergence (pipeline/stages.registry).
  StageOutcome run_convergence_stage(const StageContext &context, const std::filesystem::path &)
  {
    run_convergence(context.scene, context.out, context.pictures);
    return {};
  }
} // namespace softcrystal
