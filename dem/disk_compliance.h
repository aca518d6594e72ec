// The boundary compliance of a linear-elastic disk under radial point
// loads (Michell's problem, the Brazilian disk test; Timoshenko & Goodier
// sec. 41): the kernel of the multi-contact model (issue #21), in which a
// disk's contacts are not independent.
//
// A disk of radius R and thickness t loaded on its rim by radial forces F_j
// [N] (pressing inwards) at angles theta_j, in equilibrium: its stress is
// the sum of Flamant's radial fields of the loads plus a uniform tension
// sum F_j / (2 pi R t).  Its rim then moves inwards, at angle theta, by
//
//   w(theta) = sum_j F_j g(theta - theta_j) / (E' t)
//
// up to a rigid motion, with (derived from the Flamant displacements,
// theta in (0, 2 pi), g even about pi)
//
//   g(theta) = ( -2 cos(theta) ln(2 sin(theta/2)) + (1 - nu)/2 (pi - theta) sin(theta)
//                - (3 - nu)/4 cos(theta) - 1 ) / pi.
//
// The rigid translation is fixed by giving g no cos(theta) Fourier term:
// for loads in equilibrium (sum F_j (cos, sin) theta_j = 0) any such term
// cancels, so w is the same; the choice only makes g unique.  The log term
// is the local (Hertz-like) singularity at the load's own point; a
// contact's own response is the FE pair law's, so the model uses g away
// from theta = 0 only.  Plane stress: E' = E, nu; plane strain by the
// usual substitutions E' = E / (1 - nu^2), nu' = nu / (1 - nu).
// Frames: g above is seen from the disk's centre.  Adding g(pi) cos(theta),
// a rigid translation along each load, gives the kernel seen from the point
// opposite the load, g_o(theta) = g(theta) + g(pi) cos(theta), g_o(pi) = 0:
// the frame of the FE pair cell (a disk pressed against an opposite support),
// in which the pair law already holds a contact's whole response to its own
// load.  Both give the same rim displacements for loads in equilibrium;
// they differ for a disk whose loads do not balance (the multi-contact
// model's KernelFrame).
// Checks: for nu = 0.49, g(45) = -0.204, g(90) = -0.191, g(135) = 0.144,
// g(180) = 0.323; the 90-degree cross-compliance -2 g(90) =
// ((4 - pi)/pi + nu)/2 (the Brazilian disk's lateral expansion
// P (4/pi - 1 + nu) / (E t)).  Angles in rad; g is dimensionless.
#pragma once

#include "common/errors.h"
#include "common/material.h"
#include "common/plane.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace softcrystal
{
  /// Where the multi-contact model sees the kernel from (see above).
  enum class KernelFrame
  {
    opposite_support, ///< g_o: the pair cell's frame (no self term, g_o(pi) = 0)
    centre            ///< g: the centre (each contact less its pair cell's opposite load, g(pi))
  };

  struct DiskCompliance
  {
    double modulus       = 1;   ///< E' [MPa]
    double poisson_ratio = 0.3; ///< nu' of the kernel

    /// A disk of this material in plane stress or plane strain.
    static DiskCompliance of(const Material &material, const Plane plane)
    {
      const double E = material.youngs_modulus(), nu = material.poisson_ratio();
      if (plane == Plane::strain)
        return {E / (1 - nu * nu), nu / (1 - nu)};
      return {E, nu};
    }

    /// g(theta) and dg/dtheta (the coupling's change as two contacts move
    /// round the rim: the model's energy depends on the contacts' angles
    /// through it), theta the angle from the load [rad], not a multiple of
    /// 2 pi (the DEM's hot path evaluates them for every pair of contacts
    /// on a disk).
    struct KernelValue
    {
      double value, derivative;
    };
    KernelValue kernel_and_derivative(const double angle) const
    {
      return kernel_and_derivative(angle, KernelFrame::centre);
    } /// g(pi) = (2 ln 2 + (3 - nu)/4 - 1) / pi: the share of a load at the
    /// point opposite it.
    double opposite_kernel() const
    {
      return (2 * std::log(2.0) + (3 - poisson_ratio) / 4 - 1) / M_PI;
    }
    /// What the model takes off each contact for its pair cell's opposite
    /// load, which the pair law holds: g(pi) seen from the centre, none
    /// from the opposite support (g_o(pi) = 0).
    double opposite_share(const KernelFrame frame) const
    {
      return frame == KernelFrame::centre ? opposite_kernel() : 0.0;
    }
    /// The kernel and its derivative in `frame`: g, or g_o = g + g(pi) cos
    /// (one sine-cosine pair, of the half angle, and one logarithm for all).
    KernelValue kernel_and_derivative(const double angle, const KernelFrame frame) const
    {
      const double theta = reduced(angle), nu = poisson_ratio;
      double       half_sine, half_cosine;
      sincos(theta / 2, &half_sine, &half_cosine);
      if (!(half_sine > 0))
        singular(angle);
      const double sine = 2 * half_sine * half_cosine, cosine = 1 - 2 * half_sine * half_sine;
      const double log_chord = std::log(2 * half_sine);
      const double shift     = frame == KernelFrame::opposite_support ? opposite_kernel() : 0.0;
      return {(-2 * cosine * log_chord + (1 - nu) / 2 * (M_PI - theta) * sine -
               (3 - nu) / 4 * cosine - 1) /
                      M_PI +
                  shift * cosine,
              (2 * sine * log_chord - cosine * half_cosine / half_sine +
               (1 - nu) / 2 * ((M_PI - theta) * cosine - sine) + (3 - nu) / 4 * sine) /
                      M_PI -
                  shift * sine};
    }
    /// A lower bound of the kernel in `frame` over every angle (it is
    /// bounded below: its singularity at the load is +infinity, the rim
    /// moving in under it): the largest outward bulge of a rim is at most
    /// -lowest_kernel sum_j F_j / (E' t).  A scan of 4096 angles, less 0.01
    /// for what lies between them (|dg/dtheta| < 2 where g is lowest, the
    /// scan's spacing 1.5e-3 rad).
    double lowest_kernel(const KernelFrame frame) const
    {
      constexpr int points = 4096;
      double        lowest = INFINITY;
      for (int k = 0; k < points; ++k)
        lowest =
            std::min(lowest, kernel_and_derivative(2 * M_PI * (k + 0.5) / points, frame).value);
      return lowest - 0.01;
    }
    double kernel(const double angle) const { return kernel_and_derivative(angle).value; }
    double kernel_derivative(const double angle) const
    {
      return kernel_and_derivative(angle).derivative;
    }

    /// The angle reduced to [0, 2 pi); g is defined where half the chord
    /// to the load, sin(theta / 2), is > 0 (off the load's own point).
    static double reduced(const double angle)
    {
      const double theta = std::fmod(angle, 2 * M_PI);
      return theta < 0 ? theta + 2 * M_PI : theta;
    }
    [[noreturn]] static void singular(const double angle)
    {
      throw NumericalError("disk compliance: the kernel is singular at the load's own point "
                           "(angle " +
                           short_string(angle) + " rad)");
    }

    /// Inward rim displacement [mm] at angle theta_c from loads F_j [N] at
    /// theta_j (none at theta_c), thickness t [mm]: sum F_j g / (E' t).
    template <typename Loads>
    double inward_displacement(const double theta_c, const Loads &loads,
                               const double thickness) const
    {
      double sum = 0;
      for (const auto &[force, theta] : loads)
        sum += force * kernel(theta_c - theta);
      return sum / (modulus * thickness);
    }
  };
} // namespace softcrystal
