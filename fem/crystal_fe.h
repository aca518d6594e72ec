// The FE crystal: every disk of a scene's crystal (geometry/crystal.h, the same
// builder as the DEM) as its own finite-strain neo-Hookean body, inside the
// rigid box; the top wall is displacement-controlled to the maximum strain
// (and back), the other walls are fixed.  Frictionless contact, or
// regularised Coulomb friction (mu, regularised_coulomb.h) at every
// contact with the pressure frozen per outer iteration.
//
// Per load step (top wall moved by -Delta), at fixed multipliers lambda,
// Newton minimises
//
//   Pi(u) = sum_bodies integral W(F) dA                       (elastic)
//         + sum_contacts sum_k w_k psi(g_k(u); lambda_k)       (augmented penalty, C1-smoothed)
//         + sum_contacts sum_k w_k mu p_k (sqrt(s_k^2 + eps^2) - eps)     (friction, s_k the step's slip)
//         + c/2 integral |u - u_p|^2 dA + k/2 sum_b (theta_b - theta_b,n)^2   (pseudo-viscous)
//
// per unit thickness, u_p the predicted motion (the last increment
// extrapolated; at the first step the disks translated with the affine
// compression of their centres), theta_b,n a disk's rotation at the step's
// start.  Contacts: a broad phase by body bounding
// boxes (plus a margin) lists the body pairs and body-wall pairs that can
// touch; the narrow phase: slave boundary nodes (the softer body; one
// material: the smaller disk; identical disks: the lower index) against a
// C1 spline through the master body's current boundary nodes
// (node_to_segment.h: the FE faces' kinks, dented by the slave nodes, made
// Newton cycle), consistent tangent by AD, or against the wall plane.
// Newton's step comes from the tangent shifted by mu diag(K)
// (Levenberg-Marquardt, mu > 0 only after cut steps): past the
// instability the tangent is indefinite.  Optionally a solve that
// reaches no new lowest residual in `stall_iterations` is given up like
// one out of iterations (newton.h): along the lattice's mechanism the
// shifted step only creeps.  Uzawa updates
// lambda until no node penetrates more than a fraction of the node spacing.
//
// The pseudo-viscous terms let Newton pass the pattern transformation (a
// buckling-like instability) and hold bodies that few closed contacts
// leave free (a floating small disk, the rigid rotation of a frictionless
// disk, measured by four rim nodes): c = stabilisation E'_soft / r^2 (r the
// smallest radius), k = rotation_stabilisation E' R^2.  Pulling towards the
// predicted rather than the last motion keeps their force small on smooth
// paths; each reported state is relaxed by more solves about itself, at a
// tenth of c, until the top and bottom wall forces balance (0.2 %).
// Their work sum 2 x (their energy at convergence) is reported as a
// fraction of the strain energy.  Seeded imperfection: the lattice
// builder's position jitter, each disk's mesh rotated by k x golden angle,
// and every other lattice site's mesh 13 % coarser (identical neighbours
// then never have matching nodes).  Graded rims (contact_size > 0): each
// disk its own mesh, with a node and elements of contact_size at every
// point where it meets a disk or wall within contact_neighbour_gap in
// the crystal as built (the small contact arcs of the first states need
// them; the arcs grow as the crystal is compressed), boundary_size
// elsewhere.  Newton stops at |residual| <= 1e-7
// E'_soft r sqrt(N) or 1e-4 of the top-wall force (per unit thickness).
//
// Much stiffer disks (3 E_soft / E_hard below `rigid_disk_limit`, the
// contact table stage's rule: the PTFE disks against rubber, 0.1 %) are
// rigid: not meshed, three dofs each (centre x, y and rotation, numbered
// after the mesh's), met by the softer bodies' nodes on the exact circle
// (contact_set.h); their stabilisation is the rigid motion's integral of
// the pseudo-viscous term, c/2 (A |dc|^2 + (A r^2 / 2) dtheta^2), plus
// the same rotation gauge k/2 (theta - theta_n)^2.  They have no strain
// energy, no cells in the VTU output; their centroids are their centres.
// Two rigid disks meet at one point (penalty as the softest body's, per
// the disk's radius of contact line; Uzawa as every contact); a rigid
// disk that nears a wall is not modelled: the broad phase reports it.
//
// Forces for the whole cylinder of thickness t [N]; nominal stress =
// top-wall force / (box width t), strain = top-wall displacement / H.
// Units: mm, MPa, N, mJ.
#pragma once

#include "common/material.h"
#include "geometry/crystal.h"
#include "common/plane.h"

