// The rotation gauges of the FE crystal's disks (see rotation_gauge.h).
#include "fem/rotation_gauge.h"

#include <deal.II/lac/full_matrix.h>

#include <cmath>

namespace softcrystal
{
  using namespace dealii;

  double RotationGauge::rotation(const Vector<double> &u, const Vector<double> &start) const
  {
    double theta = 0;
    for (unsigned i = 0; i < 8; ++i)
      theta += derivative[i] * (u[dofs[i]] - start[dofs[i]]);
    return theta;
  }

  RotationGauge make_rotation_gauge(const BodyBoundary          &boundary,
                                    const std::vector<Point<2>> &support_point,
                                    const Point<2> &centre, const double radius,
                                    const double stiffness)
  {
    RotationGauge gauge;
    for (unsigned q = 0; q < 4; ++q)
      {
        const double        angle = q * M_PI / 2;
        const Point<2>      target(centre[0] + radius * std::cos(angle),
                                   centre[1] + radius * std::sin(angle));
        const BoundaryNode *nearest = nullptr;
        for (const auto &node : boundary.nodes)
          if (!nearest || support_point[node.x_dof].distance(target) <
                              support_point[nearest->x_dof].distance(target))
            nearest = &node;
        const Point<2> &X           = support_point[nearest->x_dof];
        const double    scale       = 4 * radius * radius;
        gauge.dofs[2 * q]           = nearest->x_dof;
        gauge.dofs[2 * q + 1]       = nearest->y_dof;
        gauge.derivative[2 * q]     = -(X[1] - centre[1]) / scale;
        gauge.derivative[2 * q + 1] = (X[0] - centre[0]) / scale;
        if (q == 0)
          gauge.owned = nearest->owned;
      }
    gauge.stiffness = stiffness;
    return gauge;
  }

  void assemble_rotation_gauges(const std::vector<RotationGauge> &gauges, const Vector<double> &u,
                                const Vector<double> &start, const bool with_matrix,
                                FeBodies &system, double &energy)
  {
    for (const auto &gauge : gauges)
      {
        if (!gauge.owned)
          continue;
        const double rotation = gauge.rotation(u, start);
        energy += 0.5 * gauge.stiffness * rotation * rotation;
        const std::vector<types::global_dof_index> dofs(gauge.dofs.begin(), gauge.dofs.end());
        Vector<double>                             local_rhs(8);
        FullMatrix<double>                         local_matrix(8, 8);
        for (unsigned i = 0; i < 8; ++i)
          {
            local_rhs(i) = -gauge.stiffness * rotation * gauge.derivative[i];
            for (unsigned j = 0; j < 8; ++j)
              local_matrix(i, j) = gauge.stiffness * gauge.derivative[i] * gauge.derivative[j];
          }
        system.distribute(local_matrix, local_rhs, dofs, with_matrix);
      }
  }

  void add_rotation_gauge_couplings(const std::vector<RotationGauge> &gauges,
                                    DynamicSparsityPattern           &pattern)
  {
    for (const auto &gauge : gauges)
      if (gauge.owned)
        for (const auto i : gauge.dofs)
          for (const auto j : gauge.dofs)
            pattern.add(i, j);
  }
} // namespace softcrystal
