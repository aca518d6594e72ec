// The bands stage's settings (scene subsection "Bands"): which states of
// the crystal get a band structure, and the lattice-dynamics model.
#pragma once

#include "bands/band_structure.h"

#include <vector>

namespace softcrystal
{
  struct BandsStageSettings
  {
    BandSettings bands;
    /// Nominal strains of the listed states (0: "initial", 0.05: "eps05");
    /// the scene fills in every 0.05 up to its maximum strain when unset.
    std::vector<double> strains;
    bool                unloaded      = true; ///< the unloaded state too (when the scene unloads)
    bool                gap_map       = true; ///< complete gaps at every minimiser increment
    bool                centre_cell   = true; ///< the centre cell of the finite crystal in its box
    bool                periodic_cell = true; ///< a periodic crystal compressed alike
    int                 periodic_size = 4;    ///< its n x n supercell of the square lattice
    double periodic_imperfection      = 1e-3; ///< its seeded jitter / R (the crystal default)
    double contact_tolerance  = 0.01; ///< contact when overlap >= -tolerance * smallest radius
    double symmetry_tolerance = 0.02; ///< of the lattice constant (primitive_cell.h)
    double inertia_scale      = 1;    ///< J = scale * m R^2 / 2
    double mass_thickness     = 0;    ///< mm; 0: the crystal's thickness
  };
} // namespace softcrystal
