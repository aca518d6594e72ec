// Lattice builder: the bidisperse square crystal of a scene, touching but
// not compressed (physics brief, section 1).
//
//   lattice constant a = max(2R, sqrt(2)(R + r))  (- sqrt(2) d0, see settings.h)
//   box W = (nx - 1) a + 2R,  H = (ny - 1) a + 2R, origin at its lower left
//   large disk (i, j) at (R + i a, R + j a),           i < nx, j < ny
//   small disk (i, j) at (R + (i + 1/2) a, R + (j + 1/2) a), i < nx-1, j < ny-1
//
// An optional imperfection jitters every position by a uniform random vector
// in [-e R, e R]^2 (fixed seed), so that a perfect lattice can leave the
// symmetric branch at the bifurcation.
#pragma once

#include "dem/settings.h"

#include <array>
#include <string>
#include <vector>

namespace softcrystal
{
  enum class Species : int
  {
    large = 0,
    small = 1
  };

  struct Disk
  {
    double  x = 0; ///< mm
    double  y = 0; ///< mm
    double  radius = 0;
    Species species = Species::large;
  };

  struct Box
  {
    double width  = 0; ///< W, mm
    double height = 0; ///< H, mm
  };

  struct Crystal
  {
    std::vector<Disk>          disks;
    Box                        box;
    double                     lattice_constant = 0;
    std::array<std::string, 2> material; ///< per Species
    std::array<double, 2>      radius{}; ///< per Species
    double                     thickness = 0;

    std::size_t count(Species s) const;
    /// The smallest radius of the disks present (skins scale with it).
    double smallest_radius() const;
  };

  /// Throws InputError for chi outside (0, 1], no particles, bad radii.
  void validate(const CrystalSettings &settings);

  Crystal build_crystal(const CrystalSettings &settings);

  /// The contact kinds that can occur in this crystal (every pair of species
  /// present, and each species with a wall), in a fixed order.
  std::vector<ContactKind> contact_kinds_needed(const Crystal &crystal);
} // namespace softcrystal
