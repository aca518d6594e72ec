// Particle state of the DEM and the minimiser, as structure-of-arrays for
// the force loop: 2D disks with translation and rotation.
//
//   m = density * pi R^2 * t   [t],   I = m R^2 / 2   [t mm^2]
//
// Positions mm, velocities mm/s, forces N (= t mm/s^2), torques N mm.
#pragma once

#include "geometry/domain.h"
#include "geometry/crystal.h"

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
    static Particles from_crystal(const Crystal &crystal, const std::array<double, 2> &density);

    /// Replaces the masses (the minimiser's fictitious masses), keeping
    /// inv_mass and root_inv_mass consistent.
    void set_masses(const std::vector<double> &masses);

    /// The smallest radius [mm] (inf for no particles).
    double smallest_radius() const;
    /// The largest radius [mm] (0 for no particles).
    double largest_radius() const;
  };

} // namespace softcrystal
