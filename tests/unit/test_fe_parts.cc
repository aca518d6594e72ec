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
//   - the contact set's covering test (fem/contact_set.h), and its rigid
//     disk master (and two rigid disks' point contact): residual and
//     tangent = derivatives of the contact energy by central differences,
//     action = reaction, rolling without slip.
#include "fem/augmented_penalty.h"
#include "fem/contact_set.h"
#include "fem/load_stepper.h"
#include "fem/newton.h"
#include "fem/rotation_gauge.h"
#include "meshes/disk_mesh.h"

#include <deal.II/dofs/dof_tools.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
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

namespace
{
  /// A rubber disk (body 0, R = 5, meshed) pressed onto a rigid disk
  /// (body 1, r = 2.7, three extra dofs) below it, with friction, at a
  /// state off the slip start: the contact part of the system alone.
  struct RubberOnRigidDisk
  {
    FeBodies                    bodies{MPI_COMM_WORLD, 2};
    std::vector<BodyBoundary>   boundaries;
    std::unique_ptr<ContactSet> contact;
    dealii::Vector<double>      u, start;
    unsigned                    n_mesh = 0;
    const double                R = 5, r = 2.7, overlap = 0.1;
    double                      friction_energy = 0; ///< of the last energy()

    /// `neighbour`: a second rigid disk (body 2) beside the first, in
    /// contact with it (the rigid-rigid point contact).
    explicit RubberOnRigidDisk(const bool neighbour = false)
    {
      const std::filesystem::path file =
          FeBodies::mesh_file({}, "softcrystal_test_rigid", "disk.msh");
      FullDiskMeshSettings mesh;
      mesh.radius        = R;
      mesh.boundary_size = 0.1;
      if (bodies.rank() == 0)
        write_full_disk_mesh(mesh, file);
      MPI_Barrier(MPI_COMM_WORLD);
      read_crystal_mesh({{file, dealii::Point<2>(), 0, 0}}, bodies.triangulation);
      MPI_Barrier(MPI_COMM_WORLD);
      if (bodies.rank() == 0)
        std::filesystem::remove(file);
      const dealii::Point<2>          below(0, -(R + r - overlap)), beside(2 * r - 0.05, below[1]);
      std::vector<FeBodies::ExtraDof> extra;
      std::vector<dealii::Point<2>>   centres = {dealii::Point<2>(), below};
      if (neighbour)
        centres.push_back(beside);
      for (unsigned b = 1; b < centres.size(); ++b)
        for (unsigned component = 0; component < 3; ++component)
          extra.push_back({centres[b], component, b});
      bodies.distribute_dofs(extra);
      n_mesh     = bodies.dof_handler.n_dofs();
      boundaries = collect_body_boundaries(
          bodies.dof_handler, bodies.mapping, 2, bodies.dofs.support_point, bodies.owned,
          [](const auto &, unsigned) { return 0; }, centres);
      bodies.constraints.close();
      contact = std::make_unique<ContactSet>(
          boundaries, bodies.dofs, MasterSurface::spline_loop, 2,
          [](unsigned, const std::array<double, 2> &) { return RigidObstacle::Contact{}; });
      std::map<unsigned, RigidDisk> disks;
      for (unsigned b = 1; b < centres.size(); ++b)
        {
          const unsigned first = n_mesh + 3 * (b - 1);
          disks[b]             = RigidDisk{centres[b], r, {first, first + 1, first + 2}};
          BoundaryNode centre; // a rigid slave's node (contact_set.h)
          centre.x_dof               = first;
          centre.y_dof               = first + 1;
          centre.weight              = r;
          centre.owned               = true;
          boundaries[b].nodes        = {centre};
          boundaries[b].node_spacing = 0.1;
        }
      contact->set_rigid_disks(disks);
      // Off the slip start: the rubber sheared and turned a little, the
      // rigid disk moved and turned.
      const unsigned n = bodies.n_dofs();
      u.reinit(n);
      start.reinit(n);
      for (unsigned dof = 0; dof < n_mesh; ++dof)
        {
          const dealii::Point<2> &X = bodies.dofs.support_point[dof];
          u[dof] = bodies.dofs.component[dof] == 0 ? 0.004 * X[1] + 0.002 : -0.003 * X[0];
        }
      u[n_mesh]         = 0.003;
      u[n_mesh + 1]     = 0.01;
      u[n_mesh + 2]     = 0.002;
      start[n_mesh + 2] = -0.001;
      if (neighbour)
        {
          u[n_mesh + 3]     = -0.002;
          u[n_mesh + 4]     = 0.004;
          u[n_mesh + 5]     = 0.003;
          start[n_mesh + 5] = 0.001;
        }
      BroadPhase rule;
      rule.margin      = 0.5;
      rule.is_slave_of = [](unsigned a, unsigned) { return a == 0; };
      rule.penalty_of  = [](unsigned) { return AugmentedPenalty{1.0, 1e-4}; };
      rule.friction_of = [](unsigned) { return RegularisedCoulomb{0.3, 1e-3}; };
      contact->set_candidates(contact->broad_phase(u, rule));
      // Multipliers and friction's pressure from this state.
      const ContactSet::Pressures p = contact->pressures(u);
      contact->update_multipliers(p);
      contact->update_slip_pressures(p, 0, MPI_COMM_WORLD);
      // The cells' couplings (a node's x with its y) and the contact's.
      dealii::DynamicSparsityPattern cells(n_mesh, n_mesh), pattern(n, n);
      dealii::DoFTools::make_sparsity_pattern(bodies.dof_handler, cells);
      for (unsigned row = 0; row < n_mesh; ++row)
        for (auto entry = cells.begin(row); entry != cells.end(row); ++entry)
          pattern.add(row, entry->column());
      for (unsigned dof = n_mesh; dof < n; ++dof)
        pattern.add(dof, dof);
      contact->add_couplings(pattern, bodies.owned, u);
      bodies.reinit_matrix(pattern, dealii::complete_index_set(n));
    }

