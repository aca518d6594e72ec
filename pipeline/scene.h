// Scene files: everything one crystal study needs, read from a deal.II
// ParameterHandler .prm file into the plain settings structs of fit/ and
// dem/ (which know nothing of deal.II).
//
// Subsections: Materials (a library file plus per-material subsections with
// c1 [MPa], K [MPa], density [t/mm^3]), Crystal, Loading, Contact, DEM,
// Minimiser, Analysis, FE contact (the table stage's solver), FE crystal,
// Output.
// Every entry has a documented default and a Patterns range; a bad value or
// an unknown key is refused with file, line, parameter and allowed range.
#pragma once

#include "common/material.h"
#include "dem/contact_laws.h"
#include "geometry/crystal.h"
#include "dem/settings.h"
#include "dem/structure.h"
#include "fem/contact_cell.h"
#include "fem/crystal_fe.h"
#include "pipeline/parameters.h"

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace softcrystal
{
  struct Scene
  {
    std::string                     name; ///< the file's stem
    std::filesystem::path           file;
    std::filesystem::path           library; ///< the materials library read first (or empty)
    std::map<std::string, Material> materials;
    CrystalSettings                 crystal;
    LoadingSettings                 loading;
    ContactSettings                 contact;
    DemSettings                     dem;
    MinimiserSettings               minimiser;
    StructureSettings               structure;
    FeContactSettings               fe;
    FeCrystalSettings               fe_crystal; ///< crystal, materials, loading filled in
    OutputSettings                  output;
    BandsStageSettings              bands;
    /// The top-level subsections the scene file itself opens ("Bands": the
    /// bands stage runs, stages.registry `when = section:Bands`).
    std::set<std::string> sections;
    /// Every declared entry with the value in effect (the file's, the
    /// library's or the default), as ("DEM/skin", canonical text): numbers
    /// printed exactly (exact_string), so that 0.10 and 1e-1 are one value.
    /// Stage keys hash the entries each stage reads (stage_registry.h).
    std::vector<std::pair<std::string, std::string>> entries;

    /// Density per species of the crystal [t/mm^3].
    std::array<double, 2> densities() const;
    /// The material of a species of the crystal (0 large, 1 small).
    const Material &species_material(int species) const;

    const Material &material(const std::string &name) const;

    /// The scene's contact table, read with the scene's rules (the cap on
    /// approximated rows): every stage reads its laws through here.
    ContactTable contact_table() const;

    /// The DEM's and the minimiser's contact laws for `crystal` from
    /// `table`, with the scene's contact model (Contact/model, kappa; the
    /// disks' compliance from their materials and the plane).
    LawSet laws(const ContactTable &table, const Crystal &crystal) const;

    /// What a DEM or minimiser result came from (its provenance.txt): the
    /// scene and table files with their hashes, the code, the contact model
    /// and each law with its source.
    std::string provenance(const LawSet &laws) const;
  };

  /// The scene with Contact/model = pair (the stages beside a multi-contact
  /// run, stages.registry `pair-law-beside`): the same crystal, loading and
  /// pair laws, each contact at its own overlap.
  Scene with_pair_law(const Scene &scene);

  /// materials.at(name), or an InputError at `where` naming the defined ones.
  const Material &find_material(const std::map<std::string, Material> &materials,
                                const std::string &name, const std::string &where);

  /// Reads, validates and resolves a scene (paths relative to its folder).
  Scene read_scene(const std::filesystem::path &file);

  /// The materials of a library file (e.g. scenes/materials.prm).
  std::map<std::string, Material> read_material_library(const std::filesystem::path &file);

  /// The scene's parameters with their defaults, ranges and documentation,
  /// as a .prm text (for `softcrystal check --print-parameters`).
  std::string describe_scene_parameters();
} // namespace softcrystal
