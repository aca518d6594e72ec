// Each settings struct's scene subsection, declared and parsed side by side
// (deal.II step-44: a parameter struct owns its declare_parameters and
// parse_parameters).  The structs themselves live where they are used
// (geometry/, dem/, fem/, which know nothing of deal.II); here, in
// pipeline/, each gets a Subsection<Settings> with its name, the entries
// with their defaults (from a default-constructed struct), documentation
// and ranges (the Patterns: a value outside is refused by the reader, with
// file, line and range), and the checks that span several entries.
//
// A new entry is one declare_entry and one read in its struct's pair here;
// the stage keys pick it up by themselves (stage_registry.h).
#pragma once

#include "bands/settings.h"
#include "dem/settings.h"
#include "dem/structure.h"
#include "fem/contact_cell.h"
#include "fem/crystal_fe.h"
#include "geometry/crystal.h"

#include <deal.II/base/parameter_handler.h>

#include <filesystem>
#include <set>
#include <string>

namespace softcrystal
{
  struct OutputSettings
  {
    std::filesystem::path folder; ///< out/<scene name> unless set
    /// The selectable stages `softcrystal run` runs (pipeline/stages.registry).
    std::set<std::string> stages = {"dem", "em"};
  };

  /// How the table stage computes force-overlap curves (subsection
  /// "FE contact"): the contact-cell solver settings (bodies unset) and
  /// the overlap range.
  struct FeContactSettings
  {
    ContactCellSettings cell;
    double              delta_max_fraction = 0.3;   ///< of R of the deforming body
    double              rigid_limit        = 0.005; ///< rigid counter-body allowed below
    /// The multi-contact cells that calibrate the coupling saturation
    /// (Contact/coupling saturation = fe, coupling_calibration.h).
    double   coupling_contact_size = 0.02; ///< element size at the indenters / R
    double   coupling_rim_size     = 0.1;  ///< element size on the rim away from the indenters / R
    double   coupling_delta_max    = 0.15; ///< largest overlap of the four-indenter cells / R
    unsigned coupling_points       = 10;   ///< overlaps per cell
    /// Force tolerance of the cells with deformable indenters: two soft
    /// bodies' wide contacts, whose active set's edge chatters below it.
    double coupling_soft_force_tolerance = 1e-4;
  };

  namespace parameters
  {
    using dealii::ParameterHandler;

    /// Where the values come from: the file (for messages), its folder (the
    /// base of relative paths) and the scene's name (default output folder).
    struct ParseContext
    {
      std::string           file;
      std::filesystem::path folder;
      std::string           scene_name;

      /// A path of the file: relative to its folder unless absolute.
      std::filesystem::path resolve(const std::string &name) const
      {
        const std::filesystem::path path(name);
        return path.is_absolute() ? path : folder / path;
      }
    };

    /// Subsection<Settings>: `name`, `declare(prm)` inside the subsection,
    /// `parse(prm, settings, where)` inside it (throws InputError).
    template <class Settings>
    struct Subsection;

#define SOFTCRYSTAL_SUBSECTION(Settings, title)                                              \
  template <>                                                                                \
  struct Subsection<Settings>                                                                \
  {                                                                                          \
    static constexpr const char *name = title;                                               \
    static void                  declare(ParameterHandler &prm);                             \
    static void parse(ParameterHandler &prm, Settings &settings, const ParseContext &where); \
  }
    SOFTCRYSTAL_SUBSECTION(CrystalSettings, "Crystal");
    SOFTCRYSTAL_SUBSECTION(LoadingSettings, "Loading");
    SOFTCRYSTAL_SUBSECTION(ContactSettings, "Contact");
    SOFTCRYSTAL_SUBSECTION(DemSettings, "DEM");
    SOFTCRYSTAL_SUBSECTION(MinimiserSettings, "Minimiser");
    SOFTCRYSTAL_SUBSECTION(StructureSettings, "Analysis");
    SOFTCRYSTAL_SUBSECTION(FeContactSettings, "FE contact");
    SOFTCRYSTAL_SUBSECTION(FeCrystalSettings, "FE crystal");
    SOFTCRYSTAL_SUBSECTION(OutputSettings, "Output");
    SOFTCRYSTAL_SUBSECTION(BandsStageSettings, "Bands");
#undef SOFTCRYSTAL_SUBSECTION

    template <class Settings>
    void declare_subsection(ParameterHandler &prm)
    {
      prm.enter_subsection(Subsection<Settings>::name);
      Subsection<Settings>::declare(prm);
      prm.leave_subsection();
    }

    template <class Settings>
    void parse_subsection(ParameterHandler &prm, Settings &settings, const ParseContext &where)
    {
      prm.enter_subsection(Subsection<Settings>::name);
      Subsection<Settings>::parse(prm, settings, where);
      prm.leave_subsection();
    }
  } // namespace parameters
} // namespace softcrystal
