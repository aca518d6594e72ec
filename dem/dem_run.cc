// The DEM run (see dem_run.h).
#include "dem/dem_run.h"

#include "dem/analysis.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    using Clock = std::chrono::steady_clock;
    double seconds_since(const Clock::time_point start)
    {
      return std::chrono::duration<double>(Clock::now() - start).count();
    }

    /// The laws for a trajectory (the DEM's, and the minimiser's steps):
    /// the multi-contact model's warm start follows it.
    LawSet along_a_trajectory(LawSet laws)
    {
      laws.multi_contact.extrapolate = true;
      return laws;
    }
  } // namespace

  DemSystem::DemSystem(Particles particles, Domain walls, LawSet laws, const ForceSettings &forces,
                       const double skin)
    : particles_(std::move(particles))
    , walls_(walls)
    , list_(skin, laws.multi_contact.enabled ? laws.multi_contact.sight() : 0.0)
    , forces_(along_a_trajectory(std::move(laws)), forces, particles_)
    , rotation_(forces.friction > 0 && forces.tangential_ratio > 0)
  {
    validate_period();
    list_.build(particles_, walls_.periodic);
    summary_ = forces_.compute(particles_, list_, walls_, 0, true);
  }

  void DemSystem::set_wall_speed(const double speed)
  {
    speed_ = speed;
    if (walls_.driven < 0)
      return; // the periodic height shrinks at `speed` (step)
    Wall &wall = walls_.walls[walls_.driven];
    wall.vx    = speed * wall.nx;
    wall.vy    = speed * wall.ny;
  }

  double DemSystem::external_power() const
  {
    // Power the walls deliver to the particles: -(force on wall) . v_wall,
    // and that of gravity (tests only).
    // A periodic height shrinking at speed strains every contact at
    // speed / Ly: its power is sum_c d_y f_y speed / Ly.
    double power = summary_.body_power;
    for (std::size_t w = 0; w < walls_.walls.size(); ++w)
      power -= summary_.wall_force_x[w] * walls_.walls[w].vx +
               summary_.wall_force_y[w] * walls_.walls[w].vy;
    if (walls_.driven < 0)
      power += summary_.stress_sum[1] * speed_ / walls_.periodic.ly;
    return power;
  }

  const ForceSummary &DemSystem::step(const double dt)
  {
    const double      power_before   = external_power();
    const double      damping_before = summary_.damping_power;
    Particles        &p              = particles_;
    const std::size_t n              = p.size();
    const double      half           = 0.5 * dt;
    for (std::size_t i = 0; i < n; ++i)
      {
        p.vx[i] += half * p.fx[i] * p.inv_mass[i];
        p.vy[i] += half * p.fy[i] * p.inv_mass[i];
        p.x[i] += dt * p.vx[i];
        p.y[i] += dt * p.vy[i];
      }
    if (rotation_)
      for (std::size_t i = 0; i < n; ++i)
        p.omega[i] += half * p.torque[i] * p.inv_inertia[i];
    if (walls_.driven >= 0)
      {
        Wall &wall = walls_.walls[walls_.driven];
        wall.px += dt * wall.vx;
        wall.py += dt * wall.vy;
      }
    else
      walls_.compress(dt * speed_, p.y);
    displacement_ += dt * speed_;
    if (list_.needs_rebuild(p))
      list_.build(p, walls_.periodic);
    summary_ = forces_.compute(p, list_, walls_, dt, false);
    for (std::size_t i = 0; i < n; ++i)
      {
        p.vx[i] += half * p.fx[i] * p.inv_mass[i];
        p.vy[i] += half * p.fy[i] * p.inv_mass[i];
      }
    if (rotation_)
      for (std::size_t i = 0; i < n; ++i)
        p.omega[i] += half * p.torque[i] * p.inv_inertia[i];
    time_ += dt;
    work_ += half * (power_before + external_power());
    dissipated_ += half * (damping_before + summary_.damping_power) + summary_.slip_dissipation;
    return summary_;
  }

  const ForceSummary &DemSystem::measure() { return relax_forces(true); }

  const ForceSummary &DemSystem::relax_forces(const bool with_energy)
  {
    if (list_.needs_rebuild(particles_))
      list_.build(particles_, walls_.periodic);
    summary_ = forces_.compute(particles_, list_, walls_, 0, with_energy);
    return summary_;
  }

  void DemSystem::move_driven_wall(const double distance)
  {
    walls_.compress(distance, particles_.y);
    displacement_ += distance;
  }

  void DemSystem::deform_periodic(const double scale_x, const double scale_y)
  {
    walls_.deform(scale_x, scale_y, particles_.x, particles_.y);
    validate_period();
  }

  void DemSystem::validate_period() const
  {
    if (walls_.periodic.any()) // the largest reach: two of the largest disks and the skin
      walls_.validate_periodic(2 * particles_.largest_radius() + list_.skin());
  }

  double DemSystem::kinetic_energy() const
  {
    const Particles &p = particles_;
    double           k = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        k += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
        if (rotation_)
          k += 0.5 * p.omega[i] * p.omega[i] / p.inv_inertia[i];
      }
    return k;
  }

  Configuration DemSystem::configuration() const
  {
    return {particles_.x, particles_.y, particles_.radius, particles_.species, walls_.periodic};
  }

  double DemSystem::pair_fraction() const { return softcrystal::pair_fraction(configuration()); }

  std::array<double, 3> DemSystem::micro_stress() const
  {
    const double area = walls_.gap() * walls_.width() * thickness;
    return {summary_.stress_sum[0] / area, summary_.stress_sum[1] / area,
            summary_.stress_sum[2] / area};
  }

  double DemSystem::driven_wall_force() const
  {
    if (walls_.driven < 0) // the load on the periodic height: sigma_yy Lx t
      return summary_.stress_sum[1] / walls_.periodic.ly;
    const Wall &wall = walls_.walls[walls_.driven];
    return -(summary_.wall_force_x[walls_.driven] * wall.nx +
             summary_.wall_force_y[walls_.driven] * wall.ny);
  }

  double DemSystem::critical_step() const
  {
    return critical_time_step(summary_.max_omega, forces_.settings().damping_ratio);
  }

  DemRow DemSystem::row(const double initial_gap) const
  {
    // A particle at NaN touches nothing, so a state gone non-finite can
    // still show finite (zero) stresses: the positions are checked first.
    for (std::size_t i = 0; i < particles_.size(); ++i)
      if (!std::isfinite(particles_.x[i]) || !std::isfinite(particles_.y[i]))
        {
          std::ostringstream what;
          what << "particle " << i << " at a non-finite position (x = " << particles_.x[i]
               << ", y = " << particles_.y[i] << ") at wall displacement " << displacement_
               << " mm: the contact forces overflowed (a law too stiff for its overlaps?)";
          throw NumericalError(what.str());
        }
    // The load direction: the driven wall's normal, or y (periodic).
    const Wall wall = walls_.driven >= 0 ? walls_.walls[walls_.driven] : Wall{0, 0, 0, -1};
    const auto s    = micro_stress();
    DemRow     r;
    r.time_s     = time_;
    r.strain     = displacement_ / initial_gap;
    r.stress_kPa = 1e3 * driven_wall_force() / (walls_.width() * thickness);
    r.stress_micro_kPa =
        1e3 * (s[0] * wall.nx * wall.nx + s[1] * wall.ny * wall.ny + 2 * s[2] * wall.nx * wall.ny);
    r.kinetic_J     = 1e-3 * kinetic_energy();
    r.elastic_J     = 1e-3 * summary_.elastic_energy;
    r.dissipated_J  = 1e-3 * dissipated_;
    r.work_J        = 1e-3 * work_;
    r.pair_fraction = pair_fraction();
    r.loading       = speed_ >= 0;
    return r;
  }

  DemSystem make_dem_system(const Crystal &crystal, const std::array<double, 2> &density,
                            const LawSet &laws, const ContactSettings &contact,
                            const DemSettings &settings)
  {
    ForceSettings forces;
    forces.friction           = contact.friction;
    forces.tangential_ratio   = contact.tangential_ratio;
    forces.damping_ratio      = settings.damping_ratio;
    forces.background_damping = settings.background_damping;
    DemSystem system(Particles::from_crystal(crystal, density), Domain::of(crystal), laws, forces,
                     settings.skin * crystal.smallest_radius());
    system.thickness = crystal.thickness;
    return system;
  }

  namespace
  {
    std::string describe_contact(const ForceSummary &s)
    {
      std::ostringstream out;
      if (s.worst_j >= 0)
        out << "particles " << s.worst_i << " and " << s.worst_j;
      else
        out << "particle " << s.worst_i << " and wall " << (-1 - s.worst_j);
      return out.str();
    }

    void check_overlap(const DemSystem &system, const DemSettings &settings, double dt)
    {
      const ForceSummary &s     = system.summary();
      const double        force = system.driven_wall_force();
      if (s.worst_overlap_ratio > settings.overlap_limit || !std::isfinite(force) ||
          !std::isfinite(s.worst_overlap_ratio))
        {
          std::ostringstream out;
          out << "DEM blow-up at t = " << system.time() << " s: overlap " << s.worst_overlap_ratio
              << " of the smaller radius between " << describe_contact(s) << " exceeds the limit "
              << settings.overlap_limit << "; likely cause: time step too large (dt = " << dt
              << " s, safety = " << settings.safety << ") or a load beyond the "
              << "contact law's range";
          throw NumericalError(out.str());
        }
    }
  } // namespace

  DemRunStats run_compression(DemSystem &system, const LoadingSettings &loading,
                              const DemSettings &settings, const DemObserver &observer)
  {
    if (!(settings.time_step >= 0) || !(settings.safety > 0 && settings.safety <= 1) ||
        !(settings.max_time_step > 0) || !(settings.output_interval > 0) ||
        !(settings.max_wall_travel > 0) || !(settings.max_steps >= 1))
      throw InputError("DEM",
                       "time step, safety, max time step, output interval, max wall travel or "
                       "max steps",
                       "time step >= 0, 0 < safety <= 1, max steps >= 1, others > 0");
    DemRunStats  stats;
    const auto   start   = Clock::now();
    const double gap0    = system.walls().gap();
    const double target  = loading.max_strain * gap0;
    const double speed   = loading.wall_speed;
    const double energy0 = system.kinetic_energy() + system.elastic_energy();

    // The wall's travel per step is bounded as well as the contacts' frequency.
    const double travel_step =
        speed > 0 ? settings.max_wall_travel * system.particles().smallest_radius() / speed
                  : INFINITY;
    const auto bounded    = [&](const double step) { return std::min(step, travel_step); };
    const auto first_step = [&] {
      return bounded(settings.time_step > 0 ? settings.time_step
                                            : std::min(settings.max_time_step,
                                                       settings.safety * system.critical_step()));
    };
    // A run that would take for ever is refused before it writes anything.
    {
      const double path     = loading.unload ? 2 * target : target;
      const double estimate = path / (speed * first_step());
      if (!(speed > 0) || !(estimate <= settings.max_steps))
        {
          std::ostringstream what;
          what << "about " << short_string(estimate) << " steps (path " << path << " mm at "
               << speed << " mm/s, first step " << first_step() << " s)";
          throw InputError("DEM", what.str(),
                           "at most DEM/max steps = " + short_string(settings.max_steps) +
                               ": a faster wall, a larger time step, or a higher max steps");
        }
    }

    double     energy_scale = 1e-9;
    const auto emit_row     = [&](double dt) {
      const auto t0 = Clock::now();
      system.measure();
      DemRow r = system.row(gap0);
      r.dt_s   = dt;
      // Energy book-keeping: what the walls put in must be accounted for.
      const double stored  = system.kinetic_energy() + system.elastic_energy() - energy0;
      const double created = stored + system.dissipated() - system.work();
      // The scale is the largest energy of the run so far: near the end of
      // an unloading both the work and the stored energy return towards
      // zero, and round-off of the peak's size must not read as a blow-up.
      energy_scale =
          std::max({energy_scale, std::abs(system.work()), std::abs(stored) + system.dissipated()});
      const double scale = energy_scale;
      if (created > settings.energy_tolerance * scale && scale > 1e-6)
        {
          std::ostringstream out;
          out << "DEM blow-up at t = " << system.time() << " s: energy grows without "
              << "work input (" << 1e-3 * created << " J created, " << 100 * created / scale
              << " % of the energy scale); likely cause: time "
              << "step too large (dt = " << dt << " s, safety = " << settings.safety
              << "); largest overlap now: " << describe_contact(system.summary());
          throw NumericalError(out.str());
        }
      if (observer.row)
        observer.row(r, system);
      stats.output_seconds += seconds_since(t0);
      return r;
    };

    system.set_wall_speed(speed);
    emit_row(0);
    if (observer.snapshot)
      observer.snapshot("initial", system);
    SnapshotSchedule snapshots(loading.path(), 1e-12);
    bool             loading_phase   = true;
    double           last_row_strain = 0;
    double           dt              = first_step();
    const double     total_path      = loading.unload ? 2 * target : target;

    while (true)
      {
        const double remaining =
            loading_phase ? target - system.wall_displacement() : system.wall_displacement();
        double step_dt = dt;
        bool   last    = false;
        if (speed * step_dt >= remaining)
          {
            step_dt = std::max(remaining / speed, 0.0);
            last    = true;
          }
        if (step_dt > 0)
          {
            system.step(step_dt);
            ++stats.steps;
            stats.min_dt = std::min(stats.min_dt, step_dt);
            stats.max_dt = std::max(stats.max_dt, step_dt);
            check_overlap(system, settings, step_dt);
          }
        if (last)
          {
            // Land exactly on the turning point (no round-off drift).
            system.set_wall_speed(loading_phase ? speed : -speed);
          }
        const double strain = system.wall_displacement() / gap0;
        if (std::abs(strain - last_row_strain) >= settings.output_interval * (1 - 1e-9) || last)
          {
            emit_row(step_dt);
            last_row_strain = strain;
          }
        if (loading_phase)
          if (const std::string label = snapshots.due(strain); !label.empty() && observer.snapshot)
            {
              system.measure();
              observer.snapshot(label, system);
            }
        if (observer.progress && stats.steps % 2000 == 0)
          {
            const double done = (loading_phase ? system.wall_displacement()
                                               : 2 * target - system.wall_displacement()) /
                                total_path;
            observer.progress(system.row(gap0), done);
          }
        if (last)
          {
            if (loading_phase && loading.unload)
              {
                loading_phase = false;
                system.set_wall_speed(-speed);
              }
            else
              break;
          }
        if (settings.time_step > 0)
          dt = bounded(settings.time_step);
        else
          dt = bounded(std::min(
              {settings.max_time_step, settings.safety * system.critical_step(), 1.05 * dt}));
      }
    if (loading.unload && observer.snapshot)
      {
        system.measure();
        observer.snapshot("unloaded", system);
      }
    stats.neighbour_builds = system.neighbours().builds();
    stats.wall_seconds     = seconds_since(start);
    return stats;
  }

  double run_fixed_steps(DemSystem &system, const long steps, const double dt, const double speed)
  {
    system.set_wall_speed(speed);
    const auto start = Clock::now();
    for (long s = 0; s < steps; ++s)
      system.step(dt);
    const double seconds = seconds_since(start);
    const double force   = system.driven_wall_force();
    if (!std::isfinite(force))
      throw NumericalError("fixed-step DEM run blew up (non-finite wall force)");
    return static_cast<double>(steps) * system.particles().size() / seconds;
  }
} // namespace softcrystal
