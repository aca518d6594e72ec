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
