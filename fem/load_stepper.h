// Adaptive sub-stepping of a controlled load (the contact cell's cut-line
// displacement, the FE crystal's top wall) between the levels a problem
// reports, written once for the FE problems.
//
// From the current level towards `target` the stepper tries sub-steps of
// length h (at first half the spacing between reported levels): a
// converged sub-step is kept, and h grows by `growth` (up to the spacing)
// when the problem calls it cheap; a failed one restores the problem's
// checkpoint and halves h; below spacing / 2^max_cuts the run fails with
// the problem's message and the last good state in place.  The last
// converged sub-step's change of the solution, du_n over dload_n, is the
// history a predictor extrapolates: u_pred = u + scale (dload / dload_n) du_n.
//
// The problem (a template policy) provides
//   Checkpoint checkpoint();                   // its state, with a member `solution`
//   SubStep    try_substep(next, increment, saved);
//   void       undo_substep(const Checkpoint &); // after a failed one
//   const dealii::Vector<double> &solution() const;
//   std::string failure(from, to, reason);     // the one-line error
#pragma once

#include <deal.II/lac/vector.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace softcrystal
{
  /// What one sub-step attempt gave.
  struct SubStep
  {
    bool        converged = false;
    bool        cheap     = false; ///< few Newton iterations: the next may be longer
    std::string reason;            ///< why it failed
  };

  /// A contact cell's sub-step attempt towards a reported level (a point
  /// with newton_iterations and substeps): a failed attempt's iterations
  /// count towards the level's; a converged one becomes the level's state,
  /// cheap when it took at most 6 Newton iterations per sub-step.
  template <typename Point>
  SubStep record_attempt(Point &level, Point attempt, const bool converged,
                         const std::string &reason)
  {
    if (!converged)
      {
        level.newton_iterations += attempt.newton_iterations;
        return {false, false, reason};
      }
    attempt.newton_iterations += level.newton_iterations;
    attempt.substeps = level.substeps + 1;
    level            = attempt;
    return {true, attempt.newton_iterations <= 6 * attempt.substeps, ""};
  }

  class LoadStepper
  {
  public:
    /// Sub-step growth after a cheap one.
    static constexpr double growth = 1.5;

    LoadStepper(const double spacing, const unsigned max_cuts)
      : spacing_(spacing)
      , smallest_(spacing / std::pow(2.0, max_cuts))
      , step_(0.5 * spacing) // the first contact is the hardest step
    {
    }

    double position() const { return position_; }
    double step() const { return step_; }
    double smallest() const { return smallest_; }
    bool   started() const { return last_increment_ != 0; }

    /// u + scale (next - position) / last increment x the last sub-step's du.
    void extrapolate(dealii::Vector<double> &u, const double next, const double scale = 1) const
    {
      u.add(scale * ((next - position_) / last_increment_), motion_);
    }

    template <typename Problem>
    std::string advance_to(const double target, Problem &problem)
    {
      while (std::abs(target - position_) > 1e-12 * spacing_)
        {
          const double  direction = target > position_ ? 1.0 : -1.0;
          const double  increment = direction * std::min(step_, std::abs(target - position_));
          const double  next      = position_ + increment;
          const auto    saved     = problem.checkpoint();
          const SubStep outcome   = problem.try_substep(next, increment, saved);
          if (outcome.converged)
            {
              motion_ = problem.solution();
              motion_ -= saved.solution;
              last_increment_ = increment;
              position_       = next;
              if (outcome.cheap)
                step_ = std::min(spacing_, growth * step_);
              continue;
            }
          problem.undo_substep(saved);
          step_ *= 0.5;
          if (step_ < smallest_)
            return problem.failure(position_, next, outcome.reason);
        }
      position_ = target; // no round-off drift between reported levels
      return "";
    }

  private:
    const double           spacing_, smallest_;
    double                 step_;
    double                 position_ = 0, last_increment_ = 0;
    dealii::Vector<double> motion_;
  };
} // namespace softcrystal
