// FE crystal against DEM and minimiser (the pipeline's "comparison" stage):
// on the FE's loading strains, the DEM and minimiser stresses linearly
// interpolated in strain, and their relative differences to the FE,
//
//   <out>/comparison.csv  strain,fe_kPa,dem_kPa,em_kPa,dem_vs_fe,em_vs_fe
//   <out>/comparison.txt  where each first parts from the FE by more than
//                         10 % (strain), and the largest difference
//   <out>/comparison.png  the three curves and the differences
//
// Rows below 1 % strain are left out of the differences (stresses near 0).
#pragma once

#include <filesystem>

namespace softcrystal
{
  /// Needs <out>/fe-crystal/stress_strain.csv; DEM and minimiser columns are
  /// empty when their stage did not run.
  void write_comparison(const std::filesystem::path &out, bool pictures);
} // namespace softcrystal
