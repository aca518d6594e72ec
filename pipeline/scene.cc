// Reading scene files with deal.II's ParameterHandler (see scene.h).
//
// Material names are not known in advance, so the Materials subsection is
// pre-scanned for the names of its subsections; they are then declared like
// every other entry, and the file is parsed strictly (unknown keys refused).
#include "pipeline/scene.h"

#include "pipeline/coupling_calibration.h"
#include "common/version.h"

#include "common/prm_text.h"

#include "common/files.h"

#include <deal.II/base/parameter_handler.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace softcrystal
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  const Material &find_material(const std::map<std::string, Material> &materials,
                                const std::string &material_name, const std::string &where)
  {
    const auto it = materials.find(material_name);
    if (it == materials.end())
      {
        std::string known;
        for (const auto &[name, m] : materials)
          known += (known.empty() ? "" : ", ") + name;
        throw InputError(where, "material '" + material_name + "' is not defined",
                         known.empty() ? "none defined" : known);
      }
    return it->second;
  }

  const Material &Scene::material(const std::string &material_name) const
  {
    return find_material(materials, material_name, file.string());
  }

  namespace
  {
    /// Names of the subsections directly inside "subsection Materials".
    std::set<std::string> material_names_in(const std::string &text)
    {
      const std::vector<std::string> names = prm_subsections(text, "Materials");
      return {names.begin(), names.end()};
    }

    void declare_material(ParameterHandler &prm)
    {
      prm.declare_entry("c1", "0", Patterns::Double(0),
                        "neo-Hookean c1 [MPa] (G = 2 c1); must be set");
      prm.declare_entry("K", "0", Patterns::Double(0), "bulk modulus K [MPa]; must be set");
      prm.declare_entry("density", "0", Patterns::Double(0),
                        "density [t/mm^3] (1050 kg/m^3 = 1.05e-9); must be set");
    }

    void declare(ParameterHandler &prm, const std::set<std::string> &materials)
    {
      prm.enter_subsection("Materials");
      prm.declare_entry("library", "materials.prm", Patterns::Anything(),
                        "a .prm file with more material subsections, read "
                        "first (relative to the scene file; empty: none)");
      for (const auto &name : materials)
        {
          prm.enter_subsection(name);
          declare_material(prm);
          prm.leave_subsection();
        }
      prm.leave_subsection();
      using namespace parameters;
      declare_subsection<CrystalSettings>(prm);
      declare_subsection<LoadingSettings>(prm);
      declare_subsection<ContactSettings>(prm);
      declare_subsection<DemSettings>(prm);
      declare_subsection<MinimiserSettings>(prm);
      declare_subsection<StructureSettings>(prm);
      declare_subsection<FeContactSettings>(prm);
      declare_subsection<FeCrystalSettings>(prm);
      declare_subsection<OutputSettings>(prm);
      declare_subsection<BandsStageSettings>(prm);
    }

    /// print_info() text of a deal.II exception, on one line.
    std::string one_line(const dealii::ExceptionBase &e)
    {
      std::ostringstream info;
      e.print_info(info);
      std::string text;
      for (const char ch : info.str())
        if (!(std::isspace(static_cast<unsigned char>(ch)) && !text.empty() && text.back() == ' '))
          text += std::isspace(static_cast<unsigned char>(ch)) ? ' ' : ch;
      return trim(text);
    }

    /// One-line message from a ParameterHandler exception (whose fields are
    /// private: the text of print_info() is taken apart instead).
    [[noreturn]] void rethrow_parameter_error(const std::string &file)
    {
      try
        {
          throw;
        }
      catch (const ParameterHandler::ExcInvalidEntryForPattern &e)
        {
          static const std::regex form(
              "Line <(\\d+)> of file <([^>]*)>: The entry value (.*) for the "
              "entry named (.*) does not match the given pattern: (.*)");
          const std::string text = one_line(e);
          std::smatch       m;
          if (std::regex_match(text, m, form))
            throw InputError(m[2].str() + ":" + m[1].str(), m[4].str() + " = '" + m[3].str() + "'",
                             m[5].str());
          throw InputError(file, text);
        }
      catch (const ParameterHandler::ExcCannotParseLine &e)
        {
          static const std::regex form("Line <(\\d+)> of file <([^>]*)>: (.*)");
          const std::string       text = one_line(e);
          std::smatch             m;
          if (std::regex_match(text, m, form))
            throw InputError(m[2].str() + ":" + m[1].str(), m[3].str(),
                             "the parameters of `softcrystal check --print-parameters`");
          throw InputError(file, text);
        }
      catch (const ParameterHandler::ExcNoSubsection &e)
        {
          static const std::regex form(
              "Line <(\\d+)> of file <([^>]*): There is no such subsection to be entered: (.*)");
          const std::string text = one_line(e);
          std::smatch       m;
          if (std::regex_match(text, m, form))
            throw InputError(m[2].str() + ":" + m[1].str(),
                             "unknown subsection '" + m[3].str() + "'",
                             "the subsections of `softcrystal check --print-parameters`");
          throw InputError(file, text);
        }
      catch (const dealii::ExceptionBase &e)
        {
          throw InputError(file, one_line(e));
        }
    }

    /// Parses the text of a .prm file into `prm`: checked first (no repeated
    /// entry or subsection, prm_text.h); skip_undefined for the probe pass.
    void parse_text(ParameterHandler &prm, const std::string &text,
                    const std::filesystem::path &file, const bool skip_undefined = false)
    {
      check_prm_text(text, file.string());
      try
        {
          std::istringstream in(text);
          prm.parse_input(in, file.string(), "", skip_undefined);
        }
      catch (...)
        {
          rethrow_parameter_error(file.string());
        }
    }

    /// Every entry of `prm` as (path, value), numbers printed exactly.
    std::vector<std::pair<std::string, std::string>> canonical_entries(const ParameterHandler &prm)
    {
      std::ostringstream text;
      prm.print_parameters(text, ParameterHandler::OutputStyle::ShortPRM);
      std::vector<std::pair<std::string, std::string>> entries = prm_entries(text.str());
      for (auto &[path, value] : entries)
        {
          const std::string trimmed = trim(value);
          char             *end     = nullptr;
          const double      number  = std::strtod(trimmed.c_str(), &end);
          value = !trimmed.empty() && end && *end == '\0' ? exact_string(number) : trimmed;
        }
      return entries;
    }
  } // namespace

  namespace
  {
    std::map<std::string, Material> materials_of(ParameterHandler            &prm,
                                                 const std::set<std::string> &names)
    {
      std::map<std::string, Material> materials;
      prm.enter_subsection("Materials");
      for (const auto &name : names)
        {
          prm.enter_subsection(name);
          Material m{name, prm.get_double("c1"), prm.get_double("K"), prm.get_double("density")};
          prm.leave_subsection();
          m.validate("Materials/" + name);
          materials.emplace(name, m);
        }
      prm.leave_subsection();
      return materials;
    }
  } // namespace

  std::map<std::string, Material> read_material_library(const std::filesystem::path &file)
  {
    const std::string           text  = read_file(file);
    const std::set<std::string> names = material_names_in(text);
    ParameterHandler            prm;
    declare(prm, names);
    parse_text(prm, text, file);
    return materials_of(prm, names);
  }

  Scene read_scene(const std::filesystem::path &file)
  {
    const std::string text = read_file(file);
    const auto folder = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
    const parameters::ParseContext where{file.string(), folder, file.stem().string()};
    // Pass 1: which library file, and which material names exist.
    ParameterHandler probe;
    probe.enter_subsection("Materials");
    probe.declare_entry("library", "materials.prm", Patterns::Anything());
    probe.leave_subsection();
    parse_text(probe, text, file, true);
    probe.enter_subsection("Materials");
    const std::string library_name = trim(probe.get("library"));
    probe.leave_subsection();

    std::set<std::string> names = material_names_in(text);
    std::filesystem::path library;
    std::string           library_text;
    if (!library_name.empty())
      {
        library      = where.resolve(library_name);
        library_text = read_file(library);
        for (const auto &name : material_names_in(library_text))
          names.insert(name);
      }

    // Pass 2: everything declared, strict parse (library first).
    ParameterHandler prm;
    declare(prm, names);
    if (!library.empty())
      parse_text(prm, library_text, library);
    parse_text(prm, text, file);

    Scene scene;
    scene.file    = file;
    scene.library = library;
    scene.name    = file.stem().string();

    scene.materials = materials_of(prm, names);

    using namespace parameters;
    parse_subsection(prm, scene.crystal, where);
    parse_subsection(prm, scene.loading, where);
    parse_subsection(prm, scene.contact, where);
    parse_subsection(prm, scene.dem, where);
    parse_subsection(prm, scene.minimiser, where);
    parse_subsection(prm, scene.structure, where);
    parse_subsection(prm, scene.fe, where);
    parse_subsection(prm, scene.fe_crystal, where);
    parse_subsection(prm, scene.output, where);
    parse_subsection(prm, scene.bands, where);
    for (const std::string &section : prm_subsections(text, ""))
      scene.sections.insert(section);

    // What one subsection takes from another: one crystal, one contact
    // model for every stage.
    for (const auto &name : {scene.crystal.large_material, scene.crystal.small_material})
      if (name != "rigid")
        scene.material(name);
    scene.fe.cell.plane        = scene.contact.plane;
    scene.fe.cell.thickness    = scene.crystal.thickness;
    FeCrystalSettings &crystal = scene.fe_crystal;
    crystal.plane              = scene.contact.plane;
    crystal.friction           = scene.contact.friction; // the DEM's mu
    crystal.max_strain         = scene.loading.max_strain;
    crystal.unload             = scene.loading.unload;
    crystal.crystal            = build_crystal(scene.crystal);
    for (unsigned species = 0; species < 2; ++species)
      if (crystal.crystal.count(Species(species)) > 0)
        crystal.materials[species] = scene.material(crystal.crystal.material[species]);
    if (scene.bands.strains.empty()) // the default: every 5 % from the initial state
      for (int k = 0; 0.05 * k <= scene.loading.max_strain * (1 + 1e-9); ++k)
        scene.bands.strains.push_back(0.05 * k);
    for (const double strain : scene.bands.strains)
      if (scene.sections.count("Bands") > 0 && strain > scene.loading.max_strain + 1e-12)
        throw InputError(file.string(), "Bands/strains lists " + short_string(strain),
                         "strains up to Loading/max strain = " +
                             short_string(scene.loading.max_strain));
    scene.entries = canonical_entries(prm);
    return scene;
  }

  ContactTable Scene::contact_table() const
  {
    ContactTable table = ContactTable::read(contact.table);
    table.set_max_approximation_error(contact.max_approximation_error);
    return table;
  }

  LawSet Scene::laws(const ContactTable &table, const Crystal &built) const
  {
    LawSet laws = LawSet::from_table(table, built, contact.plane);
    if (contact.model != ContactModel::multi_contact)
      return laws;
    MultiContactSettings &model = laws.multi_contact;
    model.enabled               = true;
    model.kappa                 = contact.kappa;
    model.saturation            = contact.coupling_saturation;
    if (contact.coupling_saturation_from_fe)
      {
        const CouplingCalibration calibration = read_coupling_calibration(*this, contact.table);
        model.saturation                      = calibration.beta;
        model.saturation_source               = "fitted to FE multi-contact cells (" +
                                  coupling_calibration_file(contact.table).filename().string() +
                                  ", rms " +
                                  short_string(100 * calibration.errors.front().rms_rel_error) +
                                  " %, fe:" + calibration.hash + ")";
      }
    model.frame     = contact.kernel_frame;
    model.radius    = built.radius;
    model.thickness = built.thickness;
    for (int s = 0; s < 2; ++s)
      {
        model.disk[s]         = DiskCompliance::of(species_material(s), contact.plane);
        model.species_name[s] = species_material(s).name;
        // The table's rule, which the calibration cells and the FE crystal
        // follow too: a much stiffer species is rigid against the other.
        model.rigid[s] = taken_rigid(species_material(1 - s), species_material(s), fe.rigid_limit);
      }
    model.reach = contact.reach * built.smallest_radius();
    return laws;
  }

  Scene with_pair_law(const Scene &scene)
  {
    Scene pair         = scene;
    pair.contact.model = ContactModel::pair;
    return pair;
  }

  std::string Scene::provenance(const LawSet &laws) const
  {
    std::ostringstream out;
    out << "scene: " << file.string() << " #" << content_hash(read_file(file))
        << "\ntable: " << contact.table.string() << " #" << content_hash(read_file(contact.table))
        << "\ncode: " << code_version() << "\ncontact model: " << laws.model_description() << '\n';
    for (std::size_t i = 0; i < laws.laws.size(); ++i)
      out << "law " << laws.labels[i] << ": k1=" << laws.laws[i].k1() << " k2=" << laws.laws[i].k2()
          << " alpha=" << laws.laws[i].alpha() << " (" << laws.sources[i] << ")\n";
    return out.str();
  }

  std::array<double, 2> Scene::densities() const
  {
    std::array<double, 2> density{0, 0};
    for (int s = 0; s < 2; ++s)
      density[s] = species_material(s).density;
    return density;
  }

  const Material &Scene::species_material(const int species) const
  {
    return material(species == 0 ? crystal.large_material : crystal.small_material);
  }

  std::string describe_scene_parameters()
  {
    ParameterHandler prm;
    declare(prm, {"<name>"});
    std::ostringstream out;
    prm.print_parameters(out, ParameterHandler::OutputStyle::PRM);
    return out.str();
  }
} // namespace softcrystal
