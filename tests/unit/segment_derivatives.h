// Test helper: the AD derivatives of a quantity of a slave node against a
// spline segment, with the closest-point projection carried in AD numbers
// (two Newton steps on xi from the converged value, as the FE crystal's
// contact assembly does), equal central differences of the same quantity
// evaluated in double precision with a fresh projection.
//   x = (slave x, y, then the 4 control points' x, y): 10 values [mm]
//   quantity(xi, slave, nodes): generic over the number type
#pragma once

#include "fem/node_to_segment.h"

#include <deal.II/differentiation/ad.h>

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace softcrystal
{
  template <typename Quantity>
  void expect_ad_derivatives_equal_differences(const SplineSegment          &segment,
                                               const std::array<double, 10> &x,
                                               const Quantity &quantity, const double tolerance)
  {
    using Number     = Sacado::Fad::DFad<double>;
    const auto plain = [&](const std::array<double, 10> &y) {
      const std::vector<std::array<double, 2>> control = {
          {y[2], y[3]}, {y[4], y[5]}, {y[6], y[7]}, {y[8], y[9]}};
      const std::array<double, 2> slave = {y[0], y[1]};
      const Projection            p     = project(segment, slave, control);
      EXPECT_TRUE(p.on_segment);
      return quantity(p.xi, slave, control);
    };
    std::vector<Number> ad(10);
    for (unsigned i = 0; i < 10; ++i)
      ad[i] = Number(10, i, x[i]);
    const std::array<Number, 2>        ad_slave = {ad[0], ad[1]};
    std::vector<std::array<Number, 2>> ad_nodes;
    std::vector<std::array<double, 2>> control;
    for (unsigned k = 0; k < 4; ++k)
      {
        ad_nodes.push_back({ad[2 + 2 * k], ad[3 + 2 * k]});
        control.push_back({x[2 + 2 * k], x[3 + 2 * k]});
      }
    const double xi0   = project(segment, {x[0], x[1]}, control).xi;
    const Number xi    = closest_parameter(segment, Number(xi0), ad_slave, ad_nodes, 2);
    const Number value = quantity(xi, ad_slave, ad_nodes);
    EXPECT_NEAR(value.val(), plain(x), 1e-12);
    const double h = 1e-6;
    for (unsigned i = 0; i < 10; ++i)
      {
        auto plus = x, minus = x;
        plus[i] += h;
        minus[i] -= h;
        EXPECT_NEAR(value.dx(i), (plain(plus) - plain(minus)) / (2 * h), tolerance) << "dof " << i;
      }
  }
} // namespace softcrystal
