// Plain settings structs of the crystal, the loading and the contacts.
//
// They carry no parser: pipeline/ fills them from .prm scene files (deal.II
// ParameterHandler), so that fit/ and dem/ build and test without deal.II.
// Units: mm, s, N, MPa, t/mm^3.
#pragma once

#include "common/load_path.h"
#include "dem/disk_compliance.h"
#include "geometry/crystal.h"
#include "fit/contact_table.h"

#include <filesystem>
#include <string>

namespace softcrystal
{
  /// The top wall moves down at wall_speed to max_strain, then (if unload)
  /// back up to zero strain.  Nominal strain = top-wall displacement / H.
  struct LoadingSettings
  {
    double wall_speed = 1.0;  ///< mm/s
    double max_strain = 0.25; ///< nominal
    bool   unload     = true;

    LoadPath path() const { return {max_strain, unload}; }
  };

  /// How the DEM and the minimiser turn overlaps into forces.
  enum class ContactModel
  {
    pair,         ///< each contact its pair law at its own overlap
    multi_contact ///< the pair laws coupled through each disk's compliance (multi_contact.h)
  };

  struct ContactSettings
  {
    std::filesystem::path table            = "published-table.csv";
    double                friction         = 0.01;   ///< Coulomb mu
    double                tangential_ratio = 0.1481; ///< kt / kn
    Plane                 plane            = Plane::stress;
    /// A nearest-ratio approximated row is refused when its own error
    /// estimate is larger (the table stage computes the row instead).
    double       max_approximation_error = 0.03;
    ContactModel model                   = ContactModel::pair;
    double       kappa               = 1; ///< multi-contact coupling scale (1: linear elasticity)
    double       coupling_saturation = 0; ///< multi-contact: beta of F0 = beta E' t R (0: none)
    /// Multi-contact: beta from the table stage's FE calibration instead.
    bool coupling_saturation_from_fe = false;
    /// Multi-contact: the kernel seen from the pair cell's opposite support or the centre.
    KernelFrame kernel_frame = KernelFrame::opposite_support;
    /// Multi-contact: the largest gap a contact may close across under its
    /// disks' other loads (the bulge), as a fraction of the smallest radius.
    double reach = 0.25;
  };
} // namespace softcrystal

namespace softcrystal
{
  /// Numerical settings of the DEM run (scene subsection `DEM`).
  struct DemSettings
  {
    double time_step          = 0;    ///< s; 0: adaptive from the contacts
    double safety             = 0.4;  ///< adaptive dt = safety * critical dt
    double max_time_step      = 1e-4; ///< s, cap of the adaptive step
    double damping_ratio      = 0.1;  ///< normal damping / critical
    double background_damping = 5;    ///< c [1/s]: force -m c v
    double skin               = 0.1;  ///< neighbour skin / smallest radius
    double overlap_limit =
        0.75; ///< blow-up: overlap / smaller radius (soft pairs reach 0.5 in chi061)
    double energy_tolerance = 0.02;  ///< blow-up: energy created / energy scale
    double output_interval  = 0.001; ///< strain between rows of stress_strain.csv
    /// The driven wall moves at most this fraction of the smallest radius in
    /// one step: a fast wall must not cross a disk between two force passes.
    double max_wall_travel = 1e-3;
    /// A run whose estimated step count (path / (speed * first step)) is
    /// larger is refused before it starts, with the estimate.
    double max_steps = 2e8;
  };
} // namespace softcrystal

namespace softcrystal
{
  enum class MinimiserMethod
  {
    fire,
    lbfgs
  };

  /// Quasi-static compression by energy minimisation (scene subsection
  /// `Minimiser`).  FIRE times are fractions of the critical step of the
  /// masses in use (real, or preconditioning masses ~ contact stiffness).
  struct MinimiserSettings
  {
    MinimiserMethod method               = MinimiserMethod::fire;
    double          increment            = 0.001;  ///< strain per wall step
    double          tolerance            = 1e-4;   ///< max |F| / mean contact force
    long            max_iterations       = 200000; ///< per increment
    bool            continue_unconverged = false;
    bool            preconditioned       = true; ///< masses ~ contact stiffness
    // FIRE 2.0 (Guenole et al. 2020)
    double dt_start    = 0.1;   ///< x critical step
    double dt_max      = 1.0;   ///< x critical step
    double dt_min      = 0.002; ///< x critical step
    int    n_delay     = 20;
    double f_inc       = 1.1;
    double f_dec       = 0.5;
    double alpha_start = 0.25;
    double f_alpha     = 0.99;
    int    max_uphill  = 2000; ///< consecutive P <= 0 steps before giving up
  };
} // namespace softcrystal
