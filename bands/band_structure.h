// The band structure of one cell: its dispersion along the irreducible path
// and its complete gaps over the whole zone (brillouin_zone.h), in Hz and in
// the nondimensional frequency of the thesis
//
//   w~ = w A / (2 pi c) = f A / c,   A = (|t1| + |t2|) / 2,
//
// c the longitudinal wave speed of the large disks' material,
// c = sqrt((K + 4 mu / 3) / rho), mu = 2 c1 (the bulk P-wave speed; 76.9 m/s
// for the brief's rubber, the thesis's 77.1 m/s).
#pragma once

#include "bands/brillouin_zone.h"
#include "bands/unit_cell.h"
#include "common/material.h"

#include <vector>

namespace softcrystal
{
  struct BandSettings
  {
    SpringSettings springs;
    int            grid               = 24;   ///< zone grid points per reciprocal direction
    int            points_per_segment = 40;   ///< path samples on its longest segment
    double         touching           = 1e-3; ///< narrower gaps (relative) are touchings
  };

  struct BandStructure
  {
    std::vector<PathSample>      path;
    std::vector<Eigen::VectorXd> path_hz;    ///< per path sample, ascending
    std::vector<BandGap>         gaps;       ///< complete gaps [Hz], touchings marked
    double                       length = 0; ///< A [mm]
  };

  /// The dispersion and the complete gaps of `cell` (contacts found).
  BandStructure band_structure(const UnitCell &cell, const BandSettings &settings);

  /// c = sqrt((K + 4 mu / 3) / rho) [mm/s].
  double longitudinal_wave_speed(const Material &material);

  /// w~ of a frequency [Hz] for a cell of length A [mm] and speed c [mm/s].
  inline double nondimensional_frequency(double hz, double length, double speed)
  {
    return hz * length / speed;
  }
} // namespace softcrystal
