// Figures by pipeline/plots.py (see figures.h).
#include "figures.h"

#include <cstdlib>
#include <iostream>

#ifndef SOFTCRYSTAL_SOURCE_DIR
#  define SOFTCRYSTAL_SOURCE_DIR "."
#endif

namespace softcrystal
{
  bool make_figures(const std::string &kind, const std::filesystem::path &folder,
                    const bool enabled)
  {
    if (!enabled)
      return false;
    const std::filesystem::path script =
      std::filesystem::path(SOFTCRYSTAL_SOURCE_DIR) / "pipeline" / "plots.py";
    // Debian's python3 (it has matplotlib), not whatever python3 is first on PATH.
    const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3"
                                                                            : "python3";
    const std::string command = python + " '" + script.string() + "' " + kind + " '" +
                                folder.string() + "' 2>&1";
    if (std::system(command.c_str()) != 0)
      {
        std::cerr << "warning: figures for " << folder.string()
                  << " not drawn (python3 with matplotlib needed: scripts/install-deps)\n";
        return false;
      }
    return true;
  }
} // namespace softcrystal
