// Error against run time of the stages a scene ran (`softcrystal run
// --convergence`, the report's section of that name):
//   DEM:       the scene's run and one at twice the loading rate, against a
//              reference at half the time-step safety factor;
//   minimiser: the scene's tolerance and a 10x looser one, against an
//              L-BFGS reference 100x tighter;
//   FE:        the table's cells at mesh levels 0, 1, 2 (table_stage.h).
// Error = rms and max over both branches of |stress - reference| on a
// common strain grid, divided by the reference's peak stress.
// Writes <out>/convergence/{dem,em}.csv (+ .png) and the runs' folders.
#pragma once

#include "pipeline/scene.h"

#include <filesystem>
#include <string>
#include <vector>

namespace softcrystal
{
  /// (rms, max) relative stress error of `curve` against `reference`
  /// (stress_strain.csv files: strain, stress_kPa, phase).
  std::pair<double, double> stress_curve_error(const std::filesystem::path &curve,
                                               const std::filesystem::path &reference);

  /// Runs the comparison runs of the stages the scene ran; the scene's own
  /// runs are read from <out>/dem and <out>/em.
  void run_convergence(const Scene &scene, const std::filesystem::path &out, bool pictures);
} // namespace softcrystal
