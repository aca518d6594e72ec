// Voronoi cells and shape factors (see voronoi.h).
#include "dem/voronoi.h"

#include "common/errors.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>

namespace softcrystal
{
  namespace
  {
    using Kernel   = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Vertex   = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
    using Data     = CGAL::Triangulation_data_structure_2<Vertex>;
    using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Data>;

    /// Keeps the part of `polygon` with (p - m) . n <= 0 (Sutherland-Hodgman).
    Polygon clip(const Polygon &polygon, const double mx, const double my, const double nx,
                 const double ny)
    {
      Polygon    out;
      const auto side = [&](const std::array<double, 2> &p) {
        return (p[0] - mx) * nx + (p[1] - my) * ny;
      };
      for (std::size_t k = 0; k < polygon.size(); ++k)
        {
          const auto  &a = polygon[k], &b = polygon[(k + 1) % polygon.size()];
          const double sa = side(a), sb = side(b);
          if (sa <= 0)
            out.push_back(a);
          if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0))
            {
              const double t = sa / (sa - sb);
              out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
            }
        }
      return out;
    }
  } // namespace

  double shape_factor(const Polygon &polygon)
  {
    double perimeter = 0, twice_area = 0;
    for (std::size_t k = 0; k < polygon.size(); ++k)
      {
        const auto &a = polygon[k], &b = polygon[(k + 1) % polygon.size()];
        perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
        twice_area += a[0] * b[1] - b[0] * a[1];
      }
    const double area = std::abs(twice_area) / 2;
    if (!(area > 0))
      throw NumericalError("shape factor of a degenerate (zero-area) Voronoi cell");
    return perimeter * perimeter / (4 * M_PI * area);
  }

  std::vector<VoronoiCell> voronoi_cells(const std::vector<double>   &x_in,
                                         const std::vector<double>   &y_in,
                                         const std::array<double, 4> &box_in,
                                         const PeriodicBox           &periodic)
  {
    // A periodic direction: the centres wrapped into the period and their
    // images one period on either side, so that each centre's cell is cut
    // by its neighbours across the boundary; cells are kept for the
    // centres themselves, and only walls clip them.
    const std::size_t   n = x_in.size();
    std::vector<double> x = x_in, y = y_in;
    for (std::size_t i = 0; i < n; ++i)
      periodic.wrap(x[i], y[i]);
    std::array<double, 4> box      = box_in;
    std::vector<double>   shifts_x = {0}, shifts_y = {0};
    if (periodic.x)
      {
        shifts_x = {0, -periodic.lx, periodic.lx};
        box[0] = -periodic.lx, box[1] = 2 * periodic.lx;
      }
    if (periodic.y)
      {
        shifts_y = {0, -periodic.ly, periodic.ly};
        box[2] = -periodic.ly, box[3] = 2 * periodic.ly;
      }
    for (const double sy : shifts_y)
      for (const double sx : shifts_x)
        if (sx != 0 || sy != 0)
          for (std::size_t i = 0; i < n; ++i)
            {
              x.push_back(x[i] + sx);
              y.push_back(y[i] + sy);
            }
    std::vector<std::pair<Kernel::Point_2, int>> points;
    for (std::size_t i = 0; i < x.size(); ++i)
      points.push_back({Kernel::Point_2(x[i], y[i]), static_cast<int>(i)});
    Delaunay                 triangulation(points.begin(), points.end());
    std::vector<VoronoiCell> cells(n);
    const double             xmin = box[0], xmax = box[1], ymin = box[2], ymax = box[3];
    const double             eps = 1e-9 * std::max(xmax - xmin, ymax - ymin);
    for (auto v = triangulation.finite_vertices_begin(); v != triangulation.finite_vertices_end();
         ++v)
      {
        const int i = v->info();
        if (i >= static_cast<int>(n))
          continue; // an image
        Polygon cell   = {{xmin, ymin}, {xmax, ymin}, {xmax, ymax}, {xmin, ymax}};
        auto    around = triangulation.incident_vertices(v), done = around;
        if (around != nullptr)
          do
            {
              if (triangulation.is_infinite(around))
                continue;
              const int    j  = around->info();
              const double nx = x[j] - x[i], ny = y[j] - y[i];
              cell = clip(cell, 0.5 * (x[i] + x[j]), 0.5 * (y[i] + y[j]), nx, ny);
            }
          while (++around != done);
        bool on_box = false;
        for (const auto &p : cell)
          on_box = on_box || std::abs(p[0] - xmin) < eps || std::abs(p[0] - xmax) < eps ||
                   std::abs(p[1] - ymin) < eps || std::abs(p[1] - ymax) < eps;
        cells[i].polygon      = cell;
        cells[i].interior     = !on_box;
        cells[i].shape_factor = cell.size() >= 3 ? shape_factor(cell) : 0;
      }
    return cells;
  }

  ShapeFactors shape_factors(const Configuration &c, const std::array<double, 4> &box,
                             const bool interior_only)
  {
    const auto   cells = voronoi_cells(c.x, c.y, box, c.periodic);
    ShapeFactors result;
    double       sum[2]   = {0, 0};
    int          count[2] = {0, 0};
    for (std::size_t i = 0; i < cells.size(); ++i)
      {
        if (interior_only && !cells[i].interior)
          continue;
        if (cells[i].polygon.size() < 3)
          continue;
        result.zeta.push_back(cells[i].shape_factor);
        result.species.push_back(c.species[i]);
        sum[c.species[i]] += cells[i].shape_factor;
        ++count[c.species[i]];
      }
    result.mean_large = count[0] ? sum[0] / count[0] : 0;
    result.mean_small = count[1] ? sum[1] / count[1] : 0;
    return result;
  }

  std::pair<std::vector<double>, std::vector<double>>
  histogram(const std::vector<double> &values, const double lo, const double hi, const int bins)
  {
    if (!(hi > lo) || bins < 1)
      throw InputError("histogram", "range or bins", "hi > lo, bins >= 1");
    std::vector<double> centres(bins), density(bins, 0.0);
    const double        width = (hi - lo) / bins;
    for (int b = 0; b < bins; ++b)
      centres[b] = lo + (b + 0.5) * width;
    for (const double v : values)
      {
        const int b = static_cast<int>(std::floor((v - lo) / width));
        if (b >= 0 && b < bins)
          density[b] += 1;
      }
    if (!values.empty())
      for (auto &d : density)
        d /= values.size() * width;
    return {centres, density};
  }
} // namespace softcrystal
