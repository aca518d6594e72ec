// Gmsh meshes of the FE contact cell (physics brief, section 4): the half
// disk facing the contact, or the quarter disk with the mirror symmetry
// about the line of centres, radius R, contact point at the origin and the
// centre at (0, R); quadrilaterals, graded towards the contact point.
//
// Boundary ids (physical groups): 1 contact arc, 2 cut line (the diameter
// y = R, moved rigidly), 3 symmetry line x = 0 (quarter only).  The arc
// carries manifold id 1: a SphericalManifold about the centre, so that
// refinement and a MappingQ follow the circle.
#pragma once

#include <deal.II/grid/tria.h>

#include <filesystem>
#include <vector>

namespace softcrystal
{
  namespace boundary
  {
    constexpr unsigned contact  = 1;
    constexpr unsigned cut      = 2;
    constexpr unsigned symmetry = 3;
  } // namespace boundary

  struct DiskMeshSettings
  {
    double radius       = 5.0;  ///< R [mm]
    bool   quarter      = true; ///< quarter (symmetry) or half disk
    double contact_size = 0.05; ///< element size at the contact point / R
    double far_size     = 0.25; ///< element size away from it / R
    double grading      = 0.4;  ///< distance / R over which the size grows
  };

  /// Meshes with Gmsh (C++ API) and writes an MSH 2.2 file (atomically).
  void write_disk_mesh(const DiskMeshSettings &settings, const std::filesystem::path &file);

  /// Reads the mesh into `triangulation` (boundary ids from the physical
  /// groups) and attaches the spherical manifold to the arc.
  void read_disk_mesh(const std::filesystem::path &file, double radius,
                      dealii::Triangulation<2> &triangulation);

  /// One body of a contact cell: a quarter-disk mesh file (write_disk_mesh)
  /// and its radius.  Body 0 sits above the contact point (centre (0, R0)),
  /// body 1 is mirrored below it (centre (0, -R1)).
  struct CellBodyMesh
  {
    std::filesystem::path file;
    double                radius = 0;
  };

  /// Boundary id of a body's boundary part (boundary::contact/cut/symmetry).
  constexpr unsigned body_boundary(const unsigned body, const unsigned part)
  {
    return 10 * body + part;
  }

  /// The contact cell's bodies in one triangulation: body b has material id
  /// b, boundary ids body_boundary(b, ...), and manifold id b + 1 on its arc
  /// (a SphericalManifold about its centre).  The bodies share no vertex,
  /// not even at the contact point.
  void read_contact_cell_mesh(const std::vector<CellBodyMesh> &bodies,
                              dealii::Triangulation<2>        &triangulation);
} // namespace softcrystal
