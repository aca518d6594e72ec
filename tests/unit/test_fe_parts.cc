// The shared parts of the FE problems, on their own:
//   - the load stepper (fem/load_stepper.h) against a problem that converges
//     only for sub-steps up to a limit: it reaches every target exactly,
//     halves after a failure (and gives the checkpoint back), grows after
//     cheap sub-steps, fails with the problem's message after max_cuts
//     halvings, and its extrapolation of the last sub-step is exact for a
//     solution linear in the load;
//   - the rotation gauge (fem/rotation_gauge.h): a small rigid rotation
//     theta of a disk's rim gives theta, a translation 0;
//   - the augmented penalty's weighted energy (fem/augmented_penalty.h):
//     w Phi(x) / epsilon with and without smoothing, its derivative in the
//     gap = -w p by central differences;
//   - the contact set's covering test (fem/contact_set.h).
#include "fem/augmented_penalty.h"
#include "fem/contact_set.h"
#include "fem/load_stepper.h"
#include "fem/newton.h"
#include "fem/rotation_gauge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace softcrystal;

namespace
{
  /// u = 2 x load (one number); a sub-step longer than `limit` fails.
  struct LinearProblem
  {
    double                 limit;
    dealii::Vector<double> u        = dealii::Vector<double>(1);
    unsigned               attempts = 0, failures = 0;

    struct Checkpoint
    {
      dealii::Vector<double> solution;
    };
    Checkpoint                    checkpoint() const { return {u}; }
    const dealii::Vector<double> &solution() const { return u; }
    SubStep try_substep(const double next, const double increment, const Checkpoint &)
    {
      ++attempts;
      if (std::abs(increment) > limit)
        {
          u[0] = -1e9; // a wrecked state the stepper must undo
          return {false, false, "too long"};
        }
      u[0] = 2 * next;
      return {true, true, ""};
    }
    void undo_substep(const Checkpoint &saved)
    {
      ++failures;
      u = saved.solution;
    }
    std::string failure(const double from, const double to, const std::string &reason) const
    {
      return "no convergence from " + std::to_string(from) + " to " + std::to_string(to) + ": " +
             reason;
    }
  };
} // namespace

TEST(LoadStepper, ReachesEachTargetExactlyHalvingAfterFailuresAndGrowingAfterCheapSteps)
{
  LinearProblem problem{0.3};
  LoadStepper   stepper(1.0, 8); // first sub-step 0.5: fails, 0.25 passes
  EXPECT_EQ(stepper.advance_to(1.0, problem), "");
  EXPECT_EQ(stepper.position(), 1.0);
  EXPECT_DOUBLE_EQ(problem.u[0], 2.0);
  EXPECT_EQ(problem.failures, 2u); // 0.5, then 0.375 after one growth
  EXPECT_LE(stepper.step(), 1.0);
  EXPECT_EQ(stepper.advance_to(0.0, problem), ""); // and back
  EXPECT_EQ(stepper.position(), 0.0);
  EXPECT_DOUBLE_EQ(problem.u[0], 0.0);
}

TEST(LoadStepper, FailsAfterMaxCutsWithTheLastGoodStateInPlace)
{
  LinearProblem     problem{1e-6};
  LoadStepper       stepper(1.0, 4); // smallest sub-step 1/16
  const std::string failure = stepper.advance_to(1.0, problem);
  EXPECT_NE(failure.find("no convergence from 0.000000 to"), std::string::npos) << failure;
  EXPECT_NE(failure.find("too long"), std::string::npos);
  EXPECT_EQ(problem.u[0], 0.0); // undone
  EXPECT_EQ(stepper.position(), 0.0);
  EXPECT_EQ(problem.failures, 4u); // 1/2, 1/4, 1/8, 1/16 -> 1/32 < 1/16
}

TEST(LoadStepper, ExtrapolationOfTheLastSubStepIsExactForALinearPath)
{
  LinearProblem problem{10};
  LoadStepper   stepper(0.2, 4);
  EXPECT_FALSE(stepper.started());
  ASSERT_EQ(stepper.advance_to(0.2, problem), "");
  ASSERT_TRUE(stepper.started());
  dealii::Vector<double> predicted = problem.u;
  stepper.extrapolate(predicted, 0.5);
  EXPECT_NEAR(predicted[0], 2 * 0.5, 1e-14);
  predicted = problem.u;
  stepper.extrapolate(predicted, 0.5, 0.5); // half the extrapolated change
  EXPECT_NEAR(predicted[0], 0.4 + 0.5 * (1.0 - 0.4), 1e-14);
}