    /// The contact energy (penalty and friction) at v; the residual (and
    /// the tangent) in bodies.
    double energy(const dealii::Vector<double> &v, const bool with_matrix,
                  unsigned *pressed = nullptr)
    {
      bodies.begin_assembly(with_matrix);
      ContactSums sums;
      contact->assemble(v, start, with_matrix, bodies, sums, {});
      std::string error;
      bodies.finish_assembly(with_matrix, true, error);
      if (pressed)
        *pressed = sums.active;
      friction_energy = sums.friction_energy;
      return sums.energy + sums.friction_energy;
    }
  };
} // namespace

TEST(ContactSet, ARigidDiskMasterIsExactlyTheGradientAndHessianOfItsEnergyAndActionEqualsReaction)
{
  // The rigid disk's contact (contact_set.h): the residual is -dE/dv of
  // the penalty and friction energy by central differences, for the
  // disk's centre and rotation and for the slave nodes; the tangent is
  // the residual's derivative; the forces on the disk balance those on
  // the nodes, and its torque about its centre is the friction's alone.
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "one rank: the residual is read whole";
  RubberOnRigidDisk cell(true);
  unsigned          pressed = 0;
  cell.energy(cell.u, true, &pressed);
  ASSERT_GT(pressed, 4u) << "the rubber must press on the rigid disk, it on its neighbour";
  const dealii::Vector<double> residual(cell.bodies.rhs);
  const unsigned               n = cell.bodies.n_dofs();
  // The slave nodes in contact: those with a contact force.
  std::vector<unsigned> probed = {cell.n_mesh,     cell.n_mesh + 1, cell.n_mesh + 2,
                                  cell.n_mesh + 3, cell.n_mesh + 4, cell.n_mesh + 5};
  for (unsigned dof = 0; dof < cell.n_mesh && probed.size() < 12; ++dof)
    if (std::abs(residual[dof]) > 1e-3 * std::abs(residual[cell.n_mesh + 1]))
      probed.push_back(dof);
  ASSERT_GE(probed.size(), 10u);
  const double h = 1e-7;
  for (const unsigned i : probed)
    {
      dealii::Vector<double> plus(cell.u), minus(cell.u);
      plus[i] += h;
      minus[i] -= h;
      const double e_plus = cell.energy(plus, false), e_minus = cell.energy(minus, false);
      EXPECT_NEAR(residual[i], -(e_plus - e_minus) / (2 * h),
                  1e-6 * std::abs(residual[cell.n_mesh + 1]))
          << "dof " << i;
      // The tangent's column i: -d(residual)/dv_i.
      cell.energy(plus, false);
      const dealii::Vector<double> r_plus(cell.bodies.rhs);
      cell.energy(minus, false);
      const dealii::Vector<double> r_minus(cell.bodies.rhs);
      cell.energy(cell.u, true);
      for (const unsigned j : probed)
        EXPECT_NEAR(cell.bodies.matrix.el(j, i), -(r_plus[j] - r_minus[j]) / (2 * h),
                    1e-5 * std::abs(cell.bodies.matrix.el(cell.n_mesh + 1, cell.n_mesh + 1)))
            << "entry " << j << ", " << i;
    }
  // Action and reaction (the energy depends on differences of positions
  // and their increments only): all forces sum to zero, and the
  // neighbour is pushed away from the first disk.
  double fx = 0, fy = 0;
  for (unsigned dof = 0; dof < cell.n_mesh; ++dof)
    (cell.bodies.dofs.component[dof] == 0 ? fx : fy) += residual[dof];
  const double scale = std::abs(residual[cell.n_mesh + 1]);
  EXPECT_NEAR(fx + residual[cell.n_mesh] + residual[cell.n_mesh + 3], 0, 1e-9 * scale);
  EXPECT_NEAR(fy + residual[cell.n_mesh + 1] + residual[cell.n_mesh + 4], 0, 1e-9 * scale);
  EXPECT_GT(residual[cell.n_mesh + 3], 0.01 * scale) << "the rigid pair must press";
  EXPECT_GT(std::abs(residual[cell.n_mesh + 5]), 1e-4 * scale * cell.r) << "its friction turns it";
  EXPECT_LT(residual[cell.n_mesh + 1], 0) << "the rubber pushes the disk down";
  // Friction turns the disk: the slip includes r dtheta.
  EXPECT_GT(std::abs(residual[cell.n_mesh + 2]), 1e-4 * scale * cell.r) << "friction must act";
  EXPECT_EQ(n, cell.n_mesh + 6);
}

