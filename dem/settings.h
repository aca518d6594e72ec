// Plain settings structs of the crystal, the loading and the contacts.
//
// They carry no parser: pipeline/ fills them from .prm scene files (deal.II
// ParameterHandler), so that fit/ and dem/ build and test without deal.II.
// Units: mm, s, N, MPa, t/mm^3.
#pragma once

#include "fit/contact_table.h"

#include <filesystem>
#include <string>

namespace softcrystal
{
  /// Large disks on the nodes of a square lattice, small disks at the
  /// centres of its squares (two interpenetrating square lattices).
  struct CrystalSettings
  {
    int         nx_large        = 8;   ///< large disks per row
    int         ny_large        = 10;  ///< large disks per column
    double      radius_large    = 5.1; ///< R, mm
    double      radius_small    = 2.7; ///< r, mm (chi = r / R)
    std::string large_material  = "rubber";
    std::string small_material  = "ptfe";
    double      thickness       = 9.0;  ///< cylinder length, mm
    double      imperfection    = 1e-3; ///< position jitter / R (0: perfect)
    unsigned    seed            = 12345;

    double chi() const { return radius_small / radius_large; }
  };

  /// The top wall moves down at wall_speed to max_strain, then (if unload)
  /// back up to zero strain.  Nominal strain = top-wall displacement / H.
  struct LoadingSettings
  {
    double wall_speed = 1.0;  ///< mm/s
    double max_strain = 0.25; ///< nominal
    bool   unload     = true;
  };

  struct ContactSettings
  {
    std::filesystem::path table            = "published-table.csv";
    double                friction         = 0.01;   ///< Coulomb mu
    double                tangential_ratio = 0.1481; ///< kt / kn
    Plane                 plane            = Plane::stress;
  };
} // namespace softcrystal
