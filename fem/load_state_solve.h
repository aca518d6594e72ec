// The augmented-Lagrangian solve of one load state, shared by the FE
// problems: Newton (newton.h, energy line search) at fixed multipliers,
// then the problem's settle test, which either accepts the state or
// updates the multipliers (Uzawa, contact_set.h) for the next solve, at
// most `max_outer` times.  The state is the last Newton solve's, measured
// with the multipliers it was solved with.
#pragma once

#include "fem/newton.h"

#include <string>

namespace softcrystal
{
  template <typename Evaluation>
  struct LoadStateReport
  {
    bool        settled           = false;
    unsigned    newton_iterations = 0;
    unsigned    outer_iterations  = 0;
    std::string reason; ///< why it did not settle
    Evaluation  state;  ///< the last converged Newton solve's
  };

  /// newton() returns a NewtonReport<Evaluation>; settle(state) returns
  /// true when the state is settled, else it has updated the multipliers.
  /// `what` names what did not settle in the failure message.
  template <typename Evaluation, typename Newton, typename Settle>
  LoadStateReport<Evaluation> solve_load_state(const unsigned max_outer, const std::string &what,
                                               Newton &&newton, Settle &&settle)
  {
    LoadStateReport<Evaluation> report;
    for (unsigned k = 0; k < max_outer; ++k)
      {
        const NewtonReport<Evaluation> solve = newton();
        report.newton_iterations += solve.iterations;
        if (!solve.converged)
          {
            report.reason = solve.reason;
            return report;
          }
        ++report.outer_iterations;
        report.state = solve.state;
        if (settle(report.state))
          {
            report.settled = true;
            return report;
          }
      }
    report.reason = what + " did not settle in " + std::to_string(max_outer) + " outer iterations";
    return report;
  }
} // namespace softcrystal
