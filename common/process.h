// Starting another program without a shell.
//
// The program is started with an argument vector (posix_spawnp), so no
// word of it is ever parsed by a shell: a folder named `q'; touch x; '`
// is one argument like any other.  Scene files are shared between people,
// so every path that reaches another program goes through here.
//
// Input: the argument vector (argv[0] the program, looked up on PATH when it
// has no slash).  Output: the exit status and what the program wrote to
// stdout and stderr (merged, in order).
#pragma once

#include <string>
#include <vector>

namespace softcrystal
{
  struct ProcessResult
  {
    bool        started   = false; ///< false: the program could not be started
    int         exit_code = -1;    ///< its exit code (128 + signal if killed)
    std::string output;            ///< stdout and stderr
    std::string start_error;       ///< why it did not start (strerror)

    bool ok() const { return started && exit_code == 0; }
    /// The last non-empty line of the output, for a one-line reason.
    std::string last_line() const;
  };

  /// Runs argv[0] with the arguments argv[1...] and waits for it.
  ProcessResult run_process(const std::vector<std::string> &argv);
} // namespace softcrystal
