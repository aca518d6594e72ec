// Force-overlap curves (overlap_mm, force_N) read from CSV, the input of the
// contact-law fit.  The file needs columns named overlap_mm and force_N
// (others are ignored); lines starting with '#' are comments.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace softcrystal
{
  struct ForceOverlapCurve
  {
    std::vector<double> overlap_mm;
    std::vector<double> force_N;
    std::string         origin; ///< file name, for errors and provenance
  };

  /// Reads and validates (finite, overlaps strictly increasing, forces >= 0).
  ForceOverlapCurve read_curve(const std::filesystem::path &file);
  ForceOverlapCurve parse_curve(const std::string &text, const std::string &where);

  /// Throws InputError naming the first bad point.
  void validate(const ForceOverlapCurve &curve);
} // namespace softcrystal
