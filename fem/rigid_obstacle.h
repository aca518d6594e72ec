// The rigid counter-body of a contact cell, in the cell's frame (the
// deformable disk above, its contact point at the origin, centre (0, R)):
//
//   plane: the wall y = 0;           gap g = y,  outward normal n = (0, 1)
//   disk:  a rigid disk of radius Rr, centre (0, -Rr):
//          g = |x - c| - Rr (computed without cancellation),  n = (x - c) / |x - c|,  dn/dx = (I - n n) / |x - c|
//
// gap() is the signed distance of a current point x to the obstacle's
// surface, n the direction the obstacle pushes; the curvature term feeds
// the consistent tangent (zero for the plane).  Lengths in mm.
#pragma once

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <cmath>
#include <limits>

namespace softcrystal
{
  struct RigidObstacle
  {
    /// radius of a rigid disk, or infinity for the plane wall
    double radius = std::numeric_limits<double>::infinity();

    bool is_plane() const { return !std::isfinite(radius); }

    struct Contact
    {
      double               gap = 0;
      dealii::Tensor<1, 2> normal;
      dealii::Tensor<2, 2> normal_derivative; ///< dn/dx
    };

    Contact at(const dealii::Point<2> &x) const
    {
      Contact c;
      if (is_plane())
        {
          c.gap       = x[1];
          c.normal[1] = 1;
          return c;
        }
      const dealii::Tensor<1, 2> from_centre{{x[0], x[1] + radius}};
      const double               distance = from_centre.norm();
      // |x - c| - Rr without cancellation (Rr may be large against the gap).
      c.gap    = (x[0] * x[0] + x[1] * x[1] + 2 * x[1] * radius) / (distance + radius);
      c.normal = from_centre / distance;
      for (unsigned i = 0; i < 2; ++i)
        for (unsigned j = 0; j < 2; ++j)
          c.normal_derivative[i][j] = ((i == j) - c.normal[i] * c.normal[j]) / distance;
      return c;
    }
  };
} // namespace softcrystal
