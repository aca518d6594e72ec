// Node-to-segment contact geometry between a slave node and one master
// face of degree p (p + 1 nodes on Gauss-Lobatto points, the nodes of the
// FE_Q displacement and the support points of MappingQ(p), so the current
// face is exactly x_m(xi) = sum_k L_k(xi) x_k, xi in [0, 1]).
//
//   closest point: xi* solves (x_m(xi) - x_s) . x_m'(xi) = 0 (local Newton)
//   gap:           g = (x_s - x_m(xi*)) . n(xi*),  n the master's outward
//                  unit normal (sign fixed per face), g < 0 = penetration
//   energy:        psi = w p(g)^2 / (2 eps)   (augmented_penalty.h)
//
// The energy is templated on the number type so that deal.II's AD helpers
// (Sacado DFad<DFad>) give its exact gradient and Hessian with respect to
// the slave node and master face displacements, the projection included
// (a few Newton steps on xi carried in AD numbers from the double solution
// differentiate the implicit xi*(u) exactly).  Lengths in mm.
#pragma once

#include <deal.II/base/point.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace softcrystal
{
  /// Lagrange basis on the nodes xi_k: values, first and second derivatives.
  template <typename Number>
  void lagrange_basis(const std::vector<double> &nodes, const Number &xi,
                      std::vector<Number> &value, std::vector<Number> &first,
                      std::vector<Number> &second)
  {
    const unsigned n = nodes.size();
    value.assign(n, Number(0.0));
    first.assign(n, Number(0.0));
    second.assign(n, Number(0.0));
    for (unsigned k = 0; k < n; ++k)
      {
        // Typed return: a Sacado expression must not outlive its operands.
        const auto factor = [&](unsigned j) -> Number {
          return (xi - nodes[j]) / (nodes[k] - nodes[j]);
        };
        Number product = 1.0;
        for (unsigned j = 0; j < n; ++j)
          if (j != k)
            product = product * factor(j);
        value[k] = product;
        for (unsigned m = 0; m < n; ++m)
          {
            if (m == k)
              continue;
            Number d = 1.0 / (nodes[k] - nodes[m]);
            for (unsigned j = 0; j < n; ++j)
              if (j != k && j != m)
                d = d * factor(j);
            first[k] = first[k] + d;
            for (unsigned l = 0; l < n; ++l)
              {
                if (l == k || l == m)
                  continue;
                Number dd = 1.0 / ((nodes[k] - nodes[m]) * (nodes[k] - nodes[l]));
                for (unsigned j = 0; j < n; ++j)
                  if (j != k && j != m && j != l)
                    dd = dd * factor(j);
                second[k] = second[k] + dd;
              }
          }
      }
  }

  /// A master face: node parameters and the outward-normal sign.
  struct MasterSegment
  {
    std::vector<double> xi;              ///< node parameters in [0, 1] (vertex 0 at 0)
    double              orientation = 1; ///< n = orientation (t_y, -t_x) / |t|
  };

  template <typename Number>
  struct SegmentPoint
  {
    Number xi;
    Number x[2], tangent[2], curvature[2];
  };

  template <typename Number>
  SegmentPoint<Number> evaluate_segment(const MasterSegment &segment, const Number &xi,
                                        const std::vector<std::array<Number, 2>> &nodes)
  {
    std::vector<Number> L, dL, ddL;
    lagrange_basis(segment.xi, xi, L, dL, ddL);
    SegmentPoint<Number> p;
    p.xi = xi;
    for (unsigned c = 0; c < 2; ++c)
      {
        p.x[c] = p.tangent[c] = p.curvature[c] = 0.0;
        for (unsigned k = 0; k < nodes.size(); ++k)
          {
            p.x[c]         = p.x[c] + L[k] * nodes[k][c];
            p.tangent[c]   = p.tangent[c] + dL[k] * nodes[k][c];
            p.curvature[c] = p.curvature[c] + ddL[k] * nodes[k][c];
          }
      }
    return p;
  }

  /// A C1 master surface: the uniform Catmull-Rom cubic between boundary
  /// nodes P1 and P2 of a closed loop, shaped by their neighbours P0, P3,
  ///   x(xi) = sum_k B_k(xi) P_k,  B = ((-xi + 2xi^2 - xi^3), (2 - 5xi^2 + 3xi^3),
  ///                                    (xi + 4xi^2 - 3xi^3), (-xi^2 + xi^3)) / 2.
  /// It passes through every node and its tangent, (P2 - P0) / 2 at P1, is
  /// the same on both segments that meet there, so the closest-point gap
  /// and its normal are continuous across nodes.  The FE faces (C0 at
  /// their vertices) are not: a soft master dented by a slave node gets a
  /// concave kink at the vertex, where the projection jumps between faces
  /// and Newton cycles (two identical soft disks in the FE crystal).
  struct SplineSegment
  {
    double orientation = 1; ///< n = orientation (t_y, -t_x) / |t|
  };

  template <typename Number>
  SegmentPoint<Number> evaluate_segment(const SplineSegment &, const Number &xi,
                                        const std::vector<std::array<Number, 2>> &nodes)
  {
    const Number xi2 = xi * xi, xi3 = xi2 * xi;
    const Number B[4]   = {0.5 * (-xi + 2.0 * xi2 - xi3), 0.5 * (2.0 - 5.0 * xi2 + 3.0 * xi3),
                           0.5 * (xi + 4.0 * xi2 - 3.0 * xi3), 0.5 * (xi3 - xi2)};
    const Number dB[4]  = {0.5 * (-1.0 + 4.0 * xi - 3.0 * xi2), 0.5 * (-10.0 * xi + 9.0 * xi2),
                           0.5 * (1.0 + 8.0 * xi - 9.0 * xi2), 0.5 * (3.0 * xi2 - 2.0 * xi)};
    const Number ddB[4] = {0.5 * (4.0 - 6.0 * xi), 0.5 * (-10.0 + 18.0 * xi),
                           0.5 * (8.0 - 18.0 * xi), 0.5 * (6.0 * xi - 2.0)};
    SegmentPoint<Number> p;
    p.xi = xi;
    for (unsigned c = 0; c < 2; ++c)
      {
        p.x[c] = p.tangent[c] = p.curvature[c] = 0.0;
        for (unsigned k = 0; k < 4; ++k)
          {
            p.x[c]         = p.x[c] + B[k] * nodes[k][c];
            p.tangent[c]   = p.tangent[c] + dB[k] * nodes[k][c];
            p.curvature[c] = p.curvature[c] + ddB[k] * nodes[k][c];
          }
      }
    return p;
  }

  /// Newton steps on xi towards the closest point of `slave`.
  template <typename Segment, typename Number>
  Number closest_parameter(const Segment &segment, Number xi, const std::array<Number, 2> &slave,
                           const std::vector<std::array<Number, 2>> &nodes, const unsigned steps)
  {
    for (unsigned i = 0; i < steps; ++i)
      {
        const SegmentPoint<Number> p = evaluate_segment(segment, xi, nodes);
        Number                     f = 0.0, df = 0.0;
        for (unsigned c = 0; c < 2; ++c)
          {
            f  = f + (p.x[c] - slave[c]) * p.tangent[c];
            df = df + p.tangent[c] * p.tangent[c] + (p.x[c] - slave[c]) * p.curvature[c];
          }
        xi = xi - f / df;
      }
    return xi;
  }

  /// Signed normal gap of `slave` to the segment at parameter xi.
  template <typename Segment, typename Number>
  Number segment_gap(const Segment &segment, const Number &xi, const std::array<Number, 2> &slave,
                     const std::vector<std::array<Number, 2>> &nodes, Number *normal = nullptr)
  {
    const SegmentPoint<Number> p = evaluate_segment(segment, xi, nodes);
    using std::sqrt;
    const Number length = sqrt(p.tangent[0] * p.tangent[0] + p.tangent[1] * p.tangent[1]);
    const Number n0     = segment.orientation * p.tangent[1] / length;
    const Number n1     = -segment.orientation * p.tangent[0] / length;
    if (normal)
      {
        normal[0] = n0;
        normal[1] = n1;
      }
    return (slave[0] - p.x[0]) * n0 + (slave[1] - p.x[1]) * n1;
  }

  /// Tangential slip of `slave` over a step against the master point at
  /// parameter xi, which moves with the master: (slave - slave_start) -
  /// (x(xi) - x_start(xi)) along the unit tangent at xi [mm].  The master
  /// point is the same material point at both ends of the step (the
  /// segment's shape functions at xi), so a common translation slips 0.
  template <typename Segment, typename Number>
  Number segment_slip(const Segment &segment, const Number &xi, const std::array<Number, 2> &slave,
                      const std::vector<std::array<Number, 2>> &nodes,
                      const std::array<double, 2>              &slave_start,
                      const std::vector<std::array<double, 2>> &start_nodes)
  {
    std::vector<std::array<Number, 2>> start(start_nodes.size());
    for (unsigned k = 0; k < start_nodes.size(); ++k)
      start[k] = {Number(start_nodes[k][0]), Number(start_nodes[k][1])};
    const SegmentPoint<Number> now  = evaluate_segment(segment, xi, nodes),
                               then = evaluate_segment(segment, xi, start);
    using std::sqrt;
    const Number length = sqrt(now.tangent[0] * now.tangent[0] + now.tangent[1] * now.tangent[1]);
    Number       slip   = 0.0;
    for (unsigned c = 0; c < 2; ++c)
      slip =
          slip + ((slave[c] - slave_start[c]) - (now.x[c] - then.x[c])) * now.tangent[c] / length;
    return slip;
  }

  /// The closest point on the segment in double precision: xi* (clamped to
  /// [0, 1]) and its distance; xi* outside [-slack, 1 + slack] before
  /// clamping is flagged as off the segment.
  struct Projection
  {
    double xi         = 0.5;
    double distance   = std::numeric_limits<double>::infinity();
    bool   on_segment = false;

    /// The better master point of a slave node: one it projects onto
    /// inside a segment beats one clamped to an end; then the nearer.
    bool better_than(const Projection &other) const
    {
      return (on_segment && !other.on_segment) ||
             (on_segment == other.on_segment && distance < other.distance);
    }
  };

  template <typename Segment>
  Projection project(const Segment &segment, const std::array<double, 2> &slave,
                     const std::vector<std::array<double, 2>> &nodes, const double slack = 1e-6)
  {
    Projection result;
    double     xi = closest_parameter(segment, 0.5, slave, nodes, 25);
    if (!std::isfinite(xi))
      return result;
    result.on_segment            = xi >= -slack && xi <= 1 + slack;
    xi                           = std::min(1.0, std::max(0.0, xi));
    const SegmentPoint<double> p = evaluate_segment(segment, xi, nodes);
    result.xi                    = xi;
    result.distance              = std::hypot(slave[0] - p.x[0], slave[1] - p.x[1]);
    return result;
  }
} // namespace softcrystal
