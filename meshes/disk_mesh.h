// Gmsh meshes of the FE contact cell (physics brief, section 4) and of the
// FE crystal (full disks, placed and rotated): for the cell, the half
// disk facing the contact, or the quarter disk with the mirror symmetry
// about the line of centres, radius R, contact point at the origin and the
// centre at (0, R); quadrilaterals, graded towards the contact point.
//
// Boundary ids (physical groups): 1 contact arc, 2 cut line (the diameter
// y = R, moved rigidly), 3 symmetry line x = 0 (quarter only).  The arc
// carries manifold id 1: a SphericalManifold about the centre, so that
// refinement and a MappingQ follow the circle.
#pragma once

#include <deal.II/base/point.h>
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
    /// > 0: the element size along the arc too / R, growing to far_size
    /// over `grading` inwards (a multi-contact cell's deformable indenter,
    /// whose contact spreads along its arc); 0: by the contact point alone.
    double arc_size = 0;
  };

  /// Meshes with Gmsh (C++ API) and writes an MSH 2.2 file (atomically).
  void write_disk_mesh(const DiskMeshSettings &settings, const std::filesystem::path &file);

  /// Reads the mesh into `triangulation` (boundary ids from the physical
  /// groups) and attaches the spherical manifold to the arc.
  void read_disk_mesh(const std::filesystem::path &file, double radius,
                      dealii::Triangulation<2> &triangulation);

  /// A whole disk of radius R centred at the origin (the bodies of the FE
  /// crystal): size boundary_size R on the rim, growing to centre_size R
  /// at 0.6 R inwards.  All boundary faces have boundary id
  /// boundary::contact.
  struct FullDiskMeshSettings
  {
    double radius        = 5.0;
    double boundary_size = 0.1; ///< element size on the rim / R
    double centre_size   = 0.3; ///< element size inside / R
    /// Rim points where contacts act (the multi-contact cell's indenters)
    /// [rad]: each is a mesh node (points within half a contact element of
    /// one another or of a quadrant point are one), the size there is
    /// contact_size R, growing to boundary_size R over `grading` R.
    std::vector<double> contact_angles;
    double              contact_size = 0.02;
    double              grading      = 0.3;
    /// Mesh vertices at the centre and at (R/2, 0), where a problem can pin
    /// the disk's rigid motion.
    bool pin_points = false;
  };

  void write_full_disk_mesh(const FullDiskMeshSettings  &settings,
                            const std::filesystem::path &file);

  /// One disk of the FE crystal: its mesh file (write_full_disk_mesh, one
  /// file may serve many disks), where its centre goes and by how much the
  /// mesh is rotated about it [rad], and its body number.
  struct CrystalBodyMesh
  {
    std::filesystem::path file;
    dealii::Point<2>      centre;
    double                rotation = 0;
    unsigned              body     = 0; ///< its cells' material id
  };

  /// All disks in one triangulation, nothing shared: the disk of body b has
  /// material id b, its rim boundary::contact and manifold id b + 1 (a
  /// SphericalManifold about its centre).  Bodies may be left out (the FE
  /// crystal's rigid disks are not meshed).
  void read_crystal_mesh(const std::vector<CrystalBodyMesh> &bodies,
                         dealii::Triangulation<2>           &triangulation);

  /// A deformable indenter of the multi-contact cell: a half-disk mesh
  /// (write_disk_mesh, quarter = false) of radius r, its contact point
  /// placed at `contact_point` and its centre at contact_point + r e, e =
  /// (cos angle, sin angle): it faces the cell's disk from direction e.
  struct PlacedHalfDisk
  {
    std::filesystem::path file;
    double                radius = 0;
    dealii::Point<2>      contact_point;
    double                angle = 0; ///< [rad]
  };

  /// The multi-contact cell's bodies in one triangulation: the whole disk
  /// of `disk` (write_full_disk_mesh, centred at the origin) as body 0
  /// (boundary::contact, manifold 1), and indenter k as body k + 1 with
  /// boundary ids body_boundary(k + 1, ...) and manifold id k + 2 on its
  /// arc (a SphericalManifold about its centre).
  void read_multi_contact_cell_mesh(const std::filesystem::path       &disk,
                                    const std::vector<PlacedHalfDisk> &indenters,
                                    dealii::Triangulation<2>          &triangulation);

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
