// The scene subsections of the settings structs (see parameters.h).
#include "pipeline/parameters.h"

#include "common/errors.h"
#include "common/files.h"

#include <cstdlib>

namespace softcrystal::parameters
{
  namespace Patterns = dealii::Patterns;

  void Subsection<CrystalSettings>::declare(ParameterHandler &prm)
  {
    const CrystalSettings c;
    prm.declare_entry("nx", std::to_string(c.nx_large), Patterns::Integer(1, 100000),
                      "large disks per row");
    prm.declare_entry("ny", std::to_string(c.ny_large), Patterns::Integer(1, 100000),
                      "large disks per column");
    prm.declare_entry("R", exact_string(c.radius_large), Patterns::Double(1e-3, 1e4),
                      "large radius [mm]");
    prm.declare_entry("r", exact_string(c.radius_small), Patterns::Double(1e-3, 1e4),
                      "small radius [mm] (ignored when chi is set)");
    prm.declare_entry("chi", "", Patterns::Anything(), "size ratio r/R in (0, 1]; empty: use r");
    prm.declare_entry("large material", c.large_material, Patterns::Anything(),
                      "material of the large disks");
    prm.declare_entry("small material", c.small_material, Patterns::Anything(),
                      "material of the small disks");
    prm.declare_entry("thickness", exact_string(c.thickness), Patterns::Double(1e-3, 1e4),
                      "cylinder length [mm]");
    prm.declare_entry("imperfection", exact_string(c.imperfection), Patterns::Double(0, 0.1),
                      "position jitter amplitude / R (uniform, fixed seed)");
    prm.declare_entry("initial overlap", exact_string(c.initial_overlap), Patterns::Double(0),
                      "pre-compression [mm]: lattice constant shrunk by sqrt(2) times it");
    prm.declare_entry("seed", std::to_string(c.seed), Patterns::Integer(0), "seed of the jitter");
    prm.declare_entry("periodic", "none", Patterns::Selection("none|x|y|xy"),
                      "periodic directions of the DEM and the minimiser: no walls there, "
                      "the lattice tiles the period, a periodic y is loaded by shrinking "
                      "the period (the FE crystal needs none)");
  }

  void Subsection<CrystalSettings>::parse(ParameterHandler &prm, CrystalSettings &c,
                                          [[maybe_unused]] const ParseContext &where)
  {
    c.nx_large            = prm.get_integer("nx");
    c.ny_large            = prm.get_integer("ny");
    c.radius_large        = prm.get_double("R");
    c.radius_small        = prm.get_double("r");
    const std::string chi = trim(prm.get("chi"));
    if (!chi.empty())
      {
        const double value = parse_double(chi, where.file, "Crystal/chi");
        if (!(value > 0 && value <= 1))
          throw InputError(where.file, "Crystal/chi = " + chi, "(0, 1]");
        c.radius_small = value * c.radius_large;
      }
    c.large_material           = trim(prm.get("large material"));
    c.small_material           = trim(prm.get("small material"));
    c.thickness                = prm.get_double("thickness");
    c.imperfection             = prm.get_double("imperfection");
    c.seed                     = static_cast<unsigned>(prm.get_integer("seed"));
    c.initial_overlap          = prm.get_double("initial overlap");
    const std::string periodic = prm.get("periodic");
    c.periodic_x               = periodic == "x" || periodic == "xy";
    c.periodic_y               = periodic == "y" || periodic == "xy";
    try
      {
        validate(c);
      }
    catch (const InputError &e)
      {
        throw InputError(where.file, e.what());
      }
  }

  void Subsection<LoadingSettings>::declare(ParameterHandler &prm)
  {
    const LoadingSettings l;
    prm.declare_entry("wall speed", exact_string(l.wall_speed), Patterns::Double(1e-6, 1e6),
                      "top-wall speed [mm/s]");
    prm.declare_entry("max strain", exact_string(l.max_strain), Patterns::Double(0, 0.6),
                      "nominal strain to reach");
    prm.declare_entry("unload", l.unload ? "true" : "false", Patterns::Bool(),
                      "move back up to zero strain");
  }

