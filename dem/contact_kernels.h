// The per-contact force of the DEM, written once for pairs and walls alike
// (a wall is a partner of infinite mass that does not rotate):
//
//   normal   f_n = max(0, f(d) + 2 zeta sqrt(kn(d) m_eff) d'),  d' = -(v_i - v_j).n,
//            m_eff = 1 / (1/m_i + 1/m_j)
//   tangent  spring s += v_t dt, f_t = -kt s, kt = (kt/kn) kn(d), |f_t| <= mu f_n,
//            v_t = (v_i - v_j).t - spin,  t = (-n_y, n_x),
//            spin = a_i w_i + a_j w_j (the branch lengths a are the geometry's)
//
// Inputs: the law's response at the overlap (energy, force, stiffness), the
// contact's motion, the sum of inverse masses (1/m_i for a wall) and the
// contact's spring.
// Output: the force on body i [N] (the partner takes minus it) and f_t; the
// damping power [N mm/s], the sliding loss and the spring's energy [N mm]
// are added to the caller's tallies.
#pragma once

#include "fit/contact_law.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  /// Relative motion at a contact: unit normal from the partner to body i,
  /// velocity of i less the partner's [mm/s], rotation term [mm/s].
  struct ContactMotion
  {
    double nx = 0, ny = 0;
    double dvx = 0, dvy = 0;
    double spin = 0;
  };

  struct ContactForce
  {
    double fx = 0, fy = 0; ///< on body i [N]
    double normal     = 0; ///< f_n [N], damped, >= 0
    double tangential = 0; ///< f_t [N] along t
  };

  /// One Coulomb-limited spring update: previous + increment, truncated to
  /// |s| <= limit; adds the energy dissipated by sliding (the work of the
  /// capped force along the path minus the change of stored energy, so
  /// steady sliding dissipates mu f_n |increment| whatever the step) to
  /// `dissipated` [N mm].  Returns the new spring displacement.
  inline double coulomb_spring(const double previous, const double increment, const double kt,
                               const double limit, double &dissipated)
  {
    const double trial = previous + increment;
    if (std::abs(trial) <= limit && std::abs(previous) <= limit)
      return trial;
    // Work of the capped spring force along the path previous -> trial,
    // minus the change of stored energy: exact for a straight path.
    const auto work = [limit](double s) {
      const double a = std::abs(s);
      return a <= limit ? 0.5 * s * s : limit * a - 0.5 * limit * limit;
    };
    const double kept = std::clamp(trial, -limit, limit);
    dissipated +=
        kt * (work(trial) - work(previous)) + 0.5 * kt * (previous * previous - kept * kept);
    return kept;
  }

  /// sqrt(kn m_eff), m_eff = 1 / inv_mass_sum.  The two spellings are the
  /// same number to rounding; each kind keeps the one its committed results
  /// were computed with, so they reproduce bit for bit.
  template <bool wall>
  double damping_scale(const double stiffness, const double inv_mass_sum)
  {
    return wall ? std::sqrt(stiffness / inv_mass_sum) : std::sqrt(stiffness * (1 / inv_mass_sum));
  }

  /// The normal force with viscous damping, never attractive; adds the
  /// damping's power to `damping_power`.
  inline double damped_normal_force(const double elastic_force, const double scale,
                                    const double rate, const double zeta, double &damping_power)
  {
    double damping = 2 * zeta * scale * rate;
    if (elastic_force + damping < 0)
      damping = -elastic_force; // no attraction
    damping_power += damping * rate;
    return elastic_force + damping;
  }

  /// The shared per-contact force: damping, friction and the time step.
  struct ContactKernel
  {
    double damping_ratio    = 0; ///< zeta
    double friction         = 0; ///< mu
    double tangential_ratio = 0; ///< kt / kn
    double dt               = 0; ///< advances the spring (0: held)

    template <bool with_friction, bool measure, bool wall>
    ContactForce force(const ContactResponse &elastic, const ContactMotion &m,
                       const double inv_mass_sum, double &spring, double &damping_power,
                       double &slip_dissipation, double &elastic_energy) const
    {
      double fn = elastic.force;
      if (damping_ratio > 0)
        fn = damped_normal_force(fn, damping_scale<wall>(elastic.stiffness, inv_mass_sum),
                                 -(m.dvx * m.nx + m.dvy * m.ny), damping_ratio, damping_power);
      ContactForce f{fn * m.nx, fn * m.ny, fn, 0};
      if (with_friction)
        {
          const double tx = -m.ny, ty = m.nx;
          const double vt = m.dvx * tx + m.dvy * ty - m.spin;
          const double kt = tangential_ratio * elastic.stiffness;
          spring       = coulomb_spring(spring, vt * dt, kt, friction * fn / kt, slip_dissipation);
          f.tangential = -kt * spring;
          f.fx += f.tangential * tx;
          f.fy += f.tangential * ty;
          if (measure)
            elastic_energy += 0.5 * kt * spring * spring;
        }
      return f;
    }
  };
} // namespace softcrystal
