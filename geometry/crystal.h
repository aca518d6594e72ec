// The crystal's geometry, shared by the DEM side (dem/) and the FE side
// (fem/): the lattice builder of the bidisperse square crystal of a scene,
// touching but not compressed (physics brief, section 1).
//
//   lattice constant a = max(2R, sqrt(2)(R + r))  (- sqrt(2) d0, see CrystalSettings)
//   box W = (nx - 1) a + 2R,  H = (ny - 1) a + 2R, origin at its lower left
//   large disk (i, j) at (R + i a, R + j a),           i < nx, j < ny
//   small disk (i, j) at (R + (i + 1/2) a, R + (j + 1/2) a), i < nx-1, j < ny-1
// Along a periodic direction the box is the period, W = nx a (H = ny a), and
// the small disks fill every square, i < nx (j < ny): the crystal tiles it.
//
// An optional imperfection jitters every position by a uniform random vector
// in [-e R, e R]^2 (fixed seed), so that a perfect lattice can leave the
// symmetric branch at the bifurcation.
#pragma once

#include "fit/contact_table.h"

#include <array>
#include <string>
#include <vector>

namespace softcrystal
{
  /// Large disks on the nodes of a square lattice, small disks at the
  /// centres of its squares (two interpenetrating square lattices).
  struct CrystalSettings
  {
    int         nx_large       = 8;   ///< large disks per row
    int         ny_large       = 10;  ///< large disks per column
    double      radius_large   = 5.1; ///< R, mm
    double      radius_small   = 2.7; ///< r, mm (chi = r / R)
    std::string large_material = "rubber";
    std::string small_material = "ptfe";
    double      thickness      = 9.0;  ///< cylinder length, mm
    double      imperfection   = 1e-3; ///< position jitter / R (0: perfect)
    /// Pre-compression for benchmarks and studies: the lattice constant is
    /// shrunk by sqrt(2) * initial_overlap (the large-small overlap when
    /// sqrt(2)(R + r) > 2R), the walls still touch the outer large disks.
    double   initial_overlap = 0; ///< mm
    unsigned seed            = 12345;
    /// Periodic directions: no walls there, the lattice tiles the period
    /// (nx a by ny a) and the load (y) shrinks the period (geometry/domain.h).
    bool periodic_x = false, periodic_y = false;

    double chi() const { return radius_small / radius_large; }
  };

  enum class Species : int
  {
    large = 0,
    small = 1
  };

  struct Disk
  {
    double  x       = 0; ///< mm
    double  y       = 0; ///< mm
    double  radius  = 0;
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
    double                     thickness  = 0;
    bool                       periodic_x = false, periodic_y = false;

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
