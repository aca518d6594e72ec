// Contact geometry of node_to_segment.h: the C1 spline master surface
// (SplineSegment) of the FE crystal against the C0 FE faces.
//
//   - the spline passes through its nodes and its tangent is continuous
//     from one segment to the next;
//   - on a dented master (one node pushed in, as a slave node pushes a
//     soft disk) the gap normal of a point moving past the dented node
//     jumps on the FE faces but not on the spline: the jump Newton cycled
//     on in the FE crystal;
//   - the AD derivatives of the gap (projection included) with respect to
//     the slave and the control points equal finite differences;
//   - the contact force and stiffness of differentiate_node_to_segment
//     (the assembly's AD) equal -dE/dx and -d(force)/dx by differences, and
//     its first-order residual (no matrix) equals the second-order one.
#include "fem/node_to_segment.h"
#include "fem/node_to_segment_ad.h"
#include "segment_derivatives.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace softcrystal;

namespace
{
  using Point2 = std::array<double, 2>;

  /// Nodes on a circle of radius R, counter-clockwise, node `dent` pulled
  /// in radially by `depth`.
  std::vector<Point2> circle_nodes(const unsigned n, const double R, const int dent = -1,
                                   const double depth = 0)
  {
    std::vector<Point2> nodes;
    for (unsigned k = 0; k < n; ++k)
      {
        const double angle = 2 * M_PI * k / n, radius = int(k) == dent ? R - depth : R;
        nodes.push_back({radius * std::cos(angle), radius * std::sin(angle)});
      }
    return nodes;
  }

  std::vector<Point2> control_points(const std::vector<Point2> &loop, const unsigned segment)
  {
    const unsigned n = loop.size();
    return {loop[(segment + n - 1) % n], loop[segment], loop[(segment + 1) % n],
            loop[(segment + 2) % n]};
  }

  struct Gap
  {
    double gap = INFINITY, normal[2] = {0, 0};
  };

  /// The closest-point gap of `x` over pieces (node lists) of one kind of segment.
  template <typename Segment>
  Gap closest_gap(const Segment &segment, const std::vector<std::vector<Point2>> &pieces,
                  const Point2 &x)
  {
    Gap        best;
    Projection closest;
    for (const auto &nodes : pieces)
      {
        const Projection p = project(segment, x, nodes);
        if (p.better_than(closest))
          {
            closest  = p;
            best.gap = segment_gap(segment, p.xi, x, nodes, best.normal);
          }
      }
    return best;
  }

  /// Over the spline segments of a loop.
  Gap spline_gap(const std::vector<Point2> &loop, const Point2 &x)
  {
    std::vector<std::vector<Point2>> pieces;
    for (unsigned s = 0; s < loop.size(); ++s)
      pieces.push_back(control_points(loop, s));
    return closest_gap(SplineSegment(), pieces, x);
  }

  /// Over the loop's quadratic FE faces (nodes 2k, 2k+2 and the middle
  /// 2k+1; counter-clockwise, so the default orientation is outward).
  Gap face_gap(const std::vector<Point2> &loop, const Point2 &x)
  {
    MasterSegment face;
    face.xi = {0.0, 1.0, 0.5};
    std::vector<std::vector<Point2>> pieces;
    for (unsigned f = 0; 2 * f < loop.size(); ++f)
      pieces.push_back({loop[2 * f], loop[(2 * f + 2) % loop.size()], loop[2 * f + 1]});
    return closest_gap(face, pieces, x);
  }

  double angle_between(const double a[2], const double b[2])
  {
    return std::acos(std::min(1.0, a[0] * b[0] + a[1] * b[1]));
  }
} // namespace

TEST(SplineSurface, PassesThroughItsNodesWithAContinuousTangent)
{
  const auto          loop = circle_nodes(24, 5.1, 7, 0.05);
  const SplineSegment segment;
  for (unsigned s = 0; s < loop.size(); ++s)
    {
      const auto                 nodes = control_points(loop, s);
      const SegmentPoint<double> start = evaluate_segment(segment, 0.0, nodes);
      const SegmentPoint<double> end   = evaluate_segment(segment, 1.0, nodes);
      const SegmentPoint<double> next =
          evaluate_segment(segment, 0.0, control_points(loop, (s + 1) % loop.size()));
      for (unsigned c = 0; c < 2; ++c)
        {
          EXPECT_NEAR(start.x[c], nodes[1][c], 1e-14);
          EXPECT_NEAR(end.x[c], nodes[2][c], 1e-14);
          EXPECT_NEAR(end.tangent[c], next.tangent[c], 1e-13);
        }
    }
}

TEST(SplineSurface, GapOfACircleConvergesAtAboutThirdOrder)
{
  // A point just outside the circle: gap -> distance to the circle.
  double previous = 0;
  for (const unsigned n : {24u, 48u, 96u})
    {
      const auto   loop  = circle_nodes(n, 5.1);
      const double angle = 0.37, radius = 5.15;
      const double error = std::abs(
          spline_gap(loop, {radius * std::cos(angle), radius * std::sin(angle)}).gap - 0.05);
      if (previous > 0)
        {
          EXPECT_GT(previous / error, 5.0) << n << " nodes"; // 8 for third order (the FD tangents)
        }
      EXPECT_LT(error, 2e-3);
      previous = error;
    }
}

