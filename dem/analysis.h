// Structure analyses shared by the DEM, the minimiser and the FE crystal:
//
//   pair_fraction  fraction of small disks within `gap_tolerance` r of
//                  another small disk (in contact; the tolerance lets an
//                  unloaded, touching pattern still count)
//   stress drops   loading-curve decreases larger than a fraction of the
//                  current stress (reordering events)
//   reversibility  RMS distance between two configurations / lattice constant
#pragma once

#include "geometry/domain.h"
#include <vector>

namespace softcrystal
{
  /// Centres, radii and species (0 large, 1 small) of a configuration.
  struct Configuration
  {
    std::vector<double> x, y, radius;
    std::vector<int>    species;
    PeriodicBox         periodic; ///< distances are minimum images where periodic
  };

  /// Default gap tolerance of pair_fraction, as a fraction of r.
  constexpr double pair_gap_tolerance = 0.05;

  double pair_fraction(const Configuration &c, double gap_tolerance = pair_gap_tolerance);

  /// Number of drops of more than `relative` of the stress between
  /// successive points of a loading curve (stresses in any unit).
  int count_stress_drops(const std::vector<double> &stress, double relative = 0.02);

  /// sqrt(mean |x_a - x_b|^2) / lattice_constant.
  double rms_displacement(const Configuration &a, const Configuration &b, double lattice_constant);
} // namespace softcrystal
