// The primitive periodic cell of a crystal state, for its band structure:
// the centre of a finite crystal in its box (what the thesis did), or a
// periodic crystal.
//
// A translation T is a symmetry of the state when every particle of the
// core (the centre large disk's neighbourhood, or every particle of a
// periodic crystal) moved by T lands within `tolerance` of a particle of the
// same species (minimum images where periodic).  The candidates are the
// separations of the centre large disk from the other large disks nearby
// (and the periods); the lattice vectors are the shortest valid one and the
// shortest valid one not parallel to it (in 2D these successive minima are
// a basis of the lattice the valid translations generate).  Undeformed that
// is the square a x a cell of one large and one small disk; patterned, the
// cell of two of each whose vectors are about a sqrt(2) long.
// When fewer than two directions are valid (the centre of a finite crystal
// is not periodic, e.g. while the pattern forms from the walls), the cell
// is the thesis's: the two independent candidates that miss least, flagged
// as not periodic with their mismatch.
// The cell's particles are those whose lattice coordinates around the centre
// disk fall in [-1/2, 1/2)^2 (offset by a generic fraction so that no disk
// sits on an edge), at their positions in the state.
#pragma once

#include "bands/unit_cell.h"
#include "dem/analysis.h"

#include <array>
#include <optional>
#include <string>

namespace softcrystal
{
  struct SpeciesInertia
  {
    std::array<double, 2> mass{0, 0};    ///< per unit radius^2: rho pi t_mass [t/mm^2]
    std::array<double, 2> inertia{0, 0}; ///< J / (m R^2): 1/2 times the scene's scale

    double mass_of(int species, double radius) const { return mass[species] * radius * radius; }
    double inertia_of(int species, double radius) const
    {
      return inertia[species] * mass_of(species, radius) * radius * radius;
    }
  };

  struct CellSearch
  {
    double tolerance = 0.02; ///< symmetry tolerance, fraction of the lattice constant
  };

  struct FoundCell
  {
    std::optional<UnitCell> cell;             ///< empty when no cell tiles the centre
    bool                    periodic = false; ///< its vectors are within the tolerance
    double                  mismatch = 0;     ///< worst landing distance of the lattice vectors / a
    std::string             reason;           ///< why it is not periodic, or why there is none
  };

  /// The primitive cell of `state` (lattice constant a [mm]), particles
  /// with masses from `inertia`, no contacts yet (find_contacts).
  FoundCell primitive_cell(const Configuration &state, double lattice_constant,
                           const SpeciesInertia &inertia, const CellSearch &search);
} // namespace softcrystal
