// Figures by pipeline/plots.py (see figures.h).  python3 is started with an
// argument vector, never through a shell: the folder comes from the command
// line or a scene file, and may hold any character.
#include "pipeline/figures.h"

#include "common/errors.h"
#include "common/process.h"

#ifndef SOFTCRYSTAL_SOURCE_DIR
#define SOFTCRYSTAL_SOURCE_DIR "."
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
    const std::string python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const ProcessResult result = run_process({python, script.string(), kind, folder.string()});
    if (!result.started)
      throw InputError("figures", "cannot start " + python + ": " + result.start_error,
                       "python3 with matplotlib (scripts/install-deps), or --no-pictures");
    if (result.exit_code != 0)
      throw InputError("figures",
                       kind + " figures for '" + folder.string() + "' failed (exit " +
                           std::to_string(result.exit_code) + "): " + result.last_line(),
                       "a writable folder and python3 with matplotlib, or --no-pictures");
    return true;
  }
} // namespace softcrystal
