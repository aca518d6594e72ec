// The domain a crystal lives in: a list of rigid plane walls and optional
// periodic directions, with the minimum-image rule written here once (the
// cell grid, the contact walk, the stress, the analyses and the output all
// ask it).
//
//   minimum image:  dx -> dx - Lx round(dx / Lx)   (periodic x; y alike)
//
// Positions are not wrapped as particles move (a particle that leaves
// through a periodic side keeps its unwrapped coordinate, so velocities,
// displacements and the neighbour list's skin check stay continuous); the
// cell grid and the output wrap them into [0, L).  The rule gives each pair
// its nearest image only, so a periodic length must exceed twice the
// largest contact reach (validate_periodic): then no pair touches through
// two images.
//
// The load path is the driven wall (index `driven`) moving along its
// inward normal, or, when y is periodic, the box height itself shrinking
// with the positions remapped affinely (y -> y Ly'/Ly, a homogeneous
// strain), so a periodic cell is compressed uniaxially as the walled box
// is.  Lengths in mm.
#pragma once

#include "geometry/crystal.h"

#include <array>
#include <cmath>
#include <vector>

namespace softcrystal
{
  /// A rigid plane wall: point p on it, unit normal n into the box, velocity.
  struct Wall
  {
    double px = 0, py = 0;
    double nx = 0, ny = 0;
    double vx = 0, vy = 0;
  };

  struct PeriodicBox
  {
    double lx = 0, ly = 0;       ///< periods [mm] (used where periodic)
    bool   x = false, y = false; ///< periodic directions

    bool any() const { return x || y; }

    /// The nearest image of a separation vector (dx, dy) = x_i - x_j.
    void minimum_image(double &dx, double &dy) const
    {
      if (x)
        dx -= lx * std::nearbyint(dx / lx);
      if (y)
        dy -= ly * std::nearbyint(dy / ly);
    }

    /// A position brought into [0, L) along the periodic directions.
    void wrap(double &px, double &py) const
    {
      if (x)
        px -= lx * std::floor(px / lx);
      if (y)
        py -= ly * std::floor(py / ly);
    }
  };

  struct Domain
  {
    std::vector<Wall> walls;
    PeriodicBox       periodic;
    int               driven   = -1; ///< the loaded wall, or -1: the periodic height is loaded
    int               opposite = -1; ///< the wall facing it (-1 with it)

    /// The four walls of a box [0, W] x [0, H]: left, right, bottom, top;
    /// the top wall (index 3) is the driven one.
    static Domain box(const Box &box);

    /// The box [0, W] x [0, H] periodic along x and/or y, walls along the
    /// other directions (top driven when y has walls).
    static Domain periodic_box(const Box &box, bool periodic_x, bool periodic_y);

    /// The crystal's box with its periodic directions.
    static Domain of(const Crystal &crystal);

    /// Extent along the load (the driven wall to its opposite, or Ly) [mm].
    double gap() const;
    /// Extent across the load (the two other walls, or Lx) [mm].
    double width() const;
    /// [xmin, xmax, ymin, ymax] of the box the walls and periods bound.
    std::array<double, 4> extent() const;

    /// Shortens the load extent by `distance` [mm]: moves the driven wall
    /// along its normal, or shrinks Ly and remaps the y of `particle_y`
    /// affinely.
    void compress(double distance, std::vector<double> &particle_y);

    /// A homogeneous deformation of the periodic directions: Lx *= scale_x
    /// (periodic x), Ly *= scale_y (periodic y), the positions remapped
    /// affinely (a scale of a walled direction must be 1).
    void deform(double scale_x, double scale_y, std::vector<double> &particle_x,
                std::vector<double> &particle_y);

    /// Throws InputError when a periodic length is not more than twice
    /// `largest_reach` (the largest R_i + R_j plus the skin) [mm].
    void validate_periodic(double largest_reach) const;
  };
} // namespace softcrystal