  void Subsection<LoadingSettings>::parse(ParameterHandler &prm, LoadingSettings &s,
                                          [[maybe_unused]] const ParseContext &where)
  {
    s.wall_speed = prm.get_double("wall speed");
    s.max_strain = prm.get_double("max strain");
    s.unload     = prm.get_bool("unload");
    if (!(s.wall_speed > 0))
      throw InputError(where.file, "Loading/wall speed = 0", "> 0 mm/s");
    if (!(s.max_strain > 0))
      throw InputError(where.file, "Loading/max strain = 0", "(0, 0.6]");
  }

  void Subsection<ContactSettings>::declare(ParameterHandler &prm)
  {
    const ContactSettings k;
    prm.declare_entry("table", k.table.string(), Patterns::Anything(),
                      "contact table CSV (relative to the scene file)");
    prm.declare_entry("friction", exact_string(k.friction), Patterns::Double(0, 10),
                      "Coulomb coefficient mu");
    prm.declare_entry("tangential ratio", exact_string(k.tangential_ratio), Patterns::Double(0, 10),
                      "kt / kn");
    prm.declare_entry("plane", to_string(k.plane), Patterns::Selection("stress|strain"),
                      "2D model of the FE contacts");
    prm.declare_entry("max approximation error", exact_string(k.max_approximation_error),
                      Patterns::Double(0, 10),
                      "refuse a nearest-ratio approximated row whose estimated error "
                      "is larger (a fraction; `softcrystal table` computes the row)");
    prm.declare_entry("model", "pair", Patterns::Selection("pair|multi-contact"),
                      "DEM and minimiser: each contact its pair law (pair), or the pair laws "
                      "coupled through each disk's elastic compliance (multi-contact)");
    prm.declare_entry("kappa", exact_string(k.kappa), Patterns::Double(0, 10),
                      "multi-contact: scale of the coupling (1: linear elasticity)");
    prm.declare_entry("coupling saturation", exact_string(k.coupling_saturation),
                      Patterns::Anything(),
                      "multi-contact: beta, the coupling saturating at large loads, each "
                      "contact entering its disk's terms with F (1 + (F / F0)^2)^(-1/2), "
                      "F0 = beta E' t R: a number in [0, 100] (0: linear elasticity at every "
                      "load; the FE multi-contact cell of a rubber disk: about 1), or fe: "
                      "fitted by the table stage to FE multi-contact cells of the crystal's "
                      "contact kinds (<table>-coupling.csv)");
    prm.declare_entry("kernel frame",
                      k.kernel_frame == KernelFrame::centre ? "centre" : "opposite support",
                      Patterns::Selection("opposite support|centre"),
                      "multi-contact: where a disk's Michell kernel is seen from: the FE pair "
                      "cell's opposite support (opposite contacts do not couple; the pair law "
                      "holds a contact's own load) or the centre (the first model, less each "
                      "contact's pair-cell opposite load); the same for loads in equilibrium");
    prm.declare_entry("reach", exact_string(k.reach), Patterns::Double(0, 1),
                      "multi-contact: the gap within which a contact takes part in the coupled "
                      "solve from the start, / smallest radius; contacts within twice it are "
                      "watched and take part where their disks' bulge closes them (one that "
                      "comes into sight already closed is an error)");
  }

  void Subsection<ContactSettings>::parse(ParameterHandler &prm, ContactSettings &s,
                                          [[maybe_unused]] const ParseContext &where)
  {
    s.table                   = where.resolve(trim(prm.get("table")));
    s.friction                = prm.get_double("friction");
    s.tangential_ratio        = prm.get_double("tangential ratio");
    s.plane                   = plane_from_string(prm.get("plane"), where.file);
    s.max_approximation_error = prm.get_double("max approximation error");
    s.model =
        prm.get("model") == "multi-contact" ? ContactModel::multi_contact : ContactModel::pair;
    s.kappa                       = prm.get_double("kappa");
    const std::string saturation  = trim(prm.get("coupling saturation"));
    s.coupling_saturation_from_fe = saturation == "fe";
    s.coupling_saturation         = 0;
    if (!s.coupling_saturation_from_fe)
      {
        char        *end   = nullptr;
        const double value = std::strtod(saturation.c_str(), &end);
        if (saturation.empty() || *end != '\0' || !(value >= 0 && value <= 100))
          throw InputError(where.file, "Contact/coupling saturation = " + saturation,
                           "a number in [0, 100], or fe");
        s.coupling_saturation = value;
      }
    s.reach = prm.get_double("reach");
    s.kernel_frame =
        prm.get("kernel frame") == "centre" ? KernelFrame::centre : KernelFrame::opposite_support;
  }

