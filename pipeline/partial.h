// Runs a computation that appends to a CSV text as it goes; if it fails
// numerically, what was computed is kept as stress_strain.partial.csv (a
// name no later stage takes for a finished result) and the error goes on.
#pragma once

#include "common/errors.h"
#include "common/files.h"

#include <filesystem>
#include <string>

namespace softcrystal
{
  template <typename Computation>
  auto keeping_partial_rows(const std::filesystem::path &out, const std::string &rows,
                            Computation &&computation)
  {
    try
      {
        return computation();
      }
    catch (const NumericalError &)
      {
        write_file_atomically(out / "stress_strain.partial.csv", rows);
        throw;
      }
  }
} // namespace softcrystal