TEST(RotationGauge, MeasuresASmallRigidRotationAndIgnoresTranslation)
{
  // Sixteen rim nodes of a disk R = 2 at (1, -3), their dofs 2k and 2k + 1.
  const double                  R = 2;
  const dealii::Point<2>        centre(1, -3);
  BodyBoundary                  boundary;
  std::vector<dealii::Point<2>> support(32);
  for (unsigned k = 0; k < 16; ++k)
    {
      const double angle = 2 * M_PI * k / 16 + 0.01;
      support[2 * k]     = support[2 * k + 1] =
          centre + R * dealii::Point<2>(std::cos(angle), std::sin(angle));
      boundary.nodes.push_back({2 * k, 2 * k + 1, 0.1, true});
    }
  const RotationGauge gauge = make_rotation_gauge(boundary, support, centre, R, 5);
  EXPECT_EQ(gauge.stiffness, 5);
  EXPECT_TRUE(gauge.owned);
  const double           theta = 1e-3;
  dealii::Vector<double> rotated(32), translated(32), start(32);
  for (unsigned k = 0; k < 16; ++k)
    {
      const dealii::Point<2> &X = support[2 * k];
      rotated[2 * k]            = -theta * (X[1] - centre[1]);
      rotated[2 * k + 1]        = theta * (X[0] - centre[0]);
      translated[2 * k]         = 0.3;
      translated[2 * k + 1]     = -0.7;
    }
  EXPECT_NEAR(gauge.rotation(rotated, start), theta, 1e-15);
  EXPECT_NEAR(gauge.rotation(translated, start), 0, 1e-15);
  EXPECT_NEAR(gauge.rotation(rotated, rotated), 0, 1e-18); // about the step's start
}

TEST(AugmentedPenalty, WeightedEnergyIsWTimesThePotentialAndItsGapDerivativeIsMinusWP)
{
  const double w = 0.37, lambda = 0.2, h = 1e-7;
  for (const double smoothing : {0.0, 0.05})
    {
      const AugmentedPenalty penalty{40, smoothing};
      for (const double gap : {-0.02, -0.004, -1e-3, 0.002, 0.01})
        {
          const auto energy = [&](const double g) {
            const double x = penalty.trial(g, lambda);
            return penalty.weighted_potential_of_trial(w, x, x);
          };
          EXPECT_NEAR(energy(gap), w * penalty.potential(gap, lambda), 1e-15)
              << "smoothing " << smoothing << " gap " << gap;
          const double derivative = (energy(gap + h) - energy(gap - h)) / (2 * h);
          EXPECT_NEAR(derivative, -w * penalty.pressure(gap, lambda), 1e-6)
              << "smoothing " << smoothing << " gap " << gap;
        }
    }
}

TEST(AugmentedPenalty, HeldToTheSurfaceANodePullsAndPushesWithOneSmoothQuadratic)
{
  // A node of a frozen active set: p = lambda - epsilon g of either sign,
  // -dp/dg = epsilon, the potential's gap derivative -w p, no smoothing.
  const double           w = 0.37, lambda = 0.2, h = 1e-7;
  const AugmentedPenalty held = AugmentedPenalty{40, 0.05}.held_to_surface();
  EXPECT_TRUE(held.bilateral);
  EXPECT_EQ(held.smoothing, 0.0);
  for (const double gap : {-0.02, -1e-3, 0.002, 0.01, 0.05})
    {
      EXPECT_DOUBLE_EQ(held.pressure(gap, lambda), lambda - 40 * gap) << "gap " << gap;
      const auto energy = [&](const double g) {
        const double x = held.trial(g, lambda);
        return held.weighted_potential_of_trial(w, x, x);
      };
      EXPECT_NEAR(energy(gap), w * held.potential(gap, lambda), 1e-15);
      EXPECT_NEAR((energy(gap + h) - energy(gap - h)) / (2 * h), -w * held.pressure(gap, lambda),
                  1e-6)
          << "gap " << gap;
      EXPECT_NEAR((held.pressure(gap - h, lambda) - held.pressure(gap + h, lambda)) / (2 * h),
                  held.stiffness(gap, lambda), 1e-6)
          << "gap " << gap;
    }
  EXPECT_LT(held.pressure(0.05, lambda), 0) << "it pulls where the unilateral law lets go";
}

