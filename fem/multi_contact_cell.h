// The FE multi-contact cell (issue #21): one deformable disk (radius R,
// compressible neo-Hookean, finite strain) pressed by N rigid indenters at
// given angles around it, to calibrate and verify the multi-contact model
// (dem/multi_contact.h), in which a disk's contacts are not independent.
//
// The disk's centre is pinned and its rotation held (a mesh vertex at
// (R/2, 0) keeps u_y = 0).  Indenter k, a rigid disk of radius r or a
// rigid wall, lies along the direction e_k = (cos theta_k, sin theta_k)
// from the centre and starts touching the rim; a moving indenter advances
// radially to the overlap delta (the reported load), a held one stays at
// overlap 0 (it is pressed only where the disk bulges).  The overlap is
// the geometric one of the DEM: R + r - |c_k| for a disk centred at c_k.
// Frictionless node-to-rigid contact by the augmented-Lagrangian penalty
// (contact_set.h, every rim node against every indenter), Newton with an
// energy line search and Uzawa updates (load_state_solve.h), adaptive
// sub-stepping (load_stepper.h), on the discretisation of fe_bodies.h: the
// same parts as the contact cell and the FE crystal.
//
// Reported per overlap: the radial force of each indenter on the disk
// (inwards, whole cylinder of thickness t) and the pin's reaction, the
// magnitude of the sum of the contact forces: zero for a self-equilibrated
// set (symmetric arrangements), else the load the pin carries.  Two
// opposite moving indenters are the pair contact cell against a rigid disk
// (or the wall), the FE pair law.  Units: mm, MPa, N, mJ; angles in rad.
#pragma once

#include "common/material.h"
#include "common/plane.h"
#include "fem/rigid_obstacle.h"
#include "meshes/disk_mesh.h"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace softcrystal
{
  struct Indenter
  {
    double        angle = 0;     ///< theta_k [rad]
    bool          held  = false; ///< stays at overlap 0
    RigidObstacle shape;         ///< a rigid disk of this radius, or the wall (infinite)
  };

  struct MultiContactCellSettings
  {
    Material              body;
    double                radius = 5; ///< R [mm]
    std::vector<Indenter> indenters;
    Plane                 plane     = Plane::stress;
    double                thickness = 9;   ///< t [mm]
    double                delta_max = 0.5; ///< largest overlap of the moving indenters [mm]
    unsigned              points    = 20;  ///< reported overlaps, evenly spaced to delta_max

    unsigned             degree = 2; ///< displacement Q(degree)
    FullDiskMeshSettings mesh;       ///< sizes / R (radius, angles and pins set here)
    unsigned             refinements = 0;

    double   penalty_factor        = 20;   ///< epsilon = factor E' / (node spacing at the contacts)
    double   force_tolerance       = 1e-6; ///< Uzawa stops when no force changes more (relative)
    double   penetration_tolerance = 1e-3; ///< ... and penetration <= tol x node spacing
    unsigned max_uzawa             = 25;
    double   newton_tolerance      = 1e-10; ///< |residual| <= tol E' R (per unit thickness)
    unsigned max_newton            = 25;
    unsigned max_step_cuts         = 12;

    std::filesystem::path output_folder; ///< VTU/PVD go here when set
    bool                  write_vtu = true;
  };

  /// One converged overlap.
  struct MultiContactPoint
  {
    double              overlap_mm = 0; ///< of the moving indenters
    std::vector<double> force_N;        ///< per indenter, radial, pressing inwards
    double              pin_force_N        = 0;
    double              elastic_energy_mJ  = 0;
    double              max_penetration_mm = 0;
    unsigned            newton_iterations  = 0; ///< all Newton iterations to reach it
    unsigned            uzawa_iterations   = 0;
    unsigned            substeps           = 0;
  };

  struct MultiContactCurve
  {
    std::vector<MultiContactPoint> points;
    std::string                    failure; ///< empty when the run reached delta_max
    unsigned                       dofs = 0, cells = 0;
    double                         wall_seconds = 0;
    std::string                    timing; ///< TimerOutput summary
  };

  using MultiContactObserver = std::function<void(const MultiContactPoint &, double fraction)>;

  /// Runs the cell; numerical failure after the allowed step cuts is
  /// returned in `failure` with the points so far (never NaN).  Collective
  /// over MPI_COMM_WORLD.  Throws InputError for bad settings: indenters at
  /// one angle, or close enough to touch each other by delta_max.
  MultiContactCurve run_multi_contact_cell(const MultiContactCellSettings &settings,
                                           const MultiContactObserver     &observer = {});

  /// The angle in degrees as it names a column: force_<angle>_N.
  std::string indenter_label(const Indenter &indenter);

  /// overlap_mm, force_<angle>_N per indenter, pin_force_N, ...
  std::string multi_contact_csv(const MultiContactCellSettings       &settings,
                                const std::vector<MultiContactPoint> &points);
} // namespace softcrystal
