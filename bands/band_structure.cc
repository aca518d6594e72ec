// Frequencies along the path and over the zone grid (band_structure.h).
#include "bands/band_structure.h"

#include <cmath>

namespace softcrystal
{
  BandStructure band_structure(const UnitCell &cell, const BandSettings &settings)
  {
    BandStructure         result;
    const Eigen::Matrix2d reciprocal = cell.reciprocal();
    result.length                    = cell.mean_lattice_length();
    result.path   = sample_path(irreducible_path(reciprocal), settings.points_per_segment);
    const auto hz = [&](const Eigen::Vector2d &k) -> Eigen::VectorXd {
      return angular_frequencies(cell, k, settings.springs.prestress) / (2 * M_PI);
    };
    std::vector<Eigen::VectorXd> everywhere;
    for (const PathSample &sample : result.path)
      {
        result.path_hz.push_back(hz(sample.point.k));
        everywhere.push_back(result.path_hz.back());
      }
    for (const Eigen::Vector2d &k : zone_grid(reciprocal, settings.grid))
      everywhere.push_back(hz(k));
    result.gaps = complete_gaps(everywhere, settings.touching);
    return result;
  }

  double longitudinal_wave_speed(const Material &material)
  {
    const double modulus = material.bulk_modulus + 4 * material.shear_modulus() / 3; // MPa
    return std::sqrt(modulus / material.density); // sqrt(N mm / t) = mm/s
  }
} // namespace softcrystal
