// The first Brillouin zone of a 2D lattice, the path the dispersion is drawn
// along, the grid complete gaps are taken over, and the gaps themselves.
//
//   zone    {k : |k| <= |k - G|} for the reciprocal lattice vectors G
//           (the half-planes k.G <= |G|^2 / 2 cut from a large square)
//   path    Gamma -> the zone's boundary in the quadrant kx, ky >= 0, from
//           the kx axis to the ky axis -> Gamma: the irreducible part for a
//           lattice with mirrors along x and y (the compressed square cell:
//           Gamma-X-M-Y-Gamma; the patterned centred-rectangular cell: the
//           quarter of its hexagonal zone); a square cell, whose diagonal is
//           a mirror too, gives Gamma-X-M-Gamma
//   grid    k = (i/n - 1/2) b1 + (j/n - 1/2) b2: the reciprocal cell, which
//           is the zone up to reciprocal lattice vectors (bands are periodic
//           in k), so a grid over it samples the whole zone
//   gap     between bands b and b+1 when min_k w_{b+1} > max_k w_b over the
//           grid and the path together (a gap on the path alone need not be
//           complete); narrower than `touching` (relative to its centre) it
//           is a band touching, not a gap
// Units: k in 1/mm, frequencies in whatever the caller passes.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace softcrystal
{
  struct KPoint
  {
    Eigen::Vector2d k{0, 0};
    std::string     label; ///< "Gamma", "X", "M", "Y", "K1"...; empty between corners
  };

  /// The zone's vertices, counter-clockwise [1/mm].
  std::vector<Eigen::Vector2d> brillouin_zone(const Eigen::Matrix2d &reciprocal);

  /// The corners of the dispersion path (Gamma first and last), labelled.
  std::vector<KPoint> irreducible_path(const Eigen::Matrix2d &reciprocal);

  struct PathSample
  {
    double coordinate = 0; ///< distance along the path [1/mm]
    KPoint point;
  };

  /// The path with about `points_per_segment` samples per (longest) segment,
  /// every corner included once.
  std::vector<PathSample> sample_path(const std::vector<KPoint> &corners, int points_per_segment);

  /// n x n points covering the zone (n >= 1).
  std::vector<Eigen::Vector2d> zone_grid(const Eigen::Matrix2d &reciprocal, int n);

  struct BandGap
  {
    int    below = 0; ///< the band under the gap (0-based)
    double lower = 0, upper = 0;
    bool   touching = false; ///< narrower than the touching threshold
  };

  /// The gaps of the bands `frequencies[point][band]` (ascending per point),
  /// touchings included and marked.  Gaps at zero (under the acoustic
  /// bands) are not gaps.
  std::vector<BandGap> complete_gaps(const std::vector<Eigen::VectorXd> &frequencies,
                                     double                              touching);
} // namespace softcrystal
