// PNG figures of a run folder, drawn by pipeline/plots.py (matplotlib):
// stress-strain curve, shape-factor contour map against strain, pair
// fraction.  A figure step that fails (no python3/matplotlib, a full disk,
// an unreadable CSV) fails its stage with the script's own reason: a run
// that exits 0 has every figure it promised.
#pragma once

#include <filesystem>
#include <string>

namespace softcrystal
{
  /// kind: a plots.py figure kind.  Returns false when not enabled; throws
  /// InputError with the script's last line when it fails.
  bool make_figures(const std::string &kind, const std::filesystem::path &folder, bool enabled);
} // namespace softcrystal
