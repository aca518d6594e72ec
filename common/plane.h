// The 2D model of a cylinder's cross-section that every stage shares: plane
// stress (a thin disk, the thesis's choice) or plane strain (a long one).
// The FE solvers, the contact table and the DEM's settings all name it, so
// it lives here, below them all.
#pragma once

#include "common/errors.h"

#include <string>

namespace softcrystal
{
  enum class Plane
  {
    stress,
    strain
  };

  inline std::string to_string(const Plane plane)
  {
    return plane == Plane::stress ? "stress" : "strain";
  }

  /// "stress" or "strain"; anything else is an InputError at `where`.
  inline Plane plane_from_string(const std::string &text, const std::string &where)
  {
    if (text == "stress")
      return Plane::stress;
    if (text == "strain")
      return Plane::strain;
    throw InputError(where, "plane = '" + text + "'", "stress|strain");
  }
} // namespace softcrystal