TEST(SplineSurface, NormalIsContinuousPastADentedNodeWhereTheFaceNormalJumps)
{
  // 24 nodes = 12 quadratic faces; node 8 (a face vertex) dented by 2 % of
  // R, as a slave node dents a soft master.  A point 1e-3 R inside the
  // surface moves along the surface past node 8.
  const double   R          = 5.1;
  const auto     loop       = circle_nodes(24, R, 8, 0.02 * R);
  const double   node_angle = 2 * M_PI * 8 / 24, radius = R - 0.021 * R;
  double         largest_spline_turn = 0, largest_face_turn = 0;
  Gap            spline_before, face_before;
  const unsigned steps = 400;
  for (unsigned i = 0; i <= steps; ++i)
    {
      const double angle  = node_angle + 0.05 * (double(i) / steps - 0.5);
      const Point2 x      = {radius * std::cos(angle), radius * std::sin(angle)};
      const Gap    spline = spline_gap(loop, x), face = face_gap(loop, x);
      if (i > 0)
        {
          largest_spline_turn =
              std::max(largest_spline_turn, angle_between(spline.normal, spline_before.normal));
          largest_face_turn =
              std::max(largest_face_turn, angle_between(face.normal, face_before.normal));
        }
      spline_before = spline;
      face_before   = face;
    }
  // The faces' normal jumps by the dent's kink (several degrees) in one
  // step; the spline's turns by a small fraction of a degree per step.
  EXPECT_GT(largest_face_turn, 0.05);
  EXPECT_LT(largest_spline_turn, 0.01 * largest_face_turn);
}

TEST(SplineSurface, AdDerivativesOfTheGapEqualFiniteDifferences)
{
  const auto             loop  = circle_nodes(24, 5.1, 4, 0.08);
  const auto             nodes = control_points(loop, 4);
  const SplineSegment    segment;
  std::array<double, 10> x = {5.0 * std::cos(2 * M_PI * 4.4 / 24),
                              5.0 * std::sin(2 * M_PI * 4.4 / 24)};
  for (unsigned k = 0; k < 4; ++k)
    {
      x[2 + 2 * k] = nodes[k][0];
      x[3 + 2 * k] = nodes[k][1];
    }
  expect_ad_derivatives_equal_differences(
      segment, x,
      [&](const auto &xi, const auto &slave, const auto &control) {
        return segment_gap(segment, xi, slave, control);
      },
      1e-7);
}

TEST(SplineSurface, AdForceAndStiffnessOfAPenaltyEnergyEqualFiniteDifferences)
{
  const auto          loop  = circle_nodes(24, 5.1, 4, 0.08);
  const auto          nodes = control_points(loop, 4);
  const SplineSegment segment;
  // A slave node inside the master (by about 0.07 mm at the dent): the penalty energy acts.
  std::vector<double> x = {4.95 * std::cos(2 * M_PI * 4.4 / 24),
                           4.95 * std::sin(2 * M_PI * 4.4 / 24)};
  for (const auto &node : nodes)
    x.insert(x.end(), node.begin(), node.end());
  const double stiffness_of_penalty = 3.0; // N/mm^2, any
  const auto   energy = [&](const auto &ad) -> typename std::decay_t<decltype(ad)>::Number {
    return 0.5 * stiffness_of_penalty * ad.gap * ad.gap;
  };
  const auto projected = [&](const std::vector<double> &y) {
    const std::vector<Point2> control = {{y[2], y[3]}, {y[4], y[5]}, {y[6], y[7]}, {y[8], y[9]}};
    return project(segment, {y[0], y[1]}, control);
  };
  const auto plain_energy = [&](const std::vector<double> &y) {
    const std::vector<Point2> control = {{y[2], y[3]}, {y[4], y[5]}, {y[6], y[7]}, {y[8], y[9]}};
    const double gap = segment_gap(segment, projected(y).xi, Point2{y[0], y[1]}, control);
    return 0.5 * stiffness_of_penalty * gap * gap;
  };
  const auto force_at = [&](const std::vector<double> &y, const bool with_matrix,
                            dealii::FullMatrix<double> &matrix) {
    const Projection p = projected(y);
    EXPECT_TRUE(p.on_segment);
    dealii::Vector<double> force;
    differentiate_node_to_segment(segment, p.xi, p.on_segment, y, energy, with_matrix, force,
                                  matrix);
    return force;
  };
  ASSERT_LT(segment_gap(segment, projected(x).xi, Point2{x[0], x[1]},
                        std::vector<Point2>(nodes.begin(), nodes.end())),
            -0.01);
  dealii::FullMatrix<double>   stiffness, unused;
  const dealii::Vector<double> force          = force_at(x, true, stiffness);
  const dealii::Vector<double> residual_alone = force_at(x, false, unused);
  const double                 h              = 1e-6;
  double                       scale          = 0;
  for (unsigned i = 0; i < x.size(); ++i)
    scale = std::max(scale, std::abs(force[i]));
  ASSERT_GT(scale, 0.01);
  for (unsigned i = 0; i < x.size(); ++i)
    {
      EXPECT_NEAR(residual_alone[i], force[i], 1e-13 * scale) << "dof " << i;
      auto plus = x, minus = x;
      plus[i] += h;
      minus[i] -= h;
      EXPECT_NEAR(force[i], -(plain_energy(plus) - plain_energy(minus)) / (2 * h), 1e-7)
          << "dof " << i;
      const dealii::Vector<double> force_plus  = force_at(plus, false, unused),
                                   force_minus = force_at(minus, false, unused);
      for (unsigned j = 0; j < x.size(); ++j)
        EXPECT_NEAR(stiffness(j, i), -(force_plus[j] - force_minus[j]) / (2 * h), 1e-6)
            << "dofs " << j << ", " << i;
    }
}