  void Subsection<DemSettings>::declare(ParameterHandler &prm)
  {
    const DemSettings d;
    prm.declare_entry("time step", exact_string(d.time_step), Patterns::Double(0, 1),
                      "fixed time step [s]; 0: adaptive from the contacts present");
    prm.declare_entry("safety", exact_string(d.safety), Patterns::Double(1e-3, 1),
                      "adaptive step = safety * critical step of the stiffest contact");
    prm.declare_entry("max time step", exact_string(d.max_time_step), Patterns::Double(1e-12, 1),
                      "cap of the adaptive step [s]");
    prm.declare_entry("damping ratio", exact_string(d.damping_ratio), Patterns::Double(0, 10),
                      "normal viscous damping as a ratio to critical, zeta: "
                      "force 2 zeta sqrt(kn m_eff) * approach speed");
    prm.declare_entry("background damping", exact_string(d.background_damping),
                      Patterns::Double(0, 1e6), "c [1/s]: force -m c v on every particle");
    prm.declare_entry("skin", exact_string(d.skin), Patterns::Double(1e-3, 10),
                      "neighbour-list skin / smallest radius");
    prm.declare_entry("overlap limit", exact_string(d.overlap_limit), Patterns::Double(1e-3, 2),
                      "blow-up if an overlap exceeds this fraction of the smaller radius");
    prm.declare_entry("energy tolerance", exact_string(d.energy_tolerance),
                      Patterns::Double(1e-9, 1),
                      "blow-up if energy created (stored + dissipated - work) "
                      "exceeds this fraction of the energy scale");
    prm.declare_entry("output interval", exact_string(d.output_interval), Patterns::Double(1e-6, 1),
                      "strain between stress-strain rows");
    prm.declare_entry("max wall travel", exact_string(d.max_wall_travel),
                      Patterns::Double(1e-9, 0.1),
                      "largest driven-wall travel in one step / smallest radius");
    prm.declare_entry("max steps", exact_string(d.max_steps), Patterns::Double(1, 1e15),
                      "refuse a run whose estimated step count is larger");
  }

  void Subsection<DemSettings>::parse(ParameterHandler &prm, DemSettings &d,
                                      [[maybe_unused]] const ParseContext &where)
  {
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
  }

  void Subsection<MinimiserSettings>::declare(ParameterHandler &prm)
  {
    const MinimiserSettings m;
    prm.declare_entry("method", "fire", Patterns::Selection("fire|lbfgs"),
                      "FIRE 2.0 (default) or L-BFGS (NLopt LD_LBFGS)");
    prm.declare_entry("increment", exact_string(m.increment), Patterns::Double(1e-6, 0.1),
                      "strain per wall step");
    prm.declare_entry("tolerance", exact_string(m.tolerance), Patterns::Double(1e-14, 1),
                      "converged when max |F| < tolerance * mean contact force");
    prm.declare_entry("max iterations", std::to_string(m.max_iterations), Patterns::Integer(1),
                      "force evaluations allowed per increment");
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
  }

  void Subsection<MinimiserSettings>::parse(ParameterHandler &prm, MinimiserSettings &m,
                                            [[maybe_unused]] const ParseContext &where)
  {
    m.method    = prm.get("method") == "lbfgs" ? MinimiserMethod::lbfgs : MinimiserMethod::fire;
    m.increment = prm.get_double("increment");
    m.tolerance = prm.get_double("tolerance");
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
    if (!(m.dt_min <= m.dt_start && m.dt_start <= m.dt_max))
      throw InputError(where.file, "Minimiser dt min/start/max", "dt min <= dt start <= dt max");
  }

