// DEM compression of the crystal: velocity Verlet for disks with rotation,
// the driven wall moving at the scene's speed to the maximum strain and
// (if asked) back to zero.
//
//   v += dt/2 F/m,  x += dt v,  forces(x, v),  v += dt/2 F/m   (and w, torque)
//
// The time step is safety * the critical step of the stiffest contact now
// present (Gershgorin bound, forces.h), updated every step (growth at most
// 5 % a step), or fixed.  Energy is accounted separately and checked:
//   work of the walls = kinetic + elastic + dissipated  (trapezoid in time)
// so a run that creates energy, or an overlap above the limit, stops with a
// NumericalError naming the particles, the time and the likely cause.
//
// Nominal stress = driven-wall normal force / (loaded width * thickness);
// nominal strain = wall displacement / initial gap.  kPa, J in the rows.
#pragma once

#include "dem/analysis.h"
#include "dem/forces.h"
#include "dem/neighbour_list.h"
#include "dem/particles.h"
#include "dem/settings.h"

#include <functional>
#include <string>
#include <vector>

namespace softcrystal
{
  struct DemRow
  {
    double time_s = 0, strain = 0, stress_kPa = 0, stress_micro_kPa = 0;
    double kinetic_J = 0, elastic_J = 0, dissipated_J = 0, work_J = 0;
    double pair_fraction = 0, dt_s = 0;
    double zeta_small_mean = 0, zeta_large_mean = 0; ///< set by the observer (structure.h)
    bool   loading = true;
  };

  /// The mechanical system: particles, walls, neighbour list, forces, and
  /// the energy book-keeping.  One velocity-Verlet step at a time.
  class DemSystem
  {
  public:
    DemSystem(Particles particles, Domain walls, LawSet laws, const ForceSettings &forces,
              double skin);

    /// Sets the driven wall's speed along its inward normal [mm/s].
    void set_wall_speed(double speed);
    /// One step of length dt [s]; returns the force pass summary.
    const ForceSummary &step(double dt);
    /// Re-evaluates forces without advancing anything; energy and stress.
    const ForceSummary &measure();
    /// Forces (and energy, if asked) after the positions changed outside
    /// step(): rebuilds the neighbour list when needed (minimisers).
    const ForceSummary &relax_forces(bool with_energy = false);
    /// Moves the driven wall along its inward normal by `distance` [mm]
    /// (a periodic y: shortens the period, domain.h).
    void move_driven_wall(double distance);
    /// Deforms a periodic domain homogeneously (Domain::deform), e.g. to
    /// the strain state of another crystal; the load path's displacement is
    /// not changed.  Forces are stale until the next pass.
    void deform_periodic(double scale_x, double scale_y);

    /// Current state as a row (measure() first for energy and stress);
    /// throws NumericalError if a particle's position is not finite.
    DemRow row(double initial_gap) const;

    double        kinetic_energy() const; ///< N mm
    double        elastic_energy() const { return summary_.elastic_energy; }
    double        work() const { return work_; }             ///< N mm
    double        dissipated() const { return dissipated_; } ///< N mm
    double        time() const { return time_; }
    double        wall_displacement() const { return displacement_; }
    double        pair_fraction() const; ///< analysis.h, from the positions
    Configuration configuration() const;
    /// Micromechanical stress, compressive positive [MPa]: xx, yy, xy.
    std::array<double, 3> micro_stress() const;
    /// Normal force on the driven wall [N].
    double driven_wall_force() const;
    /// The next adaptive step: safety * critical step of the current contacts.
    double critical_step() const;

    Particles           &particles() { return particles_; }
    const Particles     &particles() const { return particles_; }
    const Domain        &walls() const { return walls_; }
    const NeighbourList &neighbours() const { return list_; }
    const ForceField    &forces() const { return forces_; }
    const ForceSummary  &summary() const { return summary_; }
    double               thickness = 9;

  private:
    double external_power() const;
    /// Refuses a period too short for the minimum-image rule (domain.h).
    void validate_period() const;

    Particles     particles_;
    Domain        walls_;
    NeighbourList list_;
    ForceField    forces_;
    ForceSummary  summary_;
    bool          rotation_;
    double        time_ = 0, displacement_ = 0, speed_ = 0;
    double        work_ = 0, dissipated_ = 0;
  };

  /// Callbacks of a run: rows of stress_strain.csv and labelled snapshots.
  struct DemObserver
  {
    std::function<void(DemRow &, const DemSystem &)>            row;
    std::function<void(const std::string &, const DemSystem &)> snapshot;
    std::function<void(const DemRow &, double fraction_done)>   progress;
  };

  struct DemRunStats
  {
    long   steps        = 0;
    double wall_seconds = 0, force_seconds = 0, neighbour_seconds = 0, output_seconds = 0;
    long   neighbour_builds = 0;
    double min_dt = INFINITY, max_dt = 0;
  };

  /// The whole load (and unload) cycle of a scene.
  DemRunStats run_compression(DemSystem &system, const LoadingSettings &loading,
                              const DemSettings &settings, const DemObserver &observer);

  /// Builds the system of a crystal (particles, box walls, laws, forces).
  DemSystem make_dem_system(const Crystal &crystal, const std::array<double, 2> &density,
                            const LawSet &laws, const ContactSettings &contact,
                            const DemSettings &settings);

  /// Runs exactly `steps` steps of fixed dt with the wall moving at `speed`
  /// and no output; returns particle-steps per second.
  double run_fixed_steps(DemSystem &system, long steps, double dt, double speed);
} // namespace softcrystal
