// `softcrystal fit CURVE.csv` (contact law from a force-overlap curve) and
// `softcrystal calibrate TEST.csv` (neo-Hookean law from a uniaxial test).
#include "pipeline/commands.h"
#include "pipeline/options.h"
#include "common/files.h"
#include "common/prm_text.h"
#include "fit/contact_fit.h"
#include "fit/material_fit.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>

namespace softcrystal
{
  void add_fit_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string           curve, weights = "relative";
      std::optional<double> delta_min, delta_max, max_rms_error;
      bool                  row        = false;
      std::string           material_a = "a", material_b = "b", plane;
      double                radius_a = 0, radius_b = 0;
      std::optional<double> thickness;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand("fit", "fit f = k1 d + k2 d^alpha to a curve");
    cmd->add_option("curve", o->curve, "CSV with overlap_mm,force_N")->required();
    cmd->add_option("--delta-min", o->delta_min, "smallest overlap fitted [mm]")
        ->check(non_negative_number());
    cmd->add_option("--delta-max", o->delta_max, "largest overlap fitted [mm]")
        ->check(positive_number());
    cmd->add_option("--max-rms-error", o->max_rms_error,
                    "refuse a fit with a larger rms relative error (default 0.05)")
        ->check(finite_number(0, true, 1));
    cmd->add_option("--weights", o->weights, "relative (default) or absolute")
        ->check(CLI::IsMember({"relative", "absolute"}));
    cmd->add_flag("--row", o->row, "also print the contact-table row");
    cmd->add_option("--material-a", o->material_a, "row: first material");
    cmd->add_option("--radius-a", o->radius_a, "row: first radius [mm]")->check(positive_number());
    cmd->add_option("--material-b", o->material_b, "row: second material or wall");
    cmd->add_option("--radius-b", o->radius_b, "row: second radius [mm] (not for a wall)")
        ->check(positive_number());
    cmd->add_option("--plane", o->plane, "row: stress or strain")
        ->check(CLI::IsMember({"stress", "strain"}));
    cmd->add_option("--thickness", o->thickness, "row: thickness [mm]")->check(positive_number());
    cmd->callback([&action, o] {
      action = [o] {
        const std::string       text  = read_file(o->curve);
        const ForceOverlapCurve curve = parse_curve(text, o->curve);
        ContactFitOptions       options;
        options.delta_min_mm = o->delta_min;
        options.delta_max_mm = o->delta_max;
        if (o->max_rms_error)
          options.max_rms_rel_error = *o->max_rms_error;
        if (o->row && !(o->radius_a > 0 && (o->material_b == "wall" || o->radius_b > 0)))
          throw InputError("fit --row", "--radius-a and --radius-b (for a disk) missing",
                           "--radius-a R --radius-b R, or --material-b wall");
        options.weights = o->weights == "absolute" ? FitWeights::absolute : FitWeights::relative;
        const auto       start = std::chrono::steady_clock::now();
        const ContactFit fit   = fit_contact_law(curve, options);
        const double     seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cout << summary_line(fit) << " seconds=" << seconds << '\n';
        if (o->row)
          {
            ContactRow row;
            row.kind          = {o->material_a, o->radius_a, o->material_b,
                        o->material_b == "wall" ? INFINITY : o->radius_b};
            row.law           = fit.law;
            row.delta_min_mm  = fit.delta_min_mm;
            row.delta_max_mm  = fit.delta_max_mm;
            row.rms_rel_error = fit.rms_rel_error;
            if (!o->plane.empty())
              row.plane = plane_from_string(o->plane, "--plane");
            row.thickness_mm = o->thickness;
            row.source       = "fit:" + o->curve + "#" + content_hash(text);
            ContactTable table;
            table.add(row);
            const std::string csv = table.to_csv();
            std::cout << csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
          }
        return 0;
      };
    });
  }

  void add_calibrate_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string           test, mode = "uniaxial-stress", compression = "negative";
      std::string           name, add_to;
      std::optional<double> ratio;
      double                density = 1.05e-9;
    };
    auto  o = std::make_shared<Options>();
    auto *cmd =
        app.add_subcommand("calibrate", "fit the neo-Hookean c1 (and K) to a uniaxial test");
    cmd->add_option("test", o->test, "CSV with strain,stress_kPa")->required();
    cmd->add_option("--mode", o->mode, "test kind")->check(CLI::IsMember({"uniaxial-stress"}));
    cmd->add_option("--ratio", o->ratio, "keep K/c1 fixed at this value")->check(positive_number());
    cmd->add_option("--compression", o->compression,
                    "sign of compression in the file: negative (default) or positive")
        ->check(CLI::IsMember({"negative", "positive"}));
    auto *name = cmd->add_option("--materials-name", o->name,
                                 "print a Materials subsection with this name (letters, digits, _)")
                     ->check(material_name());
    cmd->add_option("--density", o->density, "density for that subsection [t/mm^3]")
        ->check(finite_number(0, true, 1e-6));
    cmd->add_option("--add-to", o->add_to,
                    "write that subsection into the Materials of this .prm file (a scene or a "
                    "library; made if missing, the rest of the file kept as it was)")
        ->needs(name);
    cmd->callback([&action, o] {
      action = [o] {
        const UniaxialTest test = read_uniaxial_test(o->test, o->compression == "positive");
        const MaterialFit  fit  = fit_neo_hookean(test, o->ratio);
        std::cout.precision(8);
        std::cout << "c1_MPa=" << fit.c1 << " K_MPa=" << fit.bulk_modulus
                  << " K_over_c1=" << fit.bulk_modulus / fit.c1
                  << (fit.ratio_fixed ? " (fixed)" : " (fitted)")
                  << " rms_error_kPa=" << fit.rms_error_kPa
                  << " max_error_kPa=" << fit.max_error_kPa
                  << " rms_rel_error=" << fit.rms_rel_error << " evaluations=" << fit.evaluations
                  << '\n';
        const std::string entry =
            o->name.empty() ? "" : materials_subsection(o->name, fit, o->density);
        if (o->add_to.empty())
          std::cout << entry;
        else
          {
            // A material of that name already in the file is refused, not
            // replaced: the file is somebody's.
            const std::filesystem::path file = o->add_to;
            const std::string           text = std::filesystem::exists(file) ? read_file(file) : "";
            const auto                  names = prm_subsections(text, "Materials");
            if (std::find(names.begin(), names.end(), o->name) != names.end())
              throw InputError("--add-to " + file.string(),
                               "material '" + o->name + "' is already in it",
                               "a name not yet in its Materials subsection");
            const std::string updated =
                with_block_in_subsection(text, file.string(), "Materials", entry);
            if (file.has_parent_path())
              std::filesystem::create_directories(file.parent_path());
            write_file_atomically(file, updated);
            std::cout << "calibrate: material '" << o->name << "' added to " << file.string()
                      << '\n';
          }
        return 0;
      };
    });
  }
} // namespace softcrystal
