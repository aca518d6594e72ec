// The FE multi-contact cell (issue #21): one deformable disk (radius R,
// compressible neo-Hookean, finite strain) pressed by N indenters at given
// angles around it, to calibrate and verify the multi-contact model
// (dem/multi_contact.h), in which a disk's contacts are not independent.
//
// The disk's centre is pinned and its rotation held (a mesh vertex at
// (R/2, 0) keeps u_y = 0).  Indenter k, a rigid disk of radius r, a rigid
// wall or a deformable disk of radius r, lies along the direction e_k =
// (cos theta_k, sin theta_k) from the centre and starts touching the rim;
// a moving indenter advances radially to the overlap delta (the reported
// load), a held one stays at overlap 0 (it is pressed only where the disk
// bulges).  The overlap is the geometric one of the DEM: R + r - |c_k|
// for a disk centred at c_k.  A deformable indenter is the half disk that
// faces the cell's disk, its diameter through c_k (the cut) moved rigidly
// along e_k and free across it (one cut node held across): the pair
// contact cell's disk, pressed at its far side by a mirror contact, so
// that two opposite deformable indenters are the pair cell of the two
// materials and the FE pair law holds each indenter's own deformation.
// Frictionless contact by the augmented-Lagrangian penalty (contact_set.h:
// every rim node against a rigid indenter; a deformable one's arc nodes,
// finer than the rim, against the disk's rim within 80 degrees of
// theta_k as the C1 spline, node to segment, the penalty from the softer
// body), Levenberg-Marquardt-shifted Newton with an energy line search
// and Uzawa updates (load_state_solve.h), adaptive sub-stepping
// (load_stepper.h), on the discretisation of fe_bodies.h: the same parts
// as the contact cell and the FE crystal.  A deformable indenter the
// table stage takes rigid (3 E_disk / E_indenter below the limit) is run
// as a rigid disk; a stiffer one not that stiff is refused (its nodes, the
// slaves, do not settle on the soft rim).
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
#include <optional>
#include <string>
#include <vector>

namespace softcrystal
{
  struct Indenter
  {
    double        angle = 0;     ///< theta_k [rad]
    bool          held  = false; ///< stays at overlap 0
    RigidObstacle shape;         ///< a rigid disk of this radius, or the wall (infinite)
    /// Set: a deformable disk of this material and radius shape.radius.
    std::optional<Material> material;

    bool deformable() const { return material.has_value(); }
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
    /// A deformable indenter's half disk: its arc nodes are the slaves, so
    /// its arc is finer than the disk's rim (coarser slave nodes let the
    /// rim bulge between them as the contact widens, and Newton stalls):
    /// at the contact point and all along the arc the disk's sizes divided
    /// by this (not 1: identical meshes would put the slave nodes on the
    /// master's), inside the disk's centre size, all in mm.
    double indenter_mesh_refinement = 1.5;
    /// A deformable indenter much stiffer than the disk is a rigid disk
    /// (the table stage's rule: 3 E_disk / E_indenter below this, the
    /// error of taking it rigid); one stiffer but not that stiff is not
    /// modelled (its nodes, the slaves, do not settle on the soft rim).
    double   rigid_indenter_limit = 0.005;
    unsigned refinements          = 0;

    double   penalty_factor        = 20;   ///< epsilon = factor E' / (node spacing at the contacts)
    double   force_tolerance       = 1e-6; ///< Uzawa stops when no force changes more (relative)
    double   penetration_tolerance = 1e-3; ///< ... and penetration <= tol x node spacing
    unsigned max_uzawa             = 25;
    double   newton_tolerance      = 1e-10; ///< |residual| <= tol E' R (per unit thickness)
    unsigned max_newton            = 25;
    /// Levenberg-Marquardt (levenberg_marquardt.h): two soft bodies in
    /// contact make the tangent indefinite where the contact's geometric
    /// stiffness outweighs the elastic one; 0 is plain Newton.
    double   newton_shift        = 1e-3;
    unsigned max_shift_increases = 6;
    unsigned max_step_cuts       = 12;

    std::filesystem::path output_folder; ///< VTU/PVD go here when set
    bool                  write_vtu = true;
  };

  /// One converged overlap.
  struct MultiContactPoint
  {
    double              overlap_mm = 0; ///< of the moving indenters
    std::vector<double> force_N;        ///< per indenter, radial, pressing inwards
    double              pin_force_N        = 0;
    double              elastic_energy_mJ  = 0; ///< all bodies
    double              max_penetration_mm = 0;
    unsigned            newton_iterations  = 0; ///< all Newton iterations to reach it
    unsigned            uzawa_iterations   = 0;
    unsigned            substeps           = 0;
  };

  struct MultiContactCurve
  {
    std::vector<MultiContactPoint> points;
    std::string                    failure;     ///< empty when the run reached delta_max
    std::vector<unsigned>          taken_rigid; ///< deformable indenters run as rigid disks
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
