// Stage bands and `softcrystal bands SCENE [--out DIR]`: the phononic band
// structure of the crystal as it is compressed (thesis ch. 6; bands/).
//
// The states are the minimiser's (dem/minimiser.h, the scene's loading and
// settings, so the same states as the em stage): the walled crystal, whose
// centre cell is cut out (bands/primitive_cell.h), and a crystal periodic in
// x and y of Bands/periodic size, compressed alike (the period shrinking,
// the width held, a seeded imperfection).  Each state's cell gets contact
// springs from the table's laws at its static overlaps (bands/unit_cell.h)
// and its dispersion and complete gaps (bands/band_structure.h).
//
// Writes, into the stage folder:
//   gaps.csv        state,strain,cell,lower,upper,lower_hz,upper_hz: one row
//                   per complete gap (lower/upper in w~ = f A / c); state
//                   initial, eps05 ... (Bands/strains), unloaded, inc<N>
//   touchings.csv   the same columns: gaps narrower than Bands/touching
//   states.csv      every state: its strain, phase, cell, whether a
//                   periodic cell was found, its particles, contacts, lattice
//                   vectors and symmetry mismatch
//   <state>/dispersion.csv, <state>/dispersion_periodic.csv: the listed
//                   states' branches along the irreducible path, in Hz and w~
//   <state>/cell.csv, cell_periodic.csv: the cell drawn beside it
//   <state>/dispersion.png, gap_map.png (gap edges against strain), summary.md
#include "bands/primitive_cell.h"
#include "bands/settings.h"
#include "common/curve_rows.h"
#include "common/files.h"
#include "common/output_lock.h"
#include "dem/minimiser.h"
#include "pipeline/commands.h"
#include "pipeline/figures.h"
#include "pipeline/progress.h"
#include "pipeline/scene.h"
#include "pipeline/stage_registry.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    /// "initial" for 0, "eps05" for 0.05, "eps12p5" for 0.125.
    std::string state_label(const double strain)
    {
      if (strain == 0)
        return "initial";
      const double percent = 100 * strain;
      char         text[32];
      if (std::abs(percent - std::round(percent)) < 1e-9)
        std::snprintf(text, sizeof text, "eps%02ld", std::lround(percent));
      else
        {
          std::snprintf(text, sizeof text, "eps%05.2f", percent);
          for (char *c = text; *c; ++c)
            if (*c == '.')
              *c = 'p';
        }
      return text;
    }

    SpeciesInertia species_inertia(const Scene &scene, const BandsStageSettings &settings)
    {
      const double thickness =
          settings.mass_thickness > 0 ? settings.mass_thickness : scene.crystal.thickness;
      SpeciesInertia inertia;
      for (int s = 0; s < 2; ++s)
        {
          inertia.mass[s]    = scene.species_material(s).density * M_PI * thickness;
          inertia.inertia[s] = 0.5 * settings.inertia_scale;
        }
      return inertia;
    }

    const CurveRows &gap_rows()
    {
      static const CurveRows rows("bands gaps.csv", {{"state", "%s"},
                                                     {"strain", "%.6g"},
                                                     {"cell", "%s"},
                                                     {"lower", "%.6g"},
                                                     {"upper", "%.6g"},
                                                     {"lower_hz", "%.6g"},
                                                     {"upper_hz", "%.6g"}});
      return rows;
    }

    const CurveRows &state_rows()
    {
      static const CurveRows rows("bands states.csv", {{"state", "%s"},
                                                       {"strain", "%.6g"},
                                                       {"phase", "%s"},
                                                       {"cell", "%s"},
                                                       {"found", "%ld"},
                                                       {"periodic", "%ld"},
                                                       {"particles", "%ld"},
                                                       {"contacts", "%ld"},
                                                       {"t1x_mm", "%.6g"},
                                                       {"t1y_mm", "%.6g"},
                                                       {"t2x_mm", "%.6g"},
                                                       {"t2y_mm", "%.6g"},
                                                       {"mismatch", "%.4g"}});
      return rows;
    }

    /// The band structures of one run's states, and the files they make.
    class BandsRecorder
    {
    public:
      BandsRecorder(const Scene &scene, const Crystal &crystal, const LawSet &laws,
                    const std::filesystem::path &folder)
        : settings_(scene.bands)
        , laws_(laws)
        , folder_(folder)
        , inertia_(species_inertia(scene, scene.bands))
        , speed_(longitudinal_wave_speed(scene.species_material(0)))
        , lattice_constant_(crystal.lattice_constant)
        , overlap_limit_(scene.dem.overlap_limit)
        , gaps_(gap_rows().header() + "\n")
        , touchings_(gap_rows().header() + "\n")
        , states_(state_rows().header() + "\n")
      {
        settings_.bands.springs.contact_tolerance =
            settings_.contact_tolerance * crystal.smallest_radius();
      }

      /// One state of `cell` ("centre" | "periodic"); `listed` writes its
      /// dispersion and cell into <state>/.
      void add(const std::vector<std::string> &names, const double strain, const bool loading,
               const std::string &cell_kind, const Configuration &state, const bool listed)
      {
        FoundCell found =
            primitive_cell(state, lattice_constant_, inertia_, {settings_.symmetry_tolerance});
        std::optional<BandStructure> bands;
        UnitCell                     cell;
        if (found.cell)
          {
            cell = *found.cell;
            find_contacts(cell, laws_, settings_.bands.springs);
            // The cell's images may not overlap beyond what the minimiser
            // allows its disks (the DEM's blow-up limit).
            for (const CellContact &c : cell.contacts)
              {
                const double smaller =
                    std::min(cell.particles[c.p].radius, cell.particles[c.q].radius);
                if (c.overlap > overlap_limit_ * smaller)
                  {
                    found.cell.reset();
                    found.periodic = false;
                    found.reason   = "the cell's disks " + std::to_string(c.p) + " and " +
                                   std::to_string(c.q) + " overlap by " +
                                   short_string(c.overlap / smaller) +
                                   " of the smaller radius (more than DEM/overlap limit)";
                    break;
                  }
              }
            if (found.cell)
              bands = band_structure(cell, settings_.bands);
            else
              cell = UnitCell();
          }
        for (const std::string &name : names)
          {
            const Eigen::Matrix2d T = found.cell ? cell.lattice : Eigen::Matrix2d::Zero();
            states_ +=
                state_rows().row({name, strain, std::string(loading ? "loading" : "unloading"),
                                  cell_kind, long(found.cell ? 1 : 0), long(found.periodic ? 1 : 0),
                                  long(cell.particles.size()), long(cell.contacts.size()), T(0, 0),
                                  T(1, 0), T(0, 1), T(1, 1), found.mismatch}) +
                "\n";
            if (found.cell && !found.periodic)
              {
                ++approximate_[cell_kind];
                worst_[cell_kind] = std::max(worst_[cell_kind], found.mismatch);
              }
            if (!found.cell)
              {
                missing_.push_back(name + " (" + cell_kind + ", strain " + short_string(strain) +
                                   "): " + found.reason);
                continue;
              }
            for (const BandGap &gap : bands->gaps)
              (gap.touching ? touchings_ : gaps_) +=
                  gap_rows().row({name, strain, cell_kind, w(gap.lower, *bands),
                                  w(gap.upper, *bands), gap.lower, gap.upper}) +
                  "\n";
          }
        if (listed && found.cell)
          write_listed(names.front(), cell_kind, cell, *bands);
      }

      void finish(const bool pictures) const
      {
        write_file_atomically(folder_ / "gaps.csv", gaps_);
        write_file_atomically(folder_ / "touchings.csv", touchings_);
        write_file_atomically(folder_ / "states.csv", states_);
        std::ostringstream summary;
        summary << "Lattice dynamics of the contact network (thesis ch. 6): contact springs k_n = "
                   "f'(overlap) of the table's pair laws, k_t = "
                << settings_.bands.springs.tangential_ratio << " k_n"
                << (settings_.bands.springs.prestress ? ", with the pre-stress stiffness" : "")
                << (settings_.bands.springs.multi_contact
                        ? "; the normal stiffness is the Hessian of the multi-contact model (" +
                              laws_.model_description() + "): contacts on one disk coupled"
                        : std::string("; independent contact springs"))
                << "; w~ = f A / c, c = " << speed_ / 1000
                << " m/s (the large disks' longitudinal speed), A = (|t1| + |t2|) / 2. "
                   "Complete gaps over a "
                << settings_.bands.grid << " x " << settings_.bands.grid
                << " zone grid and the path: `bands/gaps.csv`; the states and their cells: "
                   "`bands/states.csv`.\n";
        for (const auto &[kind, count] : approximate_)
          summary << "\n"
                  << count << " " << kind
                  << " states are not periodic within the symmetry tolerance ("
                  << settings_.symmetry_tolerance
                  << " a): their cell is the nearest equivalent disks' (worst mismatch "
                  << short_string(worst_.at(kind)) << " a; `periodic` = 0 in states.csv).\n";
        if (!missing_.empty())
          {
            summary << "\nStates without a periodic cell (no band structure):\n\n";
            for (const std::string &line : missing_)
              summary << "- " << line << "\n";
          }
        write_file_atomically(folder_ / "summary.md", summary.str());
        make_figures("bands", folder_, pictures);
      }

    private:
      double w(const double hz, const BandStructure &bands) const
      {
        return nondimensional_frequency(hz, bands.length, speed_);
      }

      void write_listed(const std::string &name, const std::string &cell_kind, const UnitCell &cell,
                        const BandStructure &bands) const
      {
        const std::filesystem::path dir    = folder_ / name;
        const std::string           suffix = cell_kind == "centre" ? "" : "_" + cell_kind;
        std::filesystem::create_directories(dir);
        std::vector<CurveRows::Column> columns = {
            {"s_per_mm", "%.8g"}, {"kx_per_mm", "%.8g"}, {"ky_per_mm", "%.8g"}, {"label", "%s"}};
        const int branches = cell.dofs();
        for (int b = 1; b <= branches; ++b)
          columns.push_back({"f" + std::to_string(b) + "_hz", "%.8g"});
        for (int b = 1; b <= branches; ++b)
          columns.push_back({"w" + std::to_string(b), "%.8g"});
        const CurveRows rows("bands dispersion.csv", columns);
        std::string     text = rows.header() + "\n";
        for (std::size_t i = 0; i < bands.path.size(); ++i)
          {
            const PathSample             &sample = bands.path[i];
            std::vector<CurveRows::Value> values = {
                sample.coordinate, sample.point.k[0], sample.point.k[1],
                sample.point.label.empty() ? std::string("-") : sample.point.label};
            for (int b = 0; b < branches; ++b)
              values.push_back(bands.path_hz[i][b]);
            for (int b = 0; b < branches; ++b)
              values.push_back(w(bands.path_hz[i][b], bands));
            text += rows.row(values) + "\n";
          }
        write_file_atomically(dir / ("dispersion" + suffix + ".csv"), text);

        const CurveRows cell_rows("bands cell.csv", {{"kind", "%s"},
                                                     {"x_mm", "%.8g"},
                                                     {"y_mm", "%.8g"},
                                                     {"radius_mm", "%.8g"},
                                                     {"species", "%ld"}});
        std::string     cell_text = cell_rows.header() + "\n";
        for (int c = 0; c < 2; ++c)
          cell_text += cell_rows.row({std::string(c == 0 ? "t1" : "t2"), cell.lattice(0, c),
                                      cell.lattice(1, c), 0.0, long(-1)}) +
                       "\n";
        for (const CellParticle &p : cell.particles)
          cell_text += cell_rows.row({std::string("particle"), p.position[0], p.position[1],
                                      p.radius, long(p.species)}) +
                       "\n";
        write_file_atomically(dir / ("cell" + suffix + ".csv"), cell_text);
      }

      BandsStageSettings            settings_;
      const LawSet                 &laws_;
      std::filesystem::path         folder_;
      SpeciesInertia                inertia_;
      double                        speed_, lattice_constant_, overlap_limit_;
      std::string                   gaps_, touchings_, states_;
      std::vector<std::string>      missing_;
      std::map<std::string, long>   approximate_;
      std::map<std::string, double> worst_;
    };

    /// Runs the minimiser's load path on `crystal`, handing each state to
    /// the recorder: the listed ones with their names, every increment as
    /// inc<N> when the gap map is on.
    void record_path(const Scene &scene, const Crystal &crystal, const ContactTable &table,
                     const std::string &cell_kind, BandsRecorder &recorder, Progress &progress,
                     const double progress_from, const double progress_share)
    {
      const BandsStageSettings &settings    = scene.bands;
      const LawSet              laws        = scene.laws(table, crystal);
      DemSystem                 system      = make_em_system(crystal, scene.densities(), laws,
                                                             scene.dem.skin * crystal.smallest_radius());
      std::size_t               next_listed = 0;
      long                      increment   = 0;
      const bool listed_zero = !settings.strains.empty() && settings.strains.front() == 0;
      if (listed_zero)
        next_listed = 1;
      const double tolerance = 0.5 * scene.minimiser.increment;
      EmObserver   observer;
      observer.snapshot = [&](const std::string &label, const DemSystem &s) {
        if (label == "initial" && listed_zero)
          recorder.add({"initial"}, 0, true, cell_kind, s.configuration(), true);
        if (label == "unloaded" && settings.unloaded)
          recorder.add({"unloaded"}, 0, false, cell_kind, s.configuration(), true);
      };
      observer.row = [&](const EmRow &r, const DemSystem &s) {
        ++increment;
        std::vector<std::string> names;
        if (r.loading && next_listed < settings.strains.size() &&
            r.strain >= settings.strains[next_listed] - tolerance)
          names.push_back(state_label(settings.strains[next_listed++]));
        if (settings.gap_map)
          names.push_back("inc" + std::to_string(increment));
        if (!names.empty())
          recorder.add(names, r.strain, r.loading, cell_kind, s.configuration(),
                       names.front().rfind("inc", 0) != 0);
      };
      observer.progress = [&](const double done, const EmRow &r) {
        char text[120];
        std::snprintf(text, sizeof text, "%s cell strain=%.4f", cell_kind.c_str(), r.strain);
        progress.update(progress_from + progress_share * done, text);
      };
      run_quasi_static(system, scene.loading, scene.minimiser, observer);
    }
  } // namespace

  int run_bands(const Scene &scene, const std::filesystem::path &out, const bool pictures,
                const bool quiet)
  {
    const auto                start  = std::chrono::steady_clock::now();
    const ContactTable        table  = scene.contact_table();
    const Crystal             walled = build_crystal(scene.crystal);
    const LawSet              laws   = scene.laws(table, walled);
    BandsRecorder             recorder(scene, walled, laws, out);
    Progress                  progress("bands " + scene.name);
    const BandsStageSettings &settings = scene.bands;
    const double              share    = settings.centre_cell && settings.periodic_cell ? 0.5 : 1.0;
    if (settings.centre_cell)
      record_path(scene, walled, table, "centre", recorder, progress, 0, share);
    if (settings.periodic_cell)
      {
        CrystalSettings periodic = scene.crystal;
        periodic.nx_large = periodic.ny_large = settings.periodic_size;
        periodic.periodic_x = periodic.periodic_y = true;
        periodic.imperfection                     = settings.periodic_imperfection;
        record_path(scene, build_crystal(periodic), table, "periodic", recorder, progress,
                    settings.centre_cell ? 0.5 : 0, share);
      }
    recorder.finish(pictures);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_file_atomically(out / "timing.txt", "wall_seconds: " + std::to_string(seconds) + "\n");
    if (!quiet)
      std::cout << "bands: " << scene.name << " -> " << out.string() << " (" << seconds << " s)\n";
    return 0;
  }

  /// Stage bands (pipeline/stages.registry).
  StageOutcome run_bands_stage(const StageContext &context, const std::filesystem::path &folder)
  {
    run_bands(context.scene, folder, context.pictures, true);
    return {};
  }

  void add_bands_command(CLI::App &app, Action &action)
  {
    struct Options
    {
      std::string scene, out;
      bool        no_pictures = false;
    };
    auto  o   = std::make_shared<Options>();
    auto *cmd = app.add_subcommand(
        "bands", "phononic band structure of the minimiser's states (thesis ch. 6)");
    cmd->add_option("scene", o->scene, "scene .prm file (its Bands subsection)")->required();
    cmd->add_option("--out", o->out, "output folder (default: the scene's, bands/)");
    cmd->add_flag("--no-pictures", o->no_pictures, "CSV only: no PNG");
    cmd->callback([&action, o] {
      action = [o] {
        const Scene                 scene = read_scene(o->scene);
        const std::filesystem::path out =
            o->out.empty() ? scene.output.folder / "bands" : std::filesystem::path(o->out);
        const OutputLock lock(out);
        return run_bands(scene, out, !o->no_pictures, false);
      };
    });
  }
} // namespace softcrystal