#include <mpi.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace softcrystal
{
  struct FeCrystalSettings
  {
    Crystal                 crystal;   ///< disks, box, thickness, species materials
    std::array<Material, 2> materials; ///< per Species
    Plane                   plane = Plane::stress;

    double max_strain    = 0.25;
    bool   unload        = true;
    double strain_step   = 0.005; ///< strain between reported states
    double snapshot_step = 0.05;  ///< strain between labelled snapshots (eps05, eps10, ...)

    unsigned degree        = 2;         ///< displacement Q(degree)
    double   boundary_size = 0.2;       ///< element size on the rims / smallest radius
    double   centre_size   = 0.45;      ///< element size inside a disk / its radius
    double   contact_size  = 0;         ///< graded rims: element size at the contact points of the
                                        ///< crystal as built / smallest radius (0: uniform rims)
    double contact_grading       = 0.3; ///< ... growing to boundary size over this x the radius
    double contact_neighbour_gap = 0.5; ///< contact points: towards the disks and walls within
                                        ///< this gap / smallest radius
    unsigned refinements = 0;
    double   neighbour_mesh_coarsening =
        1.13; ///< every other lattice site's mesh is this much coarser

    double rigid_disk_limit = 0.005; ///< a species is a rigid disk (not meshed) when 3 E_other /
                                     ///< E_this is below this (0: every disk meshed)

    double stabilisation          = 1e-2; ///< c = this x E'_soft / r^2
    double rotation_stabilisation = 1;    ///< k = this x E' R^2 on each disk's rotation increment
    double penalty_factor         = 20;   ///< epsilon = factor E'_slave / node spacing
    double friction               = 0;    ///< Coulomb mu, bodies and walls (regularised_coulomb.h)
    double friction_slip_scale    = 1e-3; ///< eps = this x the slave's node spacing
    double friction_pressure_tolerance =
        5e-2;                        ///< outer iterations until friction's frozen pressure
                                     ///< is within this x the largest of the current
    double contact_smoothing = 1e-3; ///< pressure ramp x0 = this x E'_slave (augmented_penalty.h)
    double penetration_tolerance = 0.01;  ///< Uzawa updates until penetration <= tol x node spacing
    bool   freeze_active_set     = false; ///< contact_set.h: pressed nodes fixed per Newton solve
    unsigned max_uzawa           = 10;
    double   newton_tolerance    = 1e-7; ///< |residual| <= tol E'_soft r sqrt(disks), or
    double equilibrium_tolerance = 1e-4; ///< ... <= this x the top-wall force (per unit thickness)
    unsigned max_newton          = 30;
    unsigned stall_iterations    = 0;       ///< a sub-step's solve gives up after this many Newton
                                            ///< iterations without a lower residual (0: never)
    unsigned relaxation_stall          = 0; ///< the same for a solve relaxing a reported state
    unsigned max_relaxations           = 4; ///< solves about the reported state (stabilisation x
    double   relaxation_stabilisation  = 0.1;  ///< this, then this^2), until ...
    double   balance_tolerance         = 2e-3; ///< ... |bottom - top wall force| <= this x top
    unsigned max_step_cuts             = 8;
    double   snap_stabilisation_factor = 4; ///< a failed sub-step is retried with the stabilisation
    unsigned max_snap_levels           = 3; ///< x this, x this^2 ... (at most this many times),
    unsigned max_snap_solves = 12; ///< then lowered again a level per solve (at most this many)
    double   energy_balance_tolerance = 0.25; ///< a sub-step whose strain energy grows by more than
                                              ///< (1 + this) x the top wall's work is refused
    double broad_phase_margin = 0.3;          ///< / smallest radius
    double newton_shift =
        1e-3; ///< first Levenberg-Marquardt mu (tangent + mu diag) after a cut step
    unsigned max_shift_increases = 6; ///< x 10 each while a step is no descent direction

    std::filesystem::path output_folder; ///< meshes, VTU/PVD (empty: none)
    bool                  write_vtu = true;
  };

  /// One reported state.
  struct FeCrystalState
  {
    double   strain          = 0;
    bool     loading         = true;
    double   top_force_N     = 0; ///< contact force of the top wall, along its normal
    double   bottom_force_N  = 0;
    double   side_force_N    = 0; ///< left + right walls
    double   side_friction_N = 0; ///< their friction on the crystal, upwards (top = bottom + this)
    double   stress_kPa      = 0; ///< top_force / (W t)
    double   elastic_energy_mJ  = 0;
    double   dissipated_mJ      = 0; ///< pseudo-viscous work since the start
    double   friction_mJ        = 0; ///< frictional work since the start
    double   max_penetration_mm = 0;
    double   wall_work_mJ       = 0; ///< integral of the top-wall force (trapezoid)
    unsigned newton_iterations  = 0; ///< since the previous state
    unsigned uzawa_iterations   = 0;
    unsigned substeps           = 0;
    unsigned snap_substeps      = 0; ///< of them, passed with the stabilisation raised (pass_snap)
    unsigned contacts           = 0; ///< active contact pairs (bodies and walls)
    unsigned dofs               = 0; ///< of the whole crystal
    std::string         label;       ///< snapshot label, or empty
    std::vector<double> centroid_x, centroid_y; ///< deformed centroids per disk [mm]

    double stabilisation_energy_fraction() const
    {
      return elastic_energy_mJ > 0 ? dissipated_mJ / elastic_energy_mJ : 0;
    }
  };

  struct FeCrystalResult
  {
    std::vector<FeCrystalState> states;  ///< initial state first
    std::string                 failure; ///< empty when the run reached its end
    unsigned                    dofs = 0, cells = 0;
    double                      wall_seconds = 0;
    std::string                 timing; ///< TimerOutput summary
  };

  /// Called on rank 0 after each reported state; `fraction` of the run done.
  using CrystalObserver = std::function<void(const FeCrystalState &, double fraction)>;

  /// Runs the compression.  Numerical failure after the allowed step cuts
  /// is returned in `failure` with the states so far (the last good state's
  /// VTU written).  Collective over `comm` (a study runs each scene on one
  /// rank: MPI_COMM_SELF).  Throws InputError for bad settings.
  FeCrystalResult run_fe_crystal(const FeCrystalSettings &settings,
                                 const CrystalObserver   &observer = {},
                                 MPI_Comm                 comm     = MPI_COMM_WORLD);
} // namespace softcrystal
