// Structure records (see structure.h).
#include "dem/structure.h"

#include <algorithm>
#include <cstdio>

namespace softcrystal
{
  std::array<double, 4> wall_box(const WallSet &walls)
  {
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const Wall &w : walls.walls)
      {
        if (w.nx != 0)
          {
            xmin = std::min(xmin, w.px);
            xmax = std::max(xmax, w.px);
          }
        if (w.ny != 0)
          {
            ymin = std::min(ymin, w.py);
            ymax = std::max(ymax, w.py);
          }
      }
    return {xmin, xmax, ymin, ymax};
  }

  StructureRecorder::StructureRecorder(const StructureSettings &settings)
    : settings_(settings)
    , csv_(header() + "\n")
  {}

  ShapeFactors StructureRecorder::record(const Configuration &configuration,
                                         const WallSet &walls, const double strain,
                                         const bool loading)
  {
    const ShapeFactors s = shape_factors(configuration, wall_box(walls), settings_.interior_only);
    const auto [centres, density] =
      histogram(s.zeta, settings_.zeta_min, settings_.zeta_max, settings_.bins);
    char line[160];
    for (std::size_t b = 0; b < centres.size(); ++b)
      {
        std::snprintf(line, sizeof line, "%.6g,%.6g,%.6g,%d,%s\n", strain, centres[b],
                      density[b], step_, loading ? "loading" : "unloading");
        csv_ += line;
      }
    ++step_;
    return s;
  }
} // namespace softcrystal
