// Contact forces of the DEM (and, frictionless and undamped, the gradient of
// the energy the minimiser minimises).  For a pair i, j (n from j to i):
//
//   overlap  d = R_i + R_j - |x_i - x_j|,  normal speed  d' = -(v_i - v_j).n
//   normal   f_n = max(0, f(d) + 2 zeta sqrt(kn(d) m_eff) d')   (law from the table)
//   tangent  spring s += v_t dt,  f_t = -kt s,  kt = (kt/kn) kn(d),
//            |f_t| <= mu f_n (s truncated when sliding, see coulomb_spring), v_t = (v_i - v_j).t - (a_i w_i + a_j w_j),
//            a = R - d/2 the branch length, t = (-n_y, n_x)
//   torque   -a f_t on each body
// Walls are planes with their own laws (a = R - d, the wall surface).
// Background damping adds -m c v to every particle.  The walk over the
// contacts is contact_walk.h and the per-contact force contact_kernels.h,
// each written once for pairs and walls.
//
// The pass also bounds the highest frequency for the time step, from the
// contacts present and those that close within two steps (Gershgorin
// on M^-1 K: w_p^2 <= sum_c kn_c (1/m_p + 1/sqrt(m_p m_q))) and, when asked
// (measure), the elastic energy and the micromechanical stress sum
// (sum_c branch (x) force, compressive positive).
//
// With the multi-contact model (multi_contact.h) a gathering walk first
// hands every candidate to the coupled solve, and the force pass takes each
// contact's elastic force, energy and tangent from it instead of the pair
// law at its overlap; damping and the tangential spring are as above.
#pragma once

#include "dem/contact_kernels.h"
#include "dem/contact_laws.h"
#include "dem/neighbour_list.h"
#include "dem/particles.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

namespace softcrystal
{
  struct ForceSettings
  {
    double friction           = 0.01;    ///< Coulomb mu (0: no tangential forces)
    double tangential_ratio   = 0.1481;  ///< kt / kn
    double damping_ratio      = 0.0;     ///< zeta, normal damping / critical
    double background_damping = 0.0;     ///< c [1/s]: force -m c v
    double gravity_x = 0, gravity_y = 0; ///< body acceleration [mm/s^2] (tests)
  };

  struct ForceSummary
  {
    std::vector<double> wall_force_x, wall_force_y; ///< on each wall of the domain [N]
    double              damping_power       = 0; ///< normal + background dissipation rate [N mm/s]
    double              body_power          = 0; ///< power of gravity on the particles [N mm/s]
    double              slip_dissipation    = 0; ///< energy lost by sliding this pass [N mm]
    double              max_omega           = 0; ///< highest frequency bound [1/s]
    double              worst_overlap_ratio = 0; ///< max over contacts of d / min(R)
    int                 worst_i = -1, worst_j = -1; ///< that contact (j = -1 - wall for walls)
    long                contacts         = 0;
    double              normal_force_sum = 0; ///< sum of normal forces over contacts [N]
    // measure = true only:
    double elastic_energy = 0; ///< sum phi(d) + kt s^2 / 2 [N mm]
    /// sum branch (x) force: xx, yy, xy [N mm] (measure = true, and every
    /// pass in a domain loaded through its periodic height, which works
    /// against it)
    std::array<double, 3> stress_sum{};
  };

  class ForceField
  {
  public:
    ForceField(LawSet laws, const ForceSettings &settings, const Particles &particles);

    const ForceSettings &settings() const { return settings_; }
    const LawSet        &laws() const { return laws_; }

    /// Zeroes and recomputes forces and torques; dt advances the tangential
    /// springs (0 leaves them as they are).  measure: energy, stress, pairs.
    ForceSummary compute(Particles &particles, NeighbourList &list, const Domain &walls, double dt,
                         bool measure);

    /// Sum of the contact tangent stiffnesses of each particle [N/mm]
    /// (last pass; a measure pass adds k1 of listed pairs not yet touching),
    /// for the minimiser's preconditioning masses.
    const std::vector<double> &contact_stiffness() const { return stiffness_; }

    /// Wall tangential springs [mm], particle i against wall w at
    /// [i * walls + w] (sized by the first pass).
    std::vector<double> wall_history;

    /// The multi-contact model's solver (null for the pair laws alone).
    const MultiContactSolver *multi_contact() const { return coupled_.get(); }

  private:
    template <bool friction, bool measure, bool coupled>
    ForceSummary compute_impl(Particles &particles, NeighbourList &list, const Domain &walls,
                              double dt);

    LawSet                              laws_;
    std::unique_ptr<MultiContactSolver> coupled_;
    ForceSettings                       settings_;
    std::vector<double>                 omega2_;    ///< per-particle frequency bound
    std::vector<double>                 stiffness_; ///< per-particle sum of kn
  };

  /// Critical velocity-Verlet step for the highest frequency w and damping
  /// ratio zeta: (2 / w) (sqrt(1 + zeta^2) - zeta).
  double critical_time_step(double omega, double damping_ratio);
} // namespace softcrystal
