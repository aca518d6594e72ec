// Reading scene files with deal.II's ParameterHandler (see scene.h).
//
// Material names are not known in advance, so the Materials subsection is
// pre-scanned for the names of its subsections; they are then declared like
// every other entry, and the file is parsed strictly (unknown keys refused).
#include "pipeline/scene.h"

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
      prm.declare_entry("K", "0", Patterns::Double(0),
                        "bulk modulus K [MPa]; must be set");
      prm.declare_entry("density", "0", Patterns::Double(0),
                        "density [t/mm^3] (1050 kg/m^3 = 1.05e-9); must be set");
    }

    void declare(ParameterHandler &prm, const std::set<std::string> &materials)
    {
      const CrystalSettings c;
      const LoadingSettings l;
      const ContactSettings k;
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

      prm.enter_subsection("Crystal");
      prm.declare_entry("nx", std::to_string(c.nx_large),
                        Patterns::Integer(1, 100000),
                        "large disks per row");
      prm.declare_entry("ny", std::to_string(c.ny_large),
                        Patterns::Integer(1, 100000),
                        "large disks per column");
      prm.declare_entry("R", exact_string(c.radius_large), Patterns::Double(1e-3, 1e4),
                        "large radius [mm]");
      prm.declare_entry("r", exact_string(c.radius_small), Patterns::Double(1e-3, 1e4),
                        "small radius [mm] (ignored when chi is set)");
      prm.declare_entry("chi", "", Patterns::Anything(),
                        "size ratio r/R in (0, 1]; empty: use r");
      prm.declare_entry("large material", c.large_material,
                        Patterns::Anything(), "material of the large disks");
      prm.declare_entry("small material", c.small_material,
                        Patterns::Anything(), "material of the small disks");
      prm.declare_entry("thickness", exact_string(c.thickness),
                        Patterns::Double(1e-3, 1e4), "cylinder length [mm]");
      prm.declare_entry("imperfection", exact_string(c.imperfection),
                        Patterns::Double(0, 0.1),
                        "position jitter amplitude / R (uniform, fixed seed)");
      prm.declare_entry("initial overlap", exact_string(c.initial_overlap),
                        Patterns::Double(0),
                        "pre-compression [mm]: lattice constant shrunk by sqrt(2) times it");
      prm.declare_entry("seed", std::to_string(c.seed),
                        Patterns::Integer(0), "seed of the jitter");
      prm.leave_subsection();

      prm.enter_subsection("Loading");
      prm.declare_entry("wall speed", exact_string(l.wall_speed),
                        Patterns::Double(1e-6, 1e6), "top-wall speed [mm/s]");
      prm.declare_entry("max strain", exact_string(l.max_strain),
                        Patterns::Double(0, 0.6), "nominal strain to reach");
      prm.declare_entry("unload", l.unload ? "true" : "false",
                        Patterns::Bool(), "move back up to zero strain");
      prm.leave_subsection();

      prm.enter_subsection("Contact");
      prm.declare_entry("table", k.table.string(), Patterns::Anything(),
                        "contact table CSV (relative to the scene file)");
      prm.declare_entry("friction", exact_string(k.friction),
                        Patterns::Double(0, 10), "Coulomb coefficient mu");
      prm.declare_entry("tangential ratio", exact_string(k.tangential_ratio),
                        Patterns::Double(0, 10), "kt / kn");
      prm.declare_entry("plane", to_string(k.plane),
                        Patterns::Selection("stress|strain"),
                        "2D model of the FE contacts");
      prm.declare_entry("max approximation error", exact_string(k.max_approximation_error),
                        Patterns::Double(0, 10),
                        "refuse a nearest-ratio approximated row whose estimated error "
                        "is larger (a fraction; `softcrystal table` computes the row)");
      prm.leave_subsection();

      const DemSettings d;
      prm.enter_subsection("DEM");
      prm.declare_entry("time step", exact_string(d.time_step), Patterns::Double(0, 1),
                        "fixed time step [s]; 0: adaptive from the contacts present");
      prm.declare_entry("safety", exact_string(d.safety), Patterns::Double(1e-3, 1),
                        "adaptive step = safety * critical step of the stiffest contact");
      prm.declare_entry("max time step", exact_string(d.max_time_step),
                        Patterns::Double(1e-12, 1), "cap of the adaptive step [s]");
      prm.declare_entry("damping ratio", exact_string(d.damping_ratio),
                        Patterns::Double(0, 10),
                        "normal viscous damping as a ratio to critical, zeta: "
                        "force 2 zeta sqrt(kn m_eff) * approach speed");
      prm.declare_entry("background damping", exact_string(d.background_damping),
                        Patterns::Double(0, 1e6), "c [1/s]: force -m c v on every particle");
      prm.declare_entry("skin", exact_string(d.skin), Patterns::Double(1e-3, 10),
                        "neighbour-list skin / smallest radius");
      prm.declare_entry("overlap limit", exact_string(d.overlap_limit),
                        Patterns::Double(1e-3, 2),
                        "blow-up if an overlap exceeds this fraction of the smaller radius");
      prm.declare_entry("energy tolerance", exact_string(d.energy_tolerance),
                        Patterns::Double(1e-9, 1),
                        "blow-up if energy created (stored + dissipated - work) "
                        "exceeds this fraction of the energy scale");
      prm.declare_entry("output interval", exact_string(d.output_interval),
                        Patterns::Double(1e-6, 1), "strain between stress-strain rows");
      prm.declare_entry("max wall travel", exact_string(d.max_wall_travel),
                        Patterns::Double(1e-9, 0.1),
                        "largest driven-wall travel in one step / smallest radius");
      prm.declare_entry("max steps", exact_string(d.max_steps), Patterns::Double(1, 1e15),
                        "refuse a run whose estimated step count is larger");
      prm.leave_subsection();

      const MinimiserSettings m;
      prm.enter_subsection("Minimiser");
      prm.declare_entry("method", "fire", Patterns::Selection("fire|lbfgs"),
                        "FIRE 2.0 (default) or L-BFGS (NLopt LD_LBFGS)");
      prm.declare_entry("increment", exact_string(m.increment), Patterns::Double(1e-6, 0.1),
                        "strain per wall step");
      prm.declare_entry("tolerance", exact_string(m.tolerance), Patterns::Double(1e-14, 1),
                        "converged when max |F| < tolerance * mean contact force");
      prm.declare_entry("max iterations", std::to_string(m.max_iterations),
                        Patterns::Integer(1), "force evaluations allowed per increment");
      prm.declare_entry("continue unconverged", m.continue_unconverged ? "true" : "false",
                        Patterns::Bool(),
                        "go on after an unconverged increment (marked in the output)");
      prm.declare_entry("preconditioned", m.preconditioned ? "true" : "false", Patterns::Bool(),
                        "FIRE masses proportional to each particle's contact stiffness");
      prm.declare_entry("dt start", exact_string(m.dt_start), Patterns::Double(1e-6, 10),
                        "FIRE initial step, x critical step");
      prm.declare_entry("dt max", exact_string(m.dt_max), Patterns::Double(1e-6, 10),
                        "FIRE largest step, x critical step");
      prm.declare_entry("dt min", exact_string(m.dt_min), Patterns::Double(1e-9, 10),
                        "FIRE smallest step, x critical step");
      prm.declare_entry("delay steps", std::to_string(m.n_delay), Patterns::Integer(0),
                        "FIRE N_delay");
      prm.declare_entry("f inc", exact_string(m.f_inc), Patterns::Double(1, 2), "FIRE dt growth");
      prm.declare_entry("f dec", exact_string(m.f_dec), Patterns::Double(0.01, 1), "FIRE dt cut");
      prm.declare_entry("alpha start", exact_string(m.alpha_start), Patterns::Double(0, 1),
                        "FIRE mixing at (re)start");
      prm.declare_entry("f alpha", exact_string(m.f_alpha), Patterns::Double(0, 1),
                        "FIRE mixing decay");
      prm.leave_subsection();

      const StructureSettings a;
      prm.enter_subsection("Analysis");
      prm.declare_entry("shape factor bins", std::to_string(a.bins), Patterns::Integer(1, 10000),
                        "histogram bins of the Voronoi shape factor");
      prm.declare_entry("shape factor min", exact_string(a.zeta_min), Patterns::Double(0),
                        "histogram range, lower end");
      prm.declare_entry("shape factor max", exact_string(a.zeta_max), Patterns::Double(0),
                        "histogram range, upper end");
      prm.declare_entry("all cells", a.interior_only ? "false" : "true", Patterns::Bool(),
                        "count cells clipped by the box too (default: interior cells only)");
      prm.leave_subsection();

      const FeContactSettings fe;
      prm.enter_subsection("FE contact");
      prm.declare_entry("degree", std::to_string(fe.cell.degree), Patterns::Integer(1, 4),
                        "displacement degree of the contact-cell FE runs");
      prm.declare_entry("refinements", std::to_string(fe.cell.refinements), Patterns::Integer(0, 6),
                        "global refinements of the Gmsh contact-cell meshes");
      prm.declare_entry("contact size", exact_string(fe.cell.mesh.contact_size), Patterns::Double(0),
                        "element size at the contact point / R");
      prm.declare_entry("far size", exact_string(fe.cell.mesh.far_size), Patterns::Double(0),
                        "element size away from it / R");
      prm.declare_entry("grading", exact_string(fe.cell.mesh.grading), Patterns::Double(0),
                        "distance / R over which the element size grows");
      prm.declare_entry("points", std::to_string(fe.cell.points), Patterns::Integer(4, 10000),
                        "overlaps per force-overlap curve");
      prm.declare_entry("delta max", exact_string(fe.delta_max_fraction), Patterns::Double(0.01, 0.8),
                        "largest overlap / R of the deforming body (identical disks: each)");
      prm.declare_entry("penalty factor", exact_string(fe.cell.penalty_factor), Patterns::Double(0),
                        "contact penalty = factor E / h (augmented Lagrangian: the result does "
                        "not depend on it)");
      prm.declare_entry("rigid counter-body limit", exact_string(fe.rigid_limit),
                        Patterns::Double(0, 1),
                        "a much stiffer counter-body is taken rigid when its estimated force "
                        "error 3 E_soft / E_hard is below this (0: never)");
      prm.leave_subsection();

      const FeCrystalSettings crystal;
      prm.enter_subsection("FE crystal");
      prm.declare_entry("degree", std::to_string(crystal.degree), Patterns::Integer(1, 3),
                        "displacement degree of the FE crystal");
      prm.declare_entry("boundary size", exact_string(crystal.boundary_size), Patterns::Double(0.01, 1),
                        "element size on the disk rims / the smallest radius");
      prm.declare_entry("centre size", exact_string(crystal.centre_size), Patterns::Double(0.01, 1),
                        "element size inside a disk / its radius");
      prm.declare_entry("refinements", std::to_string(crystal.refinements), Patterns::Integer(0, 3),
                        "global refinements of the crystal mesh");
      prm.declare_entry("strain step", exact_string(crystal.strain_step), Patterns::Double(1e-5, 0.1),
                        "strain between reported states (sub-stepped as needed)");
      prm.declare_entry("stabilisation", exact_string(crystal.stabilisation), Patterns::Double(0, 0.5),
                        "pseudo-viscous stabilisation c = this * E'_soft / r^2 (its work is "
                        "reported as a fraction of the strain energy)");
      prm.declare_entry("penalty factor", exact_string(crystal.penalty_factor), Patterns::Double(0),
                        "contact penalty = factor E' / node spacing (augmented Lagrangian)");
      prm.declare_entry("penetration tolerance", exact_string(crystal.penetration_tolerance),
                        Patterns::Double(0, 1),
                        "Uzawa updates until no node penetrates more than this x node spacing");
      prm.declare_entry("max newton iterations", std::to_string(crystal.max_newton), Patterns::Integer(1, 1000),
                        "Newton iterations of one solve before its sub-step is cut");
      prm.declare_entry("max stabilisation raises", std::to_string(crystal.max_snap_levels),
                        Patterns::Integer(0, 10),
                        "a sub-step that fails is retried with the stabilisation x " +
                          exact_string(crystal.snap_stabilisation_factor) +
                          " more each time, up to this many times, before it is halved (0: never; "
                          "a snap passes this way)");
      prm.declare_entry("max step cuts", std::to_string(crystal.max_step_cuts), Patterns::Integer(0, 20),
                        "halvings of a load step before the run fails (last good state saved)");
      prm.leave_subsection();

      prm.enter_subsection("Output");
      prm.declare_entry("folder", "", Patterns::Anything(),
                        "output folder; empty: out/<scene name> (git ignores out/)");
      prm.declare_entry("stages", "dem, em", Patterns::MultipleSelection(SOFTCRYSTAL_SELECTABLE_STAGES),
                        "what `softcrystal run` computes after the table: the DEM "
                        "compression, the energy minimisation, the FE crystal (then the "
                        "report compares them)");
      prm.leave_subsection();
    }

    /// print_info() text of a deal.II exception, on one line.
    std::string one_line(const dealii::ExceptionBase &e)
    {
      std::ostringstream info;
      e.print_info(info);
      std::string text;
      for (const char ch : info.str())
        if (!(std::isspace(static_cast<unsigned char>(ch)) && !text.empty() &&
              text.back() == ' '))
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
            throw InputError(m[2].str() + ":" + m[1].str(),
                             m[4].str() + " = '" + m[3].str() + "'", m[5].str());
          throw InputError(file, text);
        }
      catch (const ParameterHandler::ExcCannotParseLine &e)
        {
          static const std::regex form("Line <(\\d+)> of file <([^>]*)>: (.*)");
          const std::string text = one_line(e);
          std::smatch       m;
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

    std::filesystem::path resolve(const std::filesystem::path &base_folder,
                                  const std::string           &name)
    {
      const std::filesystem::path p(name);
      return p.is_absolute() ? p : base_folder / p;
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
          Material m{name, prm.get_double("c1"), prm.get_double("K"),
                     prm.get_double("density")};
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
    const std::string text   = read_file(file);
    const auto        folder = file.has_parent_path() ? file.parent_path()
                                                       : std::filesystem::path(".");
    // Pass 1: which library file, and which material names exist.
    ParameterHandler probe;
    probe.enter_subsection("Materials");
    probe.declare_entry("library", "materials.prm", Patterns::Anything());
    probe.leave_subsection();
    parse_text(probe, text, file, true);
    probe.enter_subsection("Materials");
    const std::string library_name = trim(probe.get("library"));
    probe.leave_subsection();

    std::set<std::string>  names = material_names_in(text);
    std::filesystem::path  library;
    std::string            library_text;
    if (!library_name.empty())
      {
        library      = resolve(folder, library_name);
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
    scene.name = file.stem().string();

    scene.materials = materials_of(prm, names);

    prm.enter_subsection("Crystal");
    CrystalSettings &c = scene.crystal;
    c.nx_large         = prm.get_integer("nx");
    c.ny_large         = prm.get_integer("ny");
    c.radius_large     = prm.get_double("R");
    c.radius_small     = prm.get_double("r");
    const std::string chi = trim(prm.get("chi"));
    if (!chi.empty())
      {
        const double value = parse_double(chi, file.string(), "Crystal/chi");
        if (!(value > 0 && value <= 1))
          throw InputError(file.string(), "Crystal/chi = " + chi, "(0, 1]");
        c.radius_small = value * c.radius_large;
      }
    c.large_material = trim(prm.get("large material"));
    c.small_material = trim(prm.get("small material"));
    c.thickness      = prm.get_double("thickness");
    c.imperfection   = prm.get_double("imperfection");
    c.seed           = static_cast<unsigned>(prm.get_integer("seed"));
    c.initial_overlap = prm.get_double("initial overlap");
    prm.leave_subsection();
    try
      {
        validate(c);
      }
    catch (const InputError &e)
      {
        throw InputError(file.string(), e.what());
      }
    for (const auto &name : {c.large_material, c.small_material})
      if (name != "rigid")
        scene.material(name);

    prm.enter_subsection("Loading");
    scene.loading.wall_speed = prm.get_double("wall speed");
    scene.loading.max_strain = prm.get_double("max strain");
    scene.loading.unload     = prm.get_bool("unload");
    prm.leave_subsection();
    if (!(scene.loading.wall_speed > 0))
      throw InputError(file.string(), "Loading/wall speed = 0", "> 0 mm/s");
    if (!(scene.loading.max_strain > 0))
      throw InputError(file.string(), "Loading/max strain = 0", "(0, 0.6]");

    prm.enter_subsection("Contact");
    scene.contact.table = resolve(folder, trim(prm.get("table")));
    scene.contact.friction         = prm.get_double("friction");
    scene.contact.tangential_ratio = prm.get_double("tangential ratio");
    scene.contact.plane = plane_from_string(prm.get("plane"), file.string());
    scene.contact.max_approximation_error = prm.get_double("max approximation error");
    prm.leave_subsection();

    prm.enter_subsection("DEM");
    DemSettings &d       = scene.dem;
    d.time_step          = prm.get_double("time step");
    d.safety             = prm.get_double("safety");
    d.max_time_step      = prm.get_double("max time step");
    d.damping_ratio      = prm.get_double("damping ratio");
    d.background_damping = prm.get_double("background damping");
    d.skin               = prm.get_double("skin");
    d.overlap_limit      = prm.get_double("overlap limit");
    d.energy_tolerance   = prm.get_double("energy tolerance");
    d.output_interval    = prm.get_double("output interval");
    d.max_wall_travel    = prm.get_double("max wall travel");
    d.max_steps          = prm.get_double("max steps");
    prm.leave_subsection();

    prm.enter_subsection("Minimiser");
    MinimiserSettings &m = scene.minimiser;
    m.method = prm.get("method") == "lbfgs" ? MinimiserMethod::lbfgs : MinimiserMethod::fire;
    m.increment            = prm.get_double("increment");
    m.tolerance            = prm.get_double("tolerance");
    m.max_iterations       = prm.get_integer("max iterations");
    m.continue_unconverged = prm.get_bool("continue unconverged");
    m.preconditioned       = prm.get_bool("preconditioned");
    m.dt_start             = prm.get_double("dt start");
    m.dt_max               = prm.get_double("dt max");
    m.dt_min               = prm.get_double("dt min");
    m.n_delay              = prm.get_integer("delay steps");
    m.f_inc                = prm.get_double("f inc");
    m.f_dec                = prm.get_double("f dec");
    m.alpha_start          = prm.get_double("alpha start");
    m.f_alpha              = prm.get_double("f alpha");
    prm.leave_subsection();
    if (!(m.dt_min <= m.dt_start && m.dt_start <= m.dt_max))
      throw InputError(file.string(), "Minimiser dt min/start/max", "dt min <= dt start <= dt max");

    prm.enter_subsection("Analysis");
    scene.structure.bins          = prm.get_integer("shape factor bins");
    scene.structure.zeta_min      = prm.get_double("shape factor min");
    scene.structure.zeta_max      = prm.get_double("shape factor max");
    scene.structure.interior_only = !prm.get_bool("all cells");
    prm.leave_subsection();
    if (!(scene.structure.zeta_max > scene.structure.zeta_min))
      throw InputError(file.string(), "Analysis shape factor range", "min < max");

    prm.enter_subsection("FE contact");
    FeContactSettings &fe       = scene.fe;
    fe.cell.degree              = prm.get_integer("degree");
    fe.cell.refinements         = prm.get_integer("refinements");
    fe.cell.mesh.contact_size   = prm.get_double("contact size");
    fe.cell.mesh.far_size       = prm.get_double("far size");
    fe.cell.mesh.grading        = prm.get_double("grading");
    fe.cell.points              = prm.get_integer("points");
    fe.delta_max_fraction       = prm.get_double("delta max");
    fe.cell.penalty_factor      = prm.get_double("penalty factor");
    fe.rigid_limit              = prm.get_double("rigid counter-body limit");
    fe.cell.plane               = scene.contact.plane;
    fe.cell.thickness           = scene.crystal.thickness;
    prm.leave_subsection();

    prm.enter_subsection("FE crystal");
    FeCrystalSettings &crystal    = scene.fe_crystal;
    crystal.degree                = prm.get_integer("degree");
    crystal.boundary_size         = prm.get_double("boundary size");
    crystal.centre_size           = prm.get_double("centre size");
    crystal.refinements           = prm.get_integer("refinements");
    crystal.strain_step           = prm.get_double("strain step");
    crystal.stabilisation         = prm.get_double("stabilisation");
    crystal.penalty_factor        = prm.get_double("penalty factor");
    crystal.penetration_tolerance = prm.get_double("penetration tolerance");
    crystal.max_step_cuts         = prm.get_integer("max step cuts");
    crystal.max_newton            = prm.get_integer("max newton iterations");
    crystal.max_snap_levels       = prm.get_integer("max stabilisation raises");
    crystal.plane                 = scene.contact.plane;
    crystal.friction              = scene.contact.friction; // the DEM's mu: one crystal
    crystal.max_strain            = scene.loading.max_strain;
    crystal.unload                = scene.loading.unload;
    crystal.crystal               = build_crystal(scene.crystal);
    for (unsigned species = 0; species < 2; ++species)
      if (crystal.crystal.count(Species(species)) > 0)
        crystal.materials[species] = scene.material(crystal.crystal.material[species]);
    prm.leave_subsection();

    prm.enter_subsection("Output");
    const std::string folder_name = trim(prm.get("folder"));
    scene.output.folder = folder_name.empty()
                            ? std::filesystem::path("out") / scene.name
                            : std::filesystem::path(folder_name);
    scene.output.stages.clear();
    for (const std::string &stage : dealii::Utilities::split_string_list(prm.get("stages")))
      scene.output.stages.insert(stage);
    prm.leave_subsection();
    scene.entries = canonical_entries(prm);
    return scene;
  }

  ContactTable Scene::contact_table() const
  {
    ContactTable table = ContactTable::read(contact.table);
    table.set_max_approximation_error(contact.max_approximation_error);
    return table;
  }

  std::array<double, 2> Scene::densities() const
  {
    std::array<double, 2> density{0, 0};
    const std::array<std::string, 2> names = {crystal.large_material, crystal.small_material};
    for (int s = 0; s < 2; ++s)
      density[s] = material(names[s]).density;
    return density;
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
