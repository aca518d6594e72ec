// Quasi-static compression by energy minimisation (physics brief, section 6).
//
// At each strain increment the driven wall moves, then the total contact
// energy U(x) = sum phi(d) (pairs and walls, frictionless) is minimised over
// the particle positions until max_i |F_i| < tolerance * mean contact force
// (or * a floor force, when the crystal is unloaded: see force_floor).
// U and F = -dU/dx come from the DEM's ForceField (one contact law code).
//
// FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175, 109584, 2020):
//   semi-implicit Euler  v += dt F/m,  v = (1 - a) v + a |v| F/|F|,  x += dt v
//   P = F.v > 0 for n_delay steps: dt = min(f_inc dt, dt_max), a *= f_alpha
//   P <= 0: x -= dt v / 2, v = 0, dt *= f_dec, a = a_start (after the delay)
//   and a step that would raise U (beyond round-off, 1e-12 U) is undone the
//   same way: accepted steps never go uphill
// The 2800x stiffness contrast makes plain FIRE slow: preconditioning uses
// fictitious masses m_i = sum_c kn_c (tau = 1), so that every particle has
// a natural frequency near 1 and one dt serves them all.
// L-BFGS (NLopt LD_LBFGS) is the second method, for comparison; where its
// energy-based line search stalls on round-off, FIRE polishes the forces.
#pragma once

#include "dem/dem_run.h"
#include "dem/settings.h"

#include <functional>
#include <string>

namespace softcrystal
{
  struct MinimiserResult
  {
    long   iterations = 0; ///< force evaluations
    double residual   = 0; ///< max |F| / mean contact force
    bool   converged  = false;
    /// FIRE gave up: its last max_uphill steps found no descent (not the
    /// iteration budget).
    bool stalled = false;
  };

  /// Minimises U over the positions of `system` (walls fixed).  FIRE calls
  /// on_accept(U) after every accepted step (a step that would raise U is
  /// rejected and treated like P <= 0).
  MinimiserResult minimise(DemSystem &system, const MinimiserSettings &settings,
                           const std::function<void(double)> &on_accept = {});

  struct EmRow
  {
    double strain = 0, stress_kPa = 0, stress_micro_kPa = 0, energy_J = 0;
    long   iterations = 0;
    double residual   = 0;
    bool   converged = true, loading = true;
  };

  struct EmObserver
  {
    /// After each converged (or accepted) increment.
    std::function<void(const EmRow &, const DemSystem &)>       row;
    std::function<void(const std::string &, const DemSystem &)> snapshot;
    std::function<void(double fraction_done, const EmRow &)>    progress;
  };

  struct EmRunStats
  {
    long   increments = 0, iterations = 0, unconverged = 0;
    double wall_seconds = 0;
  };

  /// Load (and unload) in increments, minimising after each.  Throws
  /// NumericalError naming the strain and residual of a step that does not
  /// converge (unless settings.continue_unconverged).
  EmRunStats run_quasi_static(DemSystem &system, const LoadingSettings &loading,
                              const MinimiserSettings &settings, const EmObserver &observer);

  /// A frictionless, undamped system for the minimiser.
  DemSystem make_em_system(const Crystal &crystal, const std::array<double, 2> &density,
                           const LawSet &laws, double skin);
} // namespace softcrystal
