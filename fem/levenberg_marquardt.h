// The Newton step of a tangent shifted by mu diag(K) (Levenberg-Marquardt),
// for problems whose tangent turns indefinite (the FE crystal past a
// buckling-like instability, where the plain step climbs to a saddle or
// throws a disk across its neighbours).  mu grows (x 4) while the line
// search cuts the step, x 10 while the step is no descent direction (at
// most max_increases times), and falls (/ 4, to 0) while full steps are
// taken, so Newton ends quadratic and the equilibrium (the residual) is
// untouched: only the path to it.
#pragma once

#include "fem/fe_bodies.h"

#include <algorithm>
#include <map>
#include <utility>

namespace softcrystal
{
  class LevenbergMarquardtStep
  {
  public:
    LevenbergMarquardtStep(const double first_shift, const unsigned max_increases)
      : first_shift_(first_shift)
      , max_increases_(max_increases)
    {
    }

    /// A new Newton solve starts unshifted.
    void reset() { shift_ = 0; }

    /// du and the slope -(r . du) from the system's assembled K and r.
    std::pair<dealii::Vector<double>, double> operator()(FeBodies    &system,
                                                         const double previous_alpha)
    {
      if (previous_alpha < 1)
        shift_ = std::max(first_shift_, 4 * shift_);
      else
        shift_ = shift_ > 4 * first_shift_ ? shift_ / 4 : 0.0;
      std::map<dealii::types::global_dof_index, double> diagonal;
      double                                            applied = 0;
      for (unsigned attempt = 0;; ++attempt)
        {
          if (shift_ != applied)
            {
              if (diagonal.empty())
                for (const auto i : system.owned)
                  diagonal[i] = std::abs(system.matrix.diag_element(i));
              for (const auto &[i, d] : diagonal)
                system.matrix.add(i, i, (shift_ - applied) * d);
              system.matrix.compress(dealii::VectorOperation::add);
              applied = shift_;
            }
          const std::pair<dealii::Vector<double>, double> step = system.newton_step();
          if (step.second < 0 || attempt == max_increases_)
            return step;
          shift_ = std::max(first_shift_, 10 * shift_);
        }
    }

  private:
    const double   first_shift_;
    const unsigned max_increases_;
    double         shift_ = 0; ///< mu of the current Newton solve
  };
} // namespace softcrystal