TEST(ContactSet, ARigidDiskSlipsByItsSurfacesMotionAndRollsWithoutSlip)
{
  // The slip against a rigid disk is the node's motion against the disk's
  // surface point, t . (dx - dc) - r dtheta: turned by -a / r under the
  // rubber (which sits on its top) the disk's surface slides by a, as if
  // it had moved by a; moved by a and turned by a / r it rolls, and its
  // top does not slide.  The frictional work follows (mu p |slip| per node,
  // the contact arc's normals within 10 % of the vertical).
  if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
    GTEST_SKIP() << "one rank";
  RubberOnRigidDisk cell;
  cell.start         = cell.u; // slip measured from here
  const double a     = 0.02;   // >> the slip scale 1e-3
  const auto   after = [&](const double dx, const double dtheta) {
    dealii::Vector<double> v(cell.u);
    v[cell.n_mesh] += dx;
    v[cell.n_mesh + 2] += dtheta;
    cell.energy(v, false);
    return cell.friction_energy;
  };
  const double sliding = after(a, 0), turning = after(0, -a / cell.r),
               rolling = after(a, a / cell.r);
  ASSERT_GT(sliding, 0);
  EXPECT_NEAR(turning / sliding, 1, 0.1);
  EXPECT_GE(turning, sliding * 0.999); // the surface slides by a everywhere, the centre's
                                       // motion only along each node's tangent
  EXPECT_LT(rolling, 0.1 * sliding);
}
