// Structure records (see structure.h).
#include "dem/structure.h"

#include <algorithm>
#include <cstdio>

namespace softcrystal
{
  StructureRecorder::StructureRecorder(const StructureSettings &settings)
    : settings_(settings)
    , csv_(header() + "\n")
  {
  }

  ShapeFactors StructureRecorder::record(const Configuration &configuration, const Domain &walls,
                                         const double strain, const bool loading)
  {
    const ShapeFactors s = shape_factors(configuration, walls.extent(), settings_.interior_only);
    const auto [centres, density] =
        histogram(s.zeta, settings_.zeta_min, settings_.zeta_max, settings_.bins);
    char line[160];
    for (std::size_t b = 0; b < centres.size(); ++b)
      {
        std::snprintf(line, sizeof line, "%.6g,%.6g,%.6g,%d,%s\n", strain, centres[b], density[b],
                      step_, loading ? "loading" : "unloading");
        csv_ += line;
      }
    ++step_;
    return s;
  }
} // namespace softcrystal
