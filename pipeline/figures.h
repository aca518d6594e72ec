// PNG figures of a run folder, drawn by pipeline/plots.py (matplotlib):
// stress-strain curve, shape-factor contour map against strain, pair
// fraction.  A missing python3/matplotlib is reported, not fatal: the CSV
// files are the results, the figures are for people.
#pragma once

#include <filesystem>
#include <string>

namespace softcrystal
{
  /// kind: dem | em.  Returns false (and says why on stderr) if no figures.
  bool make_figures(const std::string &kind, const std::filesystem::path &folder, bool enabled);
} // namespace softcrystal
