// FE crystal against DEM and minimiser (the pipeline's "comparison" stage):
// on the FE's loading strains, the DEM and minimiser stresses linearly
// interpolated in strain, and their relative differences to the FE,
//
//   <out>/comparison.csv  strain,fe_kPa,dem_kPa,em_kPa,dem_vs_fe,em_vs_fe,
//                         dem_pair_kPa,em_pair_kPa,dem_pair_vs_fe,em_pair_vs_fe
//   <out>/comparison.txt  where each first parts from the FE by more than
//                         10 % (strain), its largest difference and its
//                         contact model (from its provenance.txt)
//   <out>/comparison.png  the curves and the differences
//
// The pair-law columns are the stages dem-pair and em-pair, which run
// beside a multi-contact DEM and minimiser (stages.registry); under the
// pair law they are empty and dem_kPa, em_kPa are the pair law.
//
// Rows below 1 % strain are left out of the differences (stresses near 0).
#pragma once

#include <filesystem>
#include <set>
#include <string>

namespace softcrystal
{
  /// Needs <out>/fe-crystal/stress_strain.csv; a run's columns are empty
  /// when its stage is not in `stages` (the stages this run wants).
  void write_comparison(const std::filesystem::path &out, const std::set<std::string> &stages,
                        bool pictures);
} // namespace softcrystal
