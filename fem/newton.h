// Newton-Raphson with an energy line search, shared by the FE problems.
//
// At u the caller's assemble(u, with_matrix) returns an Evaluation (valid,
// error, potential(), residual_norm) and leaves -dPi/du and the tangent in
// its system; solve(previous_alpha) returns the Newton update du (the whole
// vector on every rank) and the slope dPi/dalpha = -(rhs . du); it is told
// the step length the line search took last time (1 at the first step).  The step length
// alpha is halved (at most 10 times) until the potential decreases by the
// Armijo condition, or the residual norm decreases while the potential
// stays within its rounding noise: near convergence the potential no
// longer resolves the change.  A solve may be told to give up when its
// residual has not reached a new low for `stall_iterations` iterations:
// about a converged state (the FE crystal's relaxation solves) a solve
// that creeps at a constant residual, the potential falling by the same
// tiny amount each step, is a nearly free mode drifting, and its thirty
// iterations buy nothing the caller keeps.  SOFTCRYSTAL_TRACE_NEWTON=1 in
// the environment prints every iteration (residual, step length,
// potential) to stderr: the first thing to read when a solve stalls.
#pragma once

#include "common/errors.h"

#include <deal.II/base/mpi.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

namespace softcrystal
{
  template <typename Evaluation>
  struct NewtonReport
  {
    bool        converged  = false;
    unsigned    iterations = 0;
    std::string reason;
    Evaluation  state; ///< at the returned solution
  };

  /// The relative rounding noise of a potential summed over ~1e5 cells
  /// (sqrt(N) x machine epsilon ~ 1e-13), with a margin.
  constexpr double potential_noise = 1e-10;

  /// Whether SOFTCRYSTAL_TRACE_NEWTON asks for traces and this is the rank
  /// that prints them (rank 0 of MPI_COMM_WORLD, or the only process).
  inline bool trace_newton()
  {
    static const bool trace = [] {
      if (!std::getenv("SOFTCRYSTAL_TRACE_NEWTON"))
        return false;
      return !dealii::Utilities::MPI::job_supports_mpi() ||
             dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    }();
    return trace;
  }

  /// An assembled state whose potential or residual is not finite is
  /// invalid (the line search then cuts the step; never NaN onwards).
  template <typename Evaluation>
  Evaluation refuse_non_finite(Evaluation e)
  {
    if (e.valid && (!std::isfinite(e.potential()) || !std::isfinite(e.residual_norm)))
      {
        e.valid = false;
        e.error = "non-finite energy or residual";
      }
    return e;
  }

  /// When a Newton solve stops.
  struct NewtonControl
  {
    double   tolerance      = 0; ///< converged at |residual| <= this
    unsigned max_iterations = 0;
    unsigned stall_iterations =
        0; ///< given up after this many iterations without a new lowest residual (0: never)
  };

  template <typename Evaluation, typename Assemble, typename Solve>
  NewtonReport<Evaluation> newton_with_line_search(dealii::Vector<double> &solution,
                                                   const NewtonControl    &control,
                                                   Assemble &&assemble, Solve &&solve)
  {
    const double             tolerance      = control.tolerance;
    const unsigned           max_iterations = control.max_iterations;
    NewtonReport<Evaluation> report;
    Evaluation               current        = assemble(solution, true);
    double                   previous_alpha = 1;
    double                   lowest         = current.residual_norm;
    unsigned                 lowest_at      = 0;
    for (;;)
      {
        if (!current.valid)
          {
            report.reason = current.error;
            return report;
          }
        if (current.residual_norm <= tolerance)
          {
            report.converged = true;
            report.state     = current;
            return report;
          }
        const auto where = [&] {
          return " iterations (residual " + short_string(current.residual_norm) +
                 " N/mm, tolerance " + short_string(tolerance) + ")";
        };
        if (report.iterations == max_iterations)
          {
            report.reason =
                "Newton did not converge in " + std::to_string(max_iterations) + where();
            return report;
          }
        if (current.residual_norm < lowest)
          {
            lowest    = current.residual_norm;
            lowest_at = report.iterations;
          }
        if (control.stall_iterations > 0 &&
            report.iterations - lowest_at >= control.stall_iterations)
          {
            report.reason = "Newton stalled: no lower residual in " +
                            std::to_string(control.stall_iterations) + where();
            return report;
          }
        ++report.iterations;
        const std::pair<dealii::Vector<double>, double> update    = solve(previous_alpha);
        const dealii::Vector<double>                   &step      = update.first;
        const double                                    slope     = update.second;
        const double                                    potential = current.potential();
        const double                                    residual  = current.residual_norm;
        const dealii::Vector<double>                    start     = solution;
        double                                          alpha     = 1;
        Evaluation                                      trial;
        // The full step is tried with the tangent (it is usually taken);
        // shorter ones with the residual only, the taken one re-assembled.
        for (unsigned halving = 0;; ++halving)
          {
            solution = start;
            solution.add(alpha, step);
            trial = assemble(solution, halving == 0);
            // The residual test may accept a step only where the potential
            // no longer resolves it (a change below its rounding noise):
            // a step that raises the potential and lowers the residual,
            // alternating with one that does the opposite, is a 2-cycle
            // about a kink of the contact set that never converges.
            const double noise = potential_noise * std::abs(potential);
            const bool   decrease =
                trial.valid &&
                (trial.potential() <= potential + 1e-4 * alpha * std::min(slope, 0.0) ||
                 (trial.residual_norm <= (1 - 1e-4 * alpha) * residual &&
                  trial.potential() <= potential + noise));
            if (decrease || halving == 10)
              break;
            alpha *= 0.5;
          }
        if (alpha < 1 && trial.valid)
          trial = assemble(solution, true);
        if (!trial.valid)
          {
            report.reason = trial.error;
            solution      = start;
            return report;
          }
        if (trace_newton())
          std::fprintf(stderr, "newton %u: residual %.3e -> %.3e alpha %g potential %.9e\n",
                       report.iterations, residual, trial.residual_norm, alpha, trial.potential());
        current        = trial;
        previous_alpha = alpha;
      }
  }

  template <typename Evaluation, typename Assemble, typename Solve>
  NewtonReport<Evaluation>
  newton_with_line_search(dealii::Vector<double> &solution, const double tolerance,
                          const unsigned max_iterations, Assemble &&assemble, Solve &&solve)
  {
    return newton_with_line_search<Evaluation>(solution, NewtonControl{tolerance, max_iterations},
                                               std::forward<Assemble>(assemble),
                                               std::forward<Solve>(solve));
  }
} // namespace softcrystal
