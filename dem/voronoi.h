// Voronoi tessellation of the particle centres (CGAL Delaunay triangulation,
// each cell = intersection of the half-planes of its Delaunay neighbours and
// the box), and the shape factor of each cell (Moucka and Nezbeda):
//
//   zeta = C^2 / (4 pi S)    C perimeter, S area;
//   square 4/pi = 1.273, regular pentagon 1.156, regular hexagon 1.103, circle 1.
//
// By default only interior cells count (cells that the box does not clip).
#pragma once

#include "dem/analysis.h"

#include <array>
#include <vector>

namespace softcrystal
{
  using Polygon = std::vector<std::array<double, 2>>;

  /// C^2 / (4 pi S) of a simple polygon (vertices in order).
  double shape_factor(const Polygon &polygon);

  struct VoronoiCell
  {
    Polygon polygon;
    double  shape_factor = 0;
    bool    interior     = false; ///< not clipped by the box
  };

  /// Cells of all points, clipped to [xmin, xmax] x [ymin, ymax].
  /// In a periodic direction the box is the period and no cell is clipped
  /// there: the cells tile the period (images of the centres across it).
  std::vector<VoronoiCell> voronoi_cells(const std::vector<double> &x, const std::vector<double> &y,
                                         const std::array<double, 4> &box,
                                         const PeriodicBox           &periodic = {});

  /// Shape-factor statistics of one configuration.
  struct ShapeFactors
  {
    std::vector<double> zeta;    ///< of the cells counted
    std::vector<int>    species; ///< of those cells
    double              mean_small = 0, mean_large = 0;
  };

  ShapeFactors shape_factors(const Configuration &c, const std::array<double, 4> &box,
                             bool interior_only = true);

  /// Probability density of zeta on `bins` equal bins of [lo, hi]:
  /// returns bin centres and densities (integrating to the fraction inside).
  std::pair<std::vector<double>, std::vector<double>> histogram(const std::vector<double> &values,
                                                                double lo, double hi, int bins);
} // namespace softcrystal