  void Subsection<StructureSettings>::declare(ParameterHandler &prm)
  {
    const StructureSettings a;
    prm.declare_entry("shape factor bins", std::to_string(a.bins), Patterns::Integer(1, 10000),
                      "histogram bins of the Voronoi shape factor");
    prm.declare_entry("shape factor min", exact_string(a.zeta_min), Patterns::Double(0),
                      "histogram range, lower end");
    prm.declare_entry("shape factor max", exact_string(a.zeta_max), Patterns::Double(0),
                      "histogram range, upper end");
    prm.declare_entry("all cells", a.interior_only ? "false" : "true", Patterns::Bool(),
                      "count cells clipped by the box too (default: interior cells only)");
  }

  void Subsection<StructureSettings>::parse(ParameterHandler &prm, StructureSettings &s,
                                            [[maybe_unused]] const ParseContext &where)
  {
    s.bins          = prm.get_integer("shape factor bins");
    s.zeta_min      = prm.get_double("shape factor min");
    s.zeta_max      = prm.get_double("shape factor max");
    s.interior_only = !prm.get_bool("all cells");
    if (!(s.zeta_max > s.zeta_min))
      throw InputError(where.file, "Analysis shape factor range", "min < max");
  }

  void Subsection<FeContactSettings>::declare(ParameterHandler &prm)
  {
    const FeContactSettings fe;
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
                      "error 3 E_soft / E_hard is below this (0: never); the multi-contact "
                      "model's coupling takes such a species rigid too");
    prm.declare_entry("coupling contact size", exact_string(fe.coupling_contact_size),
                      Patterns::Double(0, 1),
                      "coupling calibration (Contact/coupling saturation = fe): element size at "
                      "the indenters of its multi-contact cells / R (a whole disk, whose "
                      "contacts need a finer mesh than the pair cell's quarter disk)");
    prm.declare_entry("coupling rim size", exact_string(fe.coupling_rim_size),
                      Patterns::Double(0, 1),
                      "coupling calibration: element size on the rim of its cells away from the "
                      "indenters / R (between coupling contact size and far size)");
    prm.declare_entry("coupling delta max", exact_string(fe.coupling_delta_max),
                      Patterns::Double(0.01, 0.25),
                      "coupling calibration: largest overlap / R of its four-indenter cells");
    prm.declare_entry("coupling points", std::to_string(fe.coupling_points),
                      Patterns::Integer(3, 1000), "coupling calibration: overlaps per cell");
  }

  void Subsection<FeContactSettings>::parse(ParameterHandler &prm, FeContactSettings &fe,
                                            [[maybe_unused]] const ParseContext &where)
  {
    fe.cell.degree            = prm.get_integer("degree");
    fe.cell.refinements       = prm.get_integer("refinements");
    fe.cell.mesh.contact_size = prm.get_double("contact size");
    fe.cell.mesh.far_size     = prm.get_double("far size");
    fe.cell.mesh.grading      = prm.get_double("grading");
    fe.cell.points            = prm.get_integer("points");
    fe.delta_max_fraction     = prm.get_double("delta max");
    fe.cell.penalty_factor    = prm.get_double("penalty factor");
    fe.rigid_limit            = prm.get_double("rigid counter-body limit");
    fe.coupling_contact_size  = prm.get_double("coupling contact size");
    fe.coupling_rim_size      = prm.get_double("coupling rim size");
    fe.coupling_delta_max     = prm.get_double("coupling delta max");
    fe.coupling_points        = prm.get_integer("coupling points");
    if (!(fe.coupling_contact_size > 0 && fe.coupling_contact_size <= fe.coupling_rim_size &&
          fe.coupling_rim_size <= fe.cell.mesh.far_size))
      throw InputError(where.file,
                       "FE contact/coupling rim size = " + short_string(fe.coupling_rim_size),
                       "between coupling contact size (" + short_string(fe.coupling_contact_size) +
                           ") and far size (" + short_string(fe.cell.mesh.far_size) + ")");
  }

  void Subsection<FeCrystalSettings>::declare(ParameterHandler &prm)
  {
    const FeCrystalSettings crystal;
    prm.declare_entry("degree", std::to_string(crystal.degree), Patterns::Integer(1, 3),
                      "displacement degree of the FE crystal");
    prm.declare_entry("boundary size", exact_string(crystal.boundary_size),
                      Patterns::Double(0.01, 1),
                      "element size on the disk rims / the smallest radius");
    prm.declare_entry("centre size", exact_string(crystal.centre_size), Patterns::Double(0.01, 1),
                      "element size inside a disk / its radius");
    prm.declare_entry("contact size", exact_string(crystal.contact_size), Patterns::Double(0, 1),
                      "graded rims: element size at the contact points of the crystal as built / "
                      "the smallest radius, growing to the boundary size away from them (0: "
                      "uniform rims of the boundary size)");
    prm.declare_entry("contact grading", exact_string(crystal.contact_grading),
                      Patterns::Double(0.01, 1),
                      "graded rims: the distance / the disk's radius over which the element size "
                      "grows from the contact size to the boundary size");
    prm.declare_entry("contact neighbour gap", exact_string(crystal.contact_neighbour_gap),
                      Patterns::Double(0.01, 2),
                      "graded rims: a disk's contact points face the disks and walls within this "
                      "gap / the smallest radius in the crystal as built");
    prm.declare_entry("refinements", std::to_string(crystal.refinements), Patterns::Integer(0, 3),
                      "global refinements of the crystal mesh");
    prm.declare_entry("strain step", exact_string(crystal.strain_step), Patterns::Double(1e-5, 0.1),
                      "strain between reported states (sub-stepped as needed)");
    prm.declare_entry("stabilisation", exact_string(crystal.stabilisation),
                      Patterns::Double(0, 0.5),
                      "pseudo-viscous stabilisation c = this * E'_soft / r^2 (its work is "
                      "reported as a fraction of the strain energy)");
    prm.declare_entry("penalty factor", exact_string(crystal.penalty_factor), Patterns::Double(0),
                      "contact penalty = factor E' / node spacing (augmented Lagrangian)");
    prm.declare_entry("contact smoothing", exact_string(crystal.contact_smoothing),
                      Patterns::Double(0, 0.1),
                      "the contact pressure's C1 ramp spans 0 to this x E'_slave (0: the "
                      "exact max(0, x)); the converged contacts penetrate by half the ramp "
                      "over the penalty");
    prm.declare_entry("contact active set", crystal.freeze_active_set ? "frozen" : "per evaluation",
                      Patterns::Selection("per evaluation|frozen"),
                      "which contact nodes press: decided at every evaluation, or frozen for "
                      "each Newton solve and corrected between solves");
    prm.declare_entry("penetration tolerance", exact_string(crystal.penetration_tolerance),
                      Patterns::Double(0, 1),
                      "Uzawa updates until no node penetrates more than this x node spacing");
    prm.declare_entry("max newton iterations", std::to_string(crystal.max_newton),
                      Patterns::Integer(1, 1000),
                      "Newton iterations of one solve before its sub-step is cut");
    prm.declare_entry("stall iterations", std::to_string(crystal.stall_iterations),
                      Patterns::Integer(0, 1000),
                      "a sub-step's Newton solve gives up after this many iterations without a "
                      "lower residual, as if it had run out of iterations (0: never)");
    prm.declare_entry("relaxation stall iterations", std::to_string(crystal.relaxation_stall),
                      Patterns::Integer(0, 1000),
                      "a solve relaxing a reported state gives up after this many Newton "
                      "iterations without a lower residual (0: it runs to max newton iterations)");
    prm.declare_entry("max relaxation solves", std::to_string(crystal.max_relaxations),
                      Patterns::Integer(0, 100),
                      "solves about each reported state, with the stabilisation x the relaxation "
                      "stabilisation (then its square), until the wall forces balance (0: the "
                      "state as the sub-steps left it)");
    prm.declare_entry("relaxation stabilisation", exact_string(crystal.relaxation_stabilisation),
                      Patterns::Double(1e-4, 1),
                      "the first relaxation solve's stabilisation / the stepping one (the later "
                      "solves: its square); a nearly free mode keeps c / (c + k) of its pull per "
                      "solve");
    prm.declare_entry("max stabilisation raises", std::to_string(crystal.max_snap_levels),
                      Patterns::Integer(0, 10),
                      "a sub-step that fails is retried with the stabilisation x " +
                          exact_string(crystal.snap_stabilisation_factor) +
                          " more each time, up to this many times, before it is halved (0: never; "
                          "a snap passes this way)");
    prm.declare_entry("max step cuts", std::to_string(crystal.max_step_cuts),
                      Patterns::Integer(0, 20),
                      "halvings of a load step before the run fails (last good state saved)");
    prm.declare_entry("rigid disk limit", exact_string(crystal.rigid_disk_limit),
                      Patterns::Double(0, 0.99),
                      "the much stiffer species' disks are rigid (three dofs each, not meshed) "
                      "when 3 E_soft / E_hard is below this, the table stage's rule (0: every "
                      "disk meshed)");
  }

  void Subsection<FeCrystalSettings>::parse(ParameterHandler &prm, FeCrystalSettings &crystal,
                                            [[maybe_unused]] const ParseContext &where)
  {
    crystal.degree                   = prm.get_integer("degree");
    crystal.boundary_size            = prm.get_double("boundary size");
    crystal.centre_size              = prm.get_double("centre size");
    crystal.contact_size             = prm.get_double("contact size");
    crystal.contact_grading          = prm.get_double("contact grading");
    crystal.contact_neighbour_gap    = prm.get_double("contact neighbour gap");
    crystal.refinements              = prm.get_integer("refinements");
    crystal.strain_step              = prm.get_double("strain step");
    crystal.stabilisation            = prm.get_double("stabilisation");
    crystal.penalty_factor           = prm.get_double("penalty factor");
    crystal.penetration_tolerance    = prm.get_double("penetration tolerance");
    crystal.contact_smoothing        = prm.get_double("contact smoothing");
    crystal.freeze_active_set        = prm.get("contact active set") == "frozen";
    crystal.max_step_cuts            = prm.get_integer("max step cuts");
    crystal.max_newton               = prm.get_integer("max newton iterations");
    crystal.max_snap_levels          = prm.get_integer("max stabilisation raises");
    crystal.relaxation_stall         = prm.get_integer("relaxation stall iterations");
    crystal.stall_iterations         = prm.get_integer("stall iterations");
    crystal.max_relaxations          = prm.get_integer("max relaxation solves");
    crystal.relaxation_stabilisation = prm.get_double("relaxation stabilisation");
    crystal.rigid_disk_limit         = prm.get_double("rigid disk limit");
  }

  void Subsection<OutputSettings>::declare(ParameterHandler &prm)
  {
    prm.declare_entry("folder", "", Patterns::Anything(),
                      "output folder; empty: out/<scene name> (git ignores out/)");
    prm.declare_entry("stages", "dem, em",
                      Patterns::MultipleSelection(SOFTCRYSTAL_SELECTABLE_STAGES),
                      "what `softcrystal run` computes after the table: the DEM "
                      "compression, the energy minimisation, the FE crystal (then the "
                      "report compares them)");
  }

  void Subsection<OutputSettings>::parse(ParameterHandler &prm, OutputSettings &s,
                                         [[maybe_unused]] const ParseContext &where)
  {
    const std::string folder_name = trim(prm.get("folder"));
    s.folder = folder_name.empty() ? std::filesystem::path("out") / where.scene_name
                                   : std::filesystem::path(folder_name);
    s.stages.clear();
    for (const std::string &stage : dealii::Utilities::split_string_list(prm.get("stages")))
      s.stages.insert(stage);
  }

  void Subsection<BandsStageSettings>::declare(ParameterHandler &prm)
  {
    const BandsStageSettings b;
    prm.declare_entry("tangential ratio", exact_string(b.bands.springs.tangential_ratio),
                      Patterns::Double(0, 10),
                      "k_t / k_n of every contact spring (thesis: 0.1481)");
    prm.declare_entry("prestress", b.bands.springs.prestress ? "true" : "false", Patterns::Bool(),
                      "add the geometric stiffness of the static contact forces (thesis: off)");
    prm.declare_entry("multi-contact", b.bands.springs.multi_contact ? "true" : "false",
                      Patterns::Bool(),
                      "the Hessian of the multi-contact model (contacts on one disk coupled; "
                      "needs Contact/model = multi-contact) instead of independent springs");
    prm.declare_entry("zone grid", std::to_string(b.bands.grid), Patterns::Integer(2, 400),
                      "k points per reciprocal direction over the whole zone (complete gaps)");
    prm.declare_entry("path points", std::to_string(b.bands.points_per_segment),
                      Patterns::Integer(2, 2000),
                      "dispersion samples on the longest segment of the irreducible path");
    prm.declare_entry("touching", exact_string(b.bands.touching), Patterns::Double(0, 0.5),
                      "gaps narrower than this fraction of their centre are band touchings");
    prm.declare_entry("strains", "", Patterns::Anything(),
                      "nominal strains of the listed states (ascending, within Loading/max "
                      "strain): dispersion figures; 0 is the initial state; empty: 0, 0.05, "
                      "0.1, ... up to Loading/max strain");
    prm.declare_entry("unloaded", b.unloaded ? "true" : "false", Patterns::Bool(),
                      "the unloaded state is listed too (when Loading/unload)");
    prm.declare_entry("gap map", b.gap_map ? "true" : "false", Patterns::Bool(),
                      "complete gaps at every minimiser increment (gap_map.png)");
    prm.declare_entry("cells", "centre, periodic", Patterns::MultipleSelection("centre|periodic"),
                      "centre: the primitive cell at the centre of the walled crystal; periodic: "
                      "a crystal periodic in x and y compressed alike");
    prm.declare_entry("periodic size", std::to_string(b.periodic_size), Patterns::Integer(3, 40),
                      "the periodic crystal: n x n large disks (and n x n small)");
    prm.declare_entry("periodic imperfection", exact_string(b.periodic_imperfection),
                      Patterns::Double(0, 0.1),
                      "the periodic crystal's seeded position jitter / R (breaks its symmetry)");
    prm.declare_entry("contact tolerance", exact_string(b.contact_tolerance),
                      Patterns::Double(0, 0.5),
                      "a pair with overlap >= -tolerance * smallest radius is a contact spring");
    prm.declare_entry("symmetry tolerance", exact_string(b.symmetry_tolerance),
                      Patterns::Double(1e-6, 0.49),
                      "a translation is a lattice vector when it maps the cell's particles "
                      "within this fraction of the lattice constant");
    prm.declare_entry("rotational inertia scale", exact_string(b.inertia_scale),
                      Patterns::Double(1e-6, 1e6), "J = scale * m R^2 / 2 (physical: 1)");
    prm.declare_entry("mass thickness", exact_string(b.mass_thickness), Patterns::Double(0, 1e4),
                      "cylinder length of the masses [mm]; 0: Crystal/thickness");
  }

  void Subsection<BandsStageSettings>::parse(ParameterHandler &prm, BandsStageSettings &b,
                                             const ParseContext &where)
  {
    b.bands.springs.tangential_ratio = prm.get_double("tangential ratio");
    b.bands.springs.prestress        = prm.get_bool("prestress");
    b.bands.springs.multi_contact    = prm.get_bool("multi-contact");
    b.bands.grid                     = prm.get_integer("zone grid");
    b.bands.points_per_segment       = prm.get_integer("path points");
    b.bands.touching                 = prm.get_double("touching");
    b.strains.clear();
    for (const std::string &text : dealii::Utilities::split_string_list(prm.get("strains")))
      {
        const double strain = parse_double(text, where.file, "Bands/strains");
        if (!(strain >= 0 && strain < 1))
          throw InputError(where.file, "Bands/strains = " + text, "nominal strains in [0, 1)");
        if (!b.strains.empty() && !(strain > b.strains.back()))
          throw InputError(where.file, "Bands/strains = " + prm.get("strains"),
                           "ascending strains, each once");
        b.strains.push_back(strain);
      }
    b.unloaded              = prm.get_bool("unloaded");
    b.gap_map               = prm.get_bool("gap map");
    const std::string cells = prm.get("cells");
    b.centre_cell           = cells.find("centre") != std::string::npos;
    b.periodic_cell         = cells.find("periodic") != std::string::npos;
    if (!b.centre_cell && !b.periodic_cell)
      throw InputError(where.file, "Bands/cells is empty", "centre, periodic or both");
    b.periodic_size         = prm.get_integer("periodic size");
    b.periodic_imperfection = prm.get_double("periodic imperfection");
    b.contact_tolerance     = prm.get_double("contact tolerance");
    b.symmetry_tolerance    = prm.get_double("symmetry tolerance");
    b.inertia_scale         = prm.get_double("rotational inertia scale");
    b.mass_thickness        = prm.get_double("mass thickness");
  }
} // namespace softcrystal::parameters
