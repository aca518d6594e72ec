// Particle state of the DEM and the minimiser, as structure-of-arrays for
// the force loop: 2D disks with translation and rotation.
//
//   m = density * pi R^2 * t   [t],   I = m R^2 / 2   [t mm^2]
//
// Positions mm, velocities mm/s, forces N (= t mm/s^2), torques N mm.
#pragma once

#include "dem/lattice.h"

#include <array>
#include <vector>

namespace softcrystal
{
  struct Particles
  {
    std::vector<double> x, y, vx, vy, omega;
    std::vector<double> fx, fy, torque;
    std::vector<double> radius, mass, inv_mass, inv_inertia;
    std::vector<double> root_inv_mass; ///< sqrt(1/m), for the frequency bound
    std::vector<int>    species;

    std::size_t size() const { return x.size(); }

    /// Disks of the crystal; density per Species [t/mm^3].
    static Particles from_crystal(const Crystal &crystal,
                                  const std::array<double, 2> &density);

    /// Replaces the masses (the minimiser's fictitious masses), keeping
    /// inv_mass and root_inv_mass consistent.
    void set_masses(const std::vector<double> &masses);

    /// The smallest radius [mm] (inf for no particles).
    double smallest_radius() const;
  };

  /// A rigid plane wall: point p on it, unit normal n into the box, velocity.
  struct Wall
  {
    double px = 0, py = 0;
    double nx = 0, ny = 0;
    double vx = 0, vy = 0;
  };

  /// The four walls of a box [0, W] x [0, H]: left, right, bottom, top.
  /// The top wall (index 3) is the driven one.
  struct WallSet
  {
    std::array<Wall, 4> walls;
    int                 driven = 3; ///< loaded along its normal
    int                 opposite = 2;

    static WallSet box(const Box &box);
    /// Distance between the driven wall and its opposite [mm].
    double gap() const;
    /// Distance between the two other walls (the loaded width) [mm].
    double width() const;
  };
} // namespace softcrystal
