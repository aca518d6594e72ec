// FIRE 2.0 and L-BFGS minimisation of the contact energy (see minimiser.h).
#include "dem/minimiser.h"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    /// The force below which an unloaded crystal counts as relaxed: the
    /// softest law's force at an overlap of 1e-4 of the smallest radius.
    /// Without it, a crystal whose contacts are all opening (zero strain)
    /// never meets a criterion relative to its vanishing contact forces.
    double force_floor(const DemSystem &system)
    {
      const double rmin  = system.particles().smallest_radius();
      double       floor = INFINITY;
      for (const auto &law : system.forces().laws().laws)
        floor = std::min(floor, law.force(1e-4 * rmin));
      return floor;
    }

    /// max |F_i| / max(mean contact normal force, force floor).
    double residual_of(const DemSystem &system, const double floor)
    {
      const Particles    &p       = system.particles();
      const ForceSummary &s       = system.summary();
      double              largest = 0;
      for (std::size_t i = 0; i < p.size(); ++i)
        largest = std::max(largest, std::hypot(p.fx[i], p.fy[i]));
      const double mean = s.contacts > 0 ? s.normal_force_sum / s.contacts : 0;
      return largest / std::max(mean, floor);
    }

    /// Fictitious masses ~ contact stiffness (tau = 1 s), floored at 1e-3
    /// of the median so that particles without contacts stay well behaved;
    /// or the real masses.
    void choose_masses(DemSystem &system, const std::vector<double> &real_masses,
                       const bool preconditioned)
    {
      Particles &p = system.particles();
      if (!preconditioned)
        {
          p.set_masses(real_masses);
          return;
        }
      std::vector<double> k = system.forces().contact_stiffness();
      std::vector<double> positive;
      for (const double v : k)
        if (v > 0)
          positive.push_back(v);
      double floor = 1;
      if (!positive.empty())
        {
          std::nth_element(positive.begin(), positive.begin() + positive.size() / 2,
                           positive.end());
          floor = 1e-3 * positive[positive.size() / 2];
        }
      for (auto &v : k)
        v = std::max(v, floor);
      p.set_masses(k);
    }

    /// Energy changes below this are round-off in a sum of many contact
    /// energies: they neither accept nor reject a step.
    double round_off(const double energy) { return 1e-12 * std::abs(energy) + 1e-300; }

    MinimiserResult fire(DemSystem &system, const MinimiserSettings &s,
                         const std::function<void(double)> &on_accept)
    {
      Particles        &p = system.particles();
      const std::size_t n = p.size();
      std::fill(p.vx.begin(), p.vx.end(), 0.0);
      std::fill(p.vy.begin(), p.vy.end(), 0.0);
      system.measure();
      const double    critical = system.critical_step();
      const double    dt_max = s.dt_max * critical, dt_min = s.dt_min * critical;
      double          dt = s.dt_start * critical, alpha = s.alpha_start;
      long            positive = 0, negative = 0;
      MinimiserResult result;
      const double    floor      = force_floor(system);
      result.residual            = residual_of(system, floor);
      double              energy = system.summary().elastic_energy;
      std::vector<double> x_before(n), y_before(n);
      const auto          uphill = [&](long it) {
        positive = 0;
        if (it >= s.n_delay)
          {
            if (dt * s.f_dec >= dt_min)
              dt *= s.f_dec;
            alpha = s.alpha_start;
          }
      };
      for (long it = 0; it < s.max_iterations; ++it)
        {
          if (result.residual < s.tolerance)
            {
              result.converged = true;
              break;
            }
          double power = 0;
          for (std::size_t i = 0; i < n; ++i)
            power += p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i];
          if (power > 0)
            {
              negative = 0;
              if (++positive > s.n_delay)
                {
                  dt    = std::min(dt * s.f_inc, dt_max);
                  alpha = alpha * s.f_alpha;
                }
            }
          else
            {
              if (++negative > s.max_uphill)
                {
                  result.stalled = true;
                  break;
                }
              uphill(it);
              // Half a step back along the uphill velocity, then stop.
              if (power != 0)
                {
                  x_before = p.x;
                  y_before = p.y;
                  for (std::size_t i = 0; i < n; ++i)
                    {
                      p.x[i] -= 0.5 * dt * p.vx[i];
                      p.y[i] -= 0.5 * dt * p.vy[i];
                    }
                  system.relax_forces(true);
                  if (system.summary().elastic_energy > energy + round_off(energy))
                    {
                      p.x = x_before; // the half step back went uphill: keep the point
                      p.y = y_before;
                      system.relax_forces(true);
                    }
                  energy = std::min(energy, system.summary().elastic_energy);
                }
              std::fill(p.vx.begin(), p.vx.end(), 0.0);
              std::fill(p.vy.begin(), p.vy.end(), 0.0);
            }
          // Semi-implicit Euler with FIRE mixing.
          double vnorm2 = 0, fnorm2 = 0;
          for (std::size_t i = 0; i < n; ++i)
            {
              p.vx[i] += dt * p.fx[i] * p.inv_mass[i];
              p.vy[i] += dt * p.fy[i] * p.inv_mass[i];
              vnorm2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i];
              fnorm2 += p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i];
            }
          if (fnorm2 > 0)
            {
              const double scale = alpha * std::sqrt(vnorm2 / fnorm2);
              for (std::size_t i = 0; i < n; ++i)
                {
                  p.vx[i] = (1 - alpha) * p.vx[i] + scale * p.fx[i];
                  p.vy[i] = (1 - alpha) * p.vy[i] + scale * p.fy[i];
                }
            }
          x_before = p.x;
          y_before = p.y;
          for (std::size_t i = 0; i < n; ++i)
            {
              p.x[i] += dt * p.vx[i];
              p.y[i] += dt * p.vy[i];
            }
          // The energy comes with the forces (one pow per contact): a step
          // that raises it is rejected, so accepted steps never go uphill.
          system.relax_forces(true);
          ++result.iterations;
          const double trial = system.summary().elastic_energy;
          if (trial > energy + round_off(energy))
            {
              p.x = x_before;
              p.y = y_before;
              std::fill(p.vx.begin(), p.vx.end(), 0.0);
              std::fill(p.vy.begin(), p.vy.end(), 0.0);
              uphill(it);
              system.relax_forces(true);
              if (++negative > s.max_uphill)
                {
                  result.stalled = true;
                  break;
                }
            }
          else
            {
              energy = trial;
              if (on_accept)
                on_accept(energy);
            }
          result.residual = residual_of(system, floor);
        }
      if (result.residual < s.tolerance)
        result.converged = true;
      std::fill(p.vx.begin(), p.vx.end(), 0.0);
      std::fill(p.vy.begin(), p.vy.end(), 0.0);
      system.measure();
      return result;
    }

    struct LbfgsData
    {
      DemSystem  *system;
      double      floor, tolerance;
      nlopt::opt *opt         = nullptr;
      long        evaluations = 0;
    };

    double energy_and_gradient(const std::vector<double> &x, std::vector<double> &grad, void *raw)
    {
      auto      &data = *static_cast<LbfgsData *>(raw);
      Particles &p    = data.system->particles();
      for (std::size_t i = 0; i < p.size(); ++i)
        {
          p.x[i] = x[2 * i];
          p.y[i] = x[2 * i + 1];
        }
      const ForceSummary &s = data.system->relax_forces(true);
      ++data.evaluations;
      if (!grad.empty())
        for (std::size_t i = 0; i < p.size(); ++i)
          {
            grad[2 * i]     = -p.fx[i];
            grad[2 * i + 1] = -p.fy[i];
          }
      // NLopt stops on energy changes only: stop it on the force criterion.
      if (data.opt != nullptr && residual_of(*data.system, data.floor) < data.tolerance)
        data.opt->force_stop();
      return s.elastic_energy;
    }

    MinimiserResult lbfgs(DemSystem &system, const MinimiserSettings &s)
    {
      Particles      &p = system.particles();
      const auto      n = p.size();
      MinimiserResult result;
      system.measure();
      const double floor = force_floor(system);
      LbfgsData    data{&system, floor, s.tolerance};
      result.residual = residual_of(system, floor);
      // NLopt stops on energy changes, not forces: restart until the force
      // criterion holds or the budget is spent.
      for (int restart = 0;
           restart < 20 && result.residual >= s.tolerance && data.evaluations < s.max_iterations;
           ++restart)
        {
          std::vector<double> x(2 * n);
          for (std::size_t i = 0; i < n; ++i)
            {
              x[2 * i]     = p.x[i];
              x[2 * i + 1] = p.y[i];
            }
          nlopt::opt opt(nlopt::LD_LBFGS, 2 * n);
          opt.set_min_objective(energy_and_gradient, &data);
          data.opt = &opt;
          opt.set_vector_storage(10); // NLopt's heuristic picks far more, at O(M n) a step
          opt.set_ftol_rel(1e-16);
          opt.set_xtol_rel(1e-16);
          opt.set_maxeval(static_cast<int>(s.max_iterations - data.evaluations));
          double value = 0;
          try
            {
              opt.optimize(x, value);
            }
          catch (const nlopt::roundoff_limited &)
            {
            }
          catch (const nlopt::forced_stop &)
            {
            }
          catch (const std::runtime_error &)
            {
              // NLopt's generic failure: keep the best point so far.
            }
          data.opt = nullptr;
          std::vector<double> no_gradient;
          energy_and_gradient(x, no_gradient, &data); // leave the system at x
          system.measure();
          result.residual = residual_of(system, floor);
        }
      result.iterations = data.evaluations;
      result.converged  = result.residual < s.tolerance;
      if (!result.converged && result.iterations < s.max_iterations)
        {
          // The energy-based line search has hit round-off (near 1e-8 of the
          // forces): polish with force-driven FIRE on the remaining budget.
          MinimiserSettings rest       = s;
          rest.max_iterations          = s.max_iterations - result.iterations;
          const MinimiserResult polish = fire(system, rest, {});
          result.iterations += polish.iterations;
          result.residual  = polish.residual;
          result.converged = polish.converged;
          result.stalled   = polish.stalled;
        }
      return result;
    }
  } // namespace

  MinimiserResult minimise(DemSystem &system, const MinimiserSettings &settings,
                           const std::function<void(double)> &on_accept)
  {
    return settings.method == MinimiserMethod::fire ? fire(system, settings, on_accept)
                                                    : lbfgs(system, settings);
  }

  DemSystem make_em_system(const Crystal &crystal, const std::array<double, 2> &density,
                           const LawSet &laws, const double skin)
  {
    ForceSettings forces;
    forces.friction = 0;
    DemSystem system(Particles::from_crystal(crystal, density), Domain::of(crystal), laws, forces,
                     skin);
    system.thickness = crystal.thickness;
    return system;
  }

  namespace
  {
    /// What to try when an increment does not converge: the budget ran
    /// out, or the method found no descent.
    std::string advice(const MinimiserResult &r, const MinimiserSettings &settings)
    {
      if (!r.stalled)
        return "raise Minimiser/max iterations or set ";
      const std::string no_descent =
          std::to_string(settings.max_uphill) + " steps in a row without descent; try ";
      if (settings.method == MinimiserMethod::fire)
        return "FIRE stopped after " + no_descent +
               "Minimiser/method = lbfgs or a smaller Minimiser/increment, or set ";
      return "L-BFGS stopped short and its FIRE polish after " + no_descent +
             "a smaller Minimiser/increment, or set ";
    }
  } // namespace

  EmRunStats run_quasi_static(DemSystem &system, const LoadingSettings &loading,
                              const MinimiserSettings &settings, const EmObserver &observer)
  {
    if (!(settings.increment > 0) || !(settings.tolerance > 0) || settings.max_iterations < 1)
      throw InputError("Minimiser", "increment, tolerance or max iterations",
                       "increment > 0, tolerance > 0, max iterations >= 1");
    const auto                start       = std::chrono::steady_clock::now();
    const double              gap0        = system.walls().gap();
    const std::vector<double> real_masses = system.particles().mass;
    const int        steps = static_cast<int>(loading.path().increments(settings.increment));
    const double     step  = loading.max_strain * gap0 / steps;
    EmRunStats       stats;
    SnapshotSchedule snapshots(loading.path(), 1e-9);
    const int        total = loading.unload ? 2 * steps : steps;

    const auto relax_and_report = [&](int done, bool loading_phase) {
      system.measure();
      choose_masses(system, real_masses, settings.preconditioned);
      const MinimiserResult r = minimise(system, settings);
      ++stats.increments;
      stats.iterations += r.iterations;
      DemRow dem = system.row(gap0);
      EmRow  row;
      row.strain           = dem.strain;
      row.stress_kPa       = dem.stress_kPa;
      row.stress_micro_kPa = dem.stress_micro_kPa;
      row.energy_J         = dem.elastic_J;
      row.iterations       = r.iterations;
      row.residual         = r.residual;
      row.converged        = r.converged;
      row.loading          = loading_phase;
      if (!r.converged)
        {
          ++stats.unconverged;
          if (!settings.continue_unconverged)
            {
              if (observer.row)
                observer.row(row, system);
              std::ostringstream out;
              out << "minimisation did not converge at strain " << row.strain << ": residual "
                  << r.residual << " after " << r.iterations << " iterations (tolerance "
                  << settings.tolerance << "); " << advice(r, settings)
                  << "continue unconverged = true";
              throw NumericalError(out.str());
            }
        }
      if (observer.row)
        observer.row(row, system);
      if (observer.progress)
        observer.progress(static_cast<double>(done) / total, row);
      return row;
    };

    system.set_wall_speed(0);
    relax_and_report(0, true);
    if (observer.snapshot)
      observer.snapshot("initial", system);
    int done = 0;
    for (const bool loading_phase : {true, false})
      {
        if (!loading_phase && !loading.unload)
          break;
        for (int k = 1; k <= steps; ++k)
          {
            system.move_driven_wall(loading_phase ? step : -step);
            if (!loading_phase && k == steps)
              system.move_driven_wall(-system.wall_displacement()); // land on 0 exactly
            const EmRow row = relax_and_report(++done, loading_phase);
            if (loading_phase)
              if (const std::string label = snapshots.due(row.strain);
                  !label.empty() && observer.snapshot)
                observer.snapshot(label, system);
          }
      }
    if (loading.unload && observer.snapshot)
      observer.snapshot("unloaded", system);
    system.particles().set_masses(real_masses);
    stats.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return stats;
  }
} // namespace softcrystal
