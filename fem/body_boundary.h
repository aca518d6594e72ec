// The boundaries of deformable bodies as contact sees them, shared by the
// contact cell and the FE crystal:
//
//   faces: the boundary faces of a body, node dofs in face order, as master
//          segments (node_to_segment.h) oriented with the outward normal;
//   nodes: the boundary nodes with lumped Gauss-Lobatto weights
//          w_k = sum over faces of the quadrature weight at node k (the
//          reference arc length a node carries), the slave points.
//
// With Gauss-Lobatto support points the face quadrature points are the
// face nodes, so the lumping is exact for the node-to-segment potential
// sum_k w_k psi(g_k).  Lengths in mm.
#pragma once

#include "fem/node_to_segment.h"

#include <deal.II/base/index_set.h>
#include <deal.II/base/point.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <functional>
#include <vector>

namespace softcrystal
{
  struct BoundaryFace
  {
    std::vector<dealii::types::global_dof_index> x_dof, y_dof;
    MasterSegment                                segment;
    bool                                         owned = false; ///< its cell is this rank's
  };

  struct BoundaryNode
  {
    dealii::types::global_dof_index x_dof = 0, y_dof = 0;
    double                          weight = 0; ///< [mm] reference length it carries
    bool                            owned  = false;
  };

  /// A closed boundary as one loop of its nodes, the C1 master surface
  /// (node_to_segment.h, SplineSegment): segment i runs from loop node i to
  /// i + 1, shaped by i - 1 and i + 2 (modulo the loop's length).
  struct SurfaceLoop
  {
    std::vector<unsigned>              nodes;   ///< indices into BodyBoundary::nodes, in order
    SplineSegment                      segment; ///< orientation: outward normal
    std::vector<std::vector<unsigned>> segments_of_face; ///< per face: its loop segments

    bool     closed() const { return !nodes.empty(); }
    unsigned control_node(const unsigned segment, const unsigned k) const ///< k = 0..3
    {
      const unsigned n = nodes.size();
      return nodes[(segment + n - 1 + k) % n];
    }
  };

  struct BodyBoundary
  {
    std::vector<BoundaryFace> faces;
    std::vector<BoundaryNode> nodes;
    double                    node_spacing = 0; ///< smallest face length / degree
    double                    longest_face = 0; ///< on a graded rim, far above node_spacing
    SurfaceLoop               loop;             ///< empty if the boundary is not one closed curve
  };

  /// Reference position, vector component and body (cell material id) of
  /// every degree of freedom, from the mapping's support points (all cells
  /// are present on every rank of a shared triangulation).
  struct DofTable
  {
    std::vector<dealii::Point<2>> support_point;
    std::vector<unsigned>         component, body;
  };

  DofTable make_dof_table(const dealii::DoFHandler<2> &dof_handler,
                          const dealii::Mapping<2>    &mapping);

  /// Which body a boundary face (cell, face number) belongs to, or -1 if it
  /// takes no part in contact.
  using FaceBody =
      std::function<int(const dealii::DoFHandler<2>::active_cell_iterator &, unsigned face)>;

  /// The contact boundary of every body; `centres` orient the normals
  /// (outward: away from the body's centre).  `support_point` is the
  /// reference position of every dof, `owned` this rank's dofs.
  std::vector<BodyBoundary> collect_body_boundaries(
      const dealii::DoFHandler<2> &dof_handler, const dealii::Mapping<2> &mapping, unsigned degree,
      const std::vector<dealii::Point<2>> &support_point, const dealii::IndexSet &owned,
      const FaceBody &face_body, const std::vector<dealii::Point<2>> &centres);

  /// The control points' dofs (x then y of P0..P3) and current positions
  /// of a loop's spline segment.
  struct SplineNodes
  {
    std::array<dealii::types::global_dof_index, 8> dofs{};
    std::vector<std::array<double, 2>>             x;
  };

  /// Current position of the node with these dofs: reference + u.
  inline std::array<double, 2> current_position(const std::vector<dealii::Point<2>>  &support_point,
                                                const dealii::types::global_dof_index x_dof,
                                                const dealii::types::global_dof_index y_dof,
                                                const dealii::Vector<double>         &u)
  {
    return {support_point[x_dof][0] + u[x_dof], support_point[y_dof][1] + u[y_dof]};
  }

  /// Current positions of a face's nodes.
  inline std::vector<std::array<double, 2>>
  current_nodes(const std::vector<dealii::Point<2>> &support_point, const BoundaryFace &face,
                const dealii::Vector<double> &u)
  {
    std::vector<std::array<double, 2>> nodes;
    for (unsigned k = 0; k < face.x_dof.size(); ++k)
      nodes.push_back(current_position(support_point, face.x_dof[k], face.y_dof[k], u));
    return nodes;
  }

  /// The control points of spline segment `segment` of a closed boundary.
  inline SplineNodes spline_nodes(const BodyBoundary &body, const unsigned segment,
                                  const std::vector<dealii::Point<2>> &support_point,
                                  const dealii::Vector<double>        &u)
  {
    SplineNodes result;
    for (unsigned k = 0; k < 4; ++k)
      {
        const BoundaryNode &node = body.nodes[body.loop.control_node(segment, k)];
        result.dofs[2 * k]       = node.x_dof;
        result.dofs[2 * k + 1]   = node.y_dof;
        result.x.push_back(current_position(support_point, node.x_dof, node.y_dof, u));
      }
    return result;
  }
} // namespace softcrystal
