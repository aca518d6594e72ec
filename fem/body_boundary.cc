// Boundary faces and lumped boundary nodes of deformable bodies (see
// body_boundary.h).
#include "fem/body_boundary.h"

#include "common/errors.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <map>

namespace softcrystal
{
  using namespace dealii;

  DofTable make_dof_table(const DoFHandler<2> &dof_handler, const Mapping<2> &mapping)
  {
    const FiniteElement<2> &fe = dof_handler.get_fe();
    const unsigned          n  = dof_handler.n_dofs();
    DofTable                table{std::vector<Point<2>>(n), std::vector<unsigned>(n, 0),
                   std::vector<unsigned>(n, 0)};
    const Quadrature<2>     support(fe.get_unit_support_points());
    FEValues<2>             values(mapping, fe, support, update_quadrature_points);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        values.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned i = 0; i < dofs.size(); ++i)
          {
            table.support_point[dofs[i]] = values.quadrature_point(i);
            table.component[dofs[i]]     = fe.system_to_component_index(i).first;
            table.body[dofs[i]]          = cell->material_id();
          }
      }
    return table;
  }

  namespace
  {
    /// Chain the faces (nodes in parameter order) into one closed loop;
    /// empty if they do not close (an open boundary, a body with a hole).
    SurfaceLoop surface_loop(const BodyBoundary                                &body,
                             const std::map<types::global_dof_index, unsigned> &node_of_x_dof,
                             const std::vector<Point<2>>                       &support_point)
    {
      SurfaceLoop loop;
      if (body.faces.empty())
        return loop;
      std::vector<std::vector<unsigned>> ordered(body.faces.size()); // face nodes by xi
      std::multimap<unsigned, unsigned>  faces_at_vertex;
      for (unsigned f = 0; f < body.faces.size(); ++f)
        {
          const BoundaryFace   &face = body.faces[f];
          std::vector<unsigned> order(face.x_dof.size());
          for (unsigned k = 0; k < order.size(); ++k)
            order[k] = k;
          std::sort(order.begin(), order.end(), [&](unsigned a, unsigned b) {
            return face.segment.xi[a] < face.segment.xi[b];
          });
          for (const unsigned k : order)
            {
              const auto it = node_of_x_dof.find(face.x_dof[k]);
              if (it == node_of_x_dof.end())
                return loop;
              ordered[f].push_back(it->second);
            }
          faces_at_vertex.insert({ordered[f].front(), f});
          faces_at_vertex.insert({ordered[f].back(), f});
        }
      std::vector<unsigned> chain = ordered[0];
      std::vector<bool>     used(body.faces.size(), false);
      used[0]                                              = true;
      std::vector<std::pair<unsigned, unsigned>> face_span = {{0, 0}}; // face, first chain index
      for (unsigned step = 1; step < body.faces.size(); ++step)
        {
          const unsigned end  = chain.back();
          int            next = -1;
          for (auto [it, last] = faces_at_vertex.equal_range(end); it != last; ++it)
            if (!used[it->second])
              next = int(it->second);
          if (next < 0)
            return SurfaceLoop();
          used[next]                  = true;
          std::vector<unsigned> nodes = ordered[next];
          if (nodes.front() != end)
            std::reverse(nodes.begin(), nodes.end());
          face_span.push_back({unsigned(next), unsigned(chain.size() - 1)});
          chain.insert(chain.end(), nodes.begin() + 1, nodes.end());
        }
      if (chain.back() != chain.front() || chain.size() != body.nodes.size() + 1)
        return SurfaceLoop();
      chain.pop_back();
      loop.nodes = chain;
      loop.segments_of_face.resize(body.faces.size());
      const unsigned per_face = ordered[0].size() - 1;
      for (const auto &[face, first] : face_span)
        for (unsigned k = 0; k < per_face; ++k)
          loop.segments_of_face[face].push_back((first + k) % chain.size());
      // Counter-clockwise (positive area): the outward normal is (t_y, -t_x).
      double area = 0;
      for (unsigned i = 0; i < chain.size(); ++i)
        {
          const Point<2> &a = support_point[body.nodes[chain[i]].x_dof];
          const Point<2> &b = support_point[body.nodes[chain[(i + 1) % chain.size()]].x_dof];
          area += a[0] * b[1] - b[0] * a[1];
        }
      loop.segment.orientation = area > 0 ? 1 : -1;
      return loop;
    }
  } // namespace

  std::vector<BodyBoundary>
  collect_body_boundaries(const DoFHandler<2> &dof_handler, const Mapping<2> &mapping,
                          const unsigned degree, const std::vector<Point<2>> &support_point,
                          const IndexSet &owned, const FaceBody &face_body,
                          const std::vector<Point<2>> &centres)
  {
    const FiniteElement<2> &fe = dof_handler.get_fe();
    const QGaussLobatto<1>  lobatto(degree + 1);
    FEFaceValues<2> face_values(mapping, fe, lobatto, update_quadrature_points | update_JxW_values);
    // Face node k sits at xi = 0, 1, then the interior Lobatto points
    // (deal.II's face dof order for FE_Q).
    std::vector<double> node_xi = {0.0, 1.0};
    for (unsigned j = 1; j < degree; ++j)
      node_xi.push_back(lobatto.point(j)[0]);

    std::vector<BodyBoundary>                                bodies(centres.size());
    std::vector<std::map<types::global_dof_index, unsigned>> node_of_x_dof(centres.size());
    std::vector<double>                                      smallest(centres.size(), INFINITY);
    std::vector<double>                                      longest(centres.size(), 0.0);
    std::vector<types::global_dof_index>                     face_dofs(fe.n_dofs_per_face());
    for (const auto &cell : dof_handler.active_cell_iterators())
      for (const unsigned f : cell->face_indices())
        {
          if (!cell->face(f)->at_boundary())
            continue;
          const int b = face_body(cell, f);
          if (b < 0)
            continue;
          cell->face(f)->get_dof_indices(face_dofs);
          BoundaryFace face;
          face.segment.xi = node_xi;
          face.x_dof.assign(degree + 1, 0);
          face.y_dof.assign(degree + 1, 0);
          for (unsigned i = 0; i < face_dofs.size(); ++i)
            {
              const auto [component, index] = fe.face_system_to_component_index(i);
              (component == 0 ? face.x_dof : face.y_dof)[index] = face_dofs[i];
            }
          const double length = cell->face(f)->measure();
          if (support_point[face.x_dof[0]].distance(cell->face(f)->vertex(0)) > 1e-9 * length)
            throw NumericalError("body boundary: face node order does not follow the face");
          // Outward normal: away from the body's centre.
          std::vector<std::array<double, 2>> nodes;
          for (unsigned k = 0; k <= degree; ++k)
            nodes.push_back({support_point[face.x_dof[k]][0], support_point[face.y_dof[k]][1]});
          double n[2];
          segment_gap(face.segment, 0.5, {0.0, 0.0}, nodes, n);
          const SegmentPoint<double> mid = evaluate_segment(face.segment, 0.5, nodes);
          if (n[0] * (mid.x[0] - centres[b][0]) + n[1] * (mid.x[1] - centres[b][1]) < 0)
            face.segment.orientation = -1;
          face.owned = cell->is_locally_owned();
          bodies[b].faces.push_back(face);
          smallest[b] = std::min(smallest[b], length);
          longest[b]  = std::max(longest[b], length);

          face_values.reinit(cell, f);
          for (unsigned q = 0; q < lobatto.size(); ++q)
            {
              unsigned nearest = 0;
              for (unsigned k = 1; k <= degree; ++k)
                if (support_point[face.x_dof[k]].distance(face_values.quadrature_point(q)) <
                    support_point[face.x_dof[nearest]].distance(face_values.quadrature_point(q)))
                  nearest = k;
              const auto dof = face.x_dof[nearest];
              if (!node_of_x_dof[b].count(dof))
                {
                  node_of_x_dof[b][dof] = bodies[b].nodes.size();
                  BoundaryNode node;
                  node.x_dof = dof;
                  node.y_dof = face.y_dof[nearest];
                  node.owned = owned.is_element(dof);
                  bodies[b].nodes.push_back(node);
                }
              bodies[b].nodes[node_of_x_dof[b][dof]].weight += face_values.JxW(q);
            }
        }
    for (unsigned b = 0; b < bodies.size(); ++b)
      {
        bodies[b].node_spacing = smallest[b] / degree;
        bodies[b].longest_face = longest[b];
        bodies[b].loop         = surface_loop(bodies[b], node_of_x_dof[b], support_point);
      }
    return bodies;
  }
} // namespace softcrystal
