// The FE contact cell of physics brief section 4: a force-overlap curve of
// one deformable disk (radius R, compressible neo-Hookean) pressed against
// a counter-body: the rigid frictionless wall, a rigid disk, or a second
// deformable disk.
//
// Model (quarter disks, mirror symmetry about the line of centres x = 0):
// body 0 lies above the contact point (centre (0, R)), body 1 below it
// (centre (0, -R1)); body 0's cut diameter moves rigidly by u_y = -delta,
// body 1's stays; both are free to slide in x; u_x = 0 on the symmetry
// line.  Frictionless contact by node-to-segment augmented-Lagrangian
// penalty (augmented_penalty.h): slave nodes of one arc against the current
// curve of the other (the softer body, or of one material the smaller disk,
// is the slave; the consistent tangent by deal.II's AD helpers), or against
// the rigid obstacle.  Finite strain,
// displacement Q(degree) with Gauss-Lobatto nodes on Gmsh meshes and
// MappingQ(degree) everywhere; plane stress solves lambda3 per quadrature
// point (neo_hookean.h).  Newton-Raphson with an energy line search, Uzawa
// updates, adaptive sub-stepping between the reported overlaps; PETSc +
// MUMPS, MPI over a shared triangulation (every rank holds the mesh, each
// assembles its cells and contact nodes).
//
// Forces are for the whole cylinder of thickness t:
//   force          = -2 t (sum of the internal-force y components on body 0's cut line)
//   force_traction =  2 t (contact force on body 0, y component)
// Units: mm, MPa, N, mJ.
#pragma once

#include "common/material.h"
#include "common/plane.h"
#include "meshes/disk_mesh.h"
#include "fem/rigid_obstacle.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace softcrystal
{
  struct ContactCellSettings
  {
    Material                body;
    double                  radius = 5;         ///< R [mm]
    std::optional<Material> counter_body;       ///< a deformable body 1; else the obstacle
    double                  counter_radius = 5; ///< R1 [mm] of the deformable body 1
    RigidObstacle           obstacle;           ///< the wall by default
    Plane                   plane     = Plane::stress;
    double                  thickness = 9;     ///< t [mm]
    double                  delta_max = 1.5;   ///< largest overlap [mm]
    unsigned                points    = 30;    ///< reported overlaps, evenly spaced to delta_max
    bool                    unload    = false; ///< go back to zero overlap as well

    unsigned         degree = 2; ///< displacement Q(degree)
    DiskMeshSettings mesh;       ///< sizes relative to each body's R (radius, quarter set here)
    unsigned         refinements            = 0;    ///< global refinements of the Gmsh mesh
    double           master_mesh_coarsening = 1.13; ///< identical disks: master sizes x this

    double   penalty_factor  = 20;   ///< epsilon = factor E / (h / degree) at the arc
    double   force_tolerance = 1e-6; ///< Uzawa stops when the contact force changes less (relative)
    double   penetration_tolerance = 1e-3; ///< ... and penetration <= tol x arc node spacing
    unsigned max_uzawa             = 25;
    double   newton_tolerance      = 1e-10; ///< |residual| <= tol E R (per unit thickness)
    unsigned max_newton            = 25;
    unsigned max_step_cuts         = 12; ///< halvings of a step before the run fails

    std::filesystem::path output_folder; ///< VTU/PVD go here when set
    bool                  write_vtu = true;
  };

  /// One converged overlap.
  struct ContactCurvePoint
  {
    double   overlap_mm           = 0;
    double   force_N              = 0; ///< reaction on the cut line
    double   force_traction_N     = 0; ///< integrated contact pressure
    double   force_counter_N      = 0; ///< reaction on body 1's cut line (pair cell; else 0)
    double   contact_halfwidth_mm = 0; ///< current x of the outermost pressed point
    double   max_penetration_mm   = 0;
    double   peak_pressure_MPa    = 0;
    double   elastic_energy_mJ    = 0; ///< 2 t integral of W, the whole cylinder
    unsigned newton_iterations    = 0; ///< all Newton iterations to reach this overlap
    unsigned uzawa_iterations     = 0;
    unsigned substeps             = 0;
  };

  struct ContactCurve
  {
    std::vector<ContactCurvePoint> points;    ///< loading, increasing overlap
    std::vector<ContactCurvePoint> unloading; ///< decreasing overlap (settings.unload)
    std::string                    failure;   ///< empty when the run reached its last overlap
    unsigned                       dofs         = 0;
    unsigned                       cells        = 0;
    double                         penalty      = 0; ///< epsilon used [MPa/mm]
    double                         wall_seconds = 0;
    std::string                    timing; ///< TimerOutput summary
  };

  using CurveObserver = std::function<void(const ContactCurvePoint &, double fraction)>;

  /// Runs the cell; numerical failure after the allowed step cuts is
  /// returned in `failure` with the points computed so far (never NaN).
  /// Collective over MPI_COMM_WORLD.  Throws InputError for bad settings.
  ContactCurve run_contact_cell(const ContactCellSettings &settings,
                                const CurveObserver       &observer = {});

  /// fraction x R of the body that deforms: R0 against a rigid counter-body,
  /// R_min on each of two bodies of one material (2 fraction R_min in all),
  /// the softer body's R otherwise.
  double default_delta_max(const ContactCellSettings &cell, double fraction);

  /// A branch as CSV (overlap_mm,force_N first: the fit reads these).
  std::string curve_csv(const std::vector<ContactCurvePoint> &points);
} // namespace softcrystal