namespace
{
  /// A Newton evaluation of the toy problems below.
  struct ToyEvaluation
  {
    bool        valid = true;
    std::string error;
    double      energy = 0, residual_norm = 0;
    double      potential() const { return energy; }
  };
} // namespace

TEST(Newton, AStallingSolveIsGivenUpAfterItsStallIterationsAndARealOneStillConverges)
{
  // Pi(u) = -u: a mode with no restoring force, stepped by a tangent that
  // claims a stiffness of 1e3 (an LM-shifted step along a free mode): each
  // step lowers Pi by the same 1e-3 and leaves the residual at 1, as the
  // FE crystal's creeping relaxation solves did.
  dealii::Vector<double> u(1);
  const auto             free_mode = [](const dealii::Vector<double> &x, bool) {
    ToyEvaluation e;
    e.energy        = -x[0];
    e.residual_norm = 1;
    return e;
  };
  const auto stiff_step = [](double) {
    dealii::Vector<double> du(1);
    du[0] = 1e-3;
    return std::make_pair(du, -1e-3);
  };
  const NewtonReport<ToyEvaluation> stalled =
      newton_with_line_search<ToyEvaluation>(u, NewtonControl{1e-9, 30, 6}, free_mode, stiff_step);
  EXPECT_FALSE(stalled.converged);
  EXPECT_EQ(stalled.iterations, 6u);
  EXPECT_NE(stalled.reason.find("stalled"), std::string::npos) << stalled.reason;
  u = 0;
  const NewtonReport<ToyEvaluation> unlimited =
      newton_with_line_search<ToyEvaluation>(u, 1e-9, 30, free_mode, stiff_step);
  EXPECT_EQ(unlimited.iterations, 30u) << "without a stall limit it runs to max iterations";
  EXPECT_NE(unlimited.reason.find("did not converge in 30"), std::string::npos);

  // Pi(u) = (u - 1)^4 / 4, whose Newton iterates close in linearly (each
  // step 1/3 of the way): every residual is a new low, so it converges
  // within the same stall limit.
  u                  = 0;
  const auto quartic = [](const dealii::Vector<double> &x, bool) {
    ToyEvaluation e;
    e.energy        = std::pow(x[0] - 1, 4) / 4;
    e.residual_norm = std::abs(std::pow(x[0] - 1, 3));
    return e;
  };
  const auto newton_step = [&](double) {
    const double           x = u[0];
    dealii::Vector<double> du(1);
    du[0] = -(x - 1) / 3; // -Pi' / Pi''
    return std::make_pair(du, std::pow(x - 1, 3) * du[0]);
  };
  const NewtonReport<ToyEvaluation> converged =
      newton_with_line_search<ToyEvaluation>(u, NewtonControl{1e-9, 100, 2}, quartic, newton_step);
  EXPECT_TRUE(converged.converged) << converged.reason;
  EXPECT_NEAR(u[0], 1, 1e-3);
}

TEST(ContactSet, CoversHoldsWhenEveryNodeAndFaceOfTheNarrowerSetIsHeld)
{
  ContactCandidate wide;
  wide.slave              = 1;
  wide.master             = 3;
  wide.nodes              = {1, 2, 3, 5};
  wide.faces              = {0, 4};
  ContactCandidate narrow = wide;
  narrow.nodes            = {2, 5};
  narrow.faces            = {4};
  ContactCandidate wall;
  wall.slave  = 1;
  wall.master = -1;
  wall.nodes  = {2};
  EXPECT_TRUE(ContactSet::covers({wide}, {narrow}));
  EXPECT_FALSE(ContactSet::covers({narrow}, {wide}));
  EXPECT_FALSE(ContactSet::covers({wide}, {narrow, wall})); // a new pair
  EXPECT_TRUE(ContactSet::covers({wall, wide}, {narrow, wall}));
}
