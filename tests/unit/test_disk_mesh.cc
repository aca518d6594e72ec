// Gmsh contact-cell meshes: all quadrilaterals, boundary ids present, no
// inverted cells (J x W > 0 at every quadrature point of a MappingQ2), and
// the area converges to pi R^2 / 2 (half) or / 4 (quarter) under refinement;
// the multi-contact cell's whole disk has nodes at its contact angles and pins.
#include "common/errors.h"
#include "meshes/disk_mesh.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_nothing.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

using namespace softcrystal;

namespace
{
  /// Area with a MappingQ2 and the smallest J x W found.
  std::pair<double, double> area(const dealii::Triangulation<2> &tria)
  {
    const dealii::FE_Q<2>     fe(1);
    const dealii::MappingQ<2> mapping(2);
    const dealii::QGauss<2>   quadrature(4);
    dealii::FEValues<2>       values(mapping, fe, quadrature, dealii::update_JxW_values);
    double                    total = 0, smallest = INFINITY;
    dealii::DoFHandler<2>     dofs(tria);
    dofs.distribute_dofs(fe);
    for (const auto &cell : dofs.active_cell_iterators())
      {
        values.reinit(cell);
        for (unsigned q = 0; q < quadrature.size(); ++q)
          {
            total += values.JxW(q);
            smallest = std::min(smallest, values.JxW(q));
          }
      }
    return {total, smallest};
  }
} // namespace

class DiskMesh : public ::testing::TestWithParam<bool>
{
};

TEST_P(DiskMesh, QuadrilateralsWithBoundaryIdsAndConvergingArea)
{
  const bool       quarter = GetParam();
  DiskMeshSettings settings;
  settings.radius  = 5;
  settings.quarter = quarter;
  const auto file  = std::filesystem::temp_directory_path() /
                    (std::string("softcrystal_disk_") + (quarter ? "q" : "h") + ".msh");
  write_disk_mesh(settings, file);
  dealii::Triangulation<2> tria;
  read_disk_mesh(file, settings.radius, tria);
  std::filesystem::remove(file);
  ASSERT_GT(tria.n_active_cells(), 10u);
  double near = INFINITY, far = 0;
  for (const auto &cell : tria.active_cell_iterators())
    {
      EXPECT_EQ(cell->reference_cell(), dealii::ReferenceCells::Quadrilateral);
      const double distance = cell->center().norm(); // contact point at the origin
      if (distance < 0.1 * settings.radius)
        near = std::min(near, cell->diameter());
      if (distance > 0.8 * settings.radius)
        far = std::max(far, cell->diameter());
    }
  // Graded towards the contact point: sizes 0.05 R there, 0.25 R far away.
  EXPECT_LT(near, 0.3 * far);
  std::set<unsigned> ids;
  for (const auto &face : tria.active_face_iterators())
    if (face->at_boundary())
      ids.insert(face->boundary_id());
  EXPECT_TRUE(ids.count(boundary::contact));
  EXPECT_TRUE(ids.count(boundary::cut));
  EXPECT_EQ(ids.count(boundary::symmetry), quarter ? 1u : 0u);
  const double exact          = M_PI * 25 / (quarter ? 4 : 2);
  double       previous_error = INFINITY;
  for (int level = 0; level < 3; ++level)
    {
      if (level > 0)
        tria.refine_global(1);
      const auto [a, smallest] = area(tria);
      EXPECT_GT(smallest, 0) << "inverted cell at level " << level;
      const double error = std::abs(a - exact) / exact;
      EXPECT_LT(error, previous_error) << "level " << level;
      previous_error = error;
    }
  EXPECT_LT(previous_error, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Shapes, DiskMesh, ::testing::Values(true, false),
                         [](const auto &info) { return info.param ? "quarter" : "half"; });

TEST(HalfDiskMesh, AnArcSizeMeshesTheWholeArcFineAndTheInsideCoarse)
{
  // The multi-contact cell's deformable indenter: its arc nodes are the
  // slaves, fine all along the arc, not only at the contact point.
  const auto arc_faces = [](const double arc_size) {
    DiskMeshSettings settings;
    settings.radius   = 5;
    settings.quarter  = false;
    settings.arc_size = arc_size;
    const auto file   = std::filesystem::temp_directory_path() / "softcrystal_disk_arc.msh";
    write_disk_mesh(settings, file);
    dealii::Triangulation<2> tria;
    read_disk_mesh(file, settings.radius, tria);
    std::filesystem::remove(file);
    double longest = 0;
    for (const auto &face : tria.active_face_iterators())
      if (face->at_boundary() && face->boundary_id() == boundary::contact)
        longest = std::max(longest, face->measure());
    return std::make_pair(longest, tria.n_active_cells());
  };
  const auto [plain, plain_cells] = arc_faces(0);
  const auto [fine, fine_cells]   = arc_faces(0.1);
  EXPECT_LE(fine, 0.1 * 5 * 1.3);         // Gmsh meets its size field within 30 %
  EXPECT_GT(plain, 2 * fine);             // the contact point's grading alone leaves the arc coarse
  EXPECT_LT(fine_cells, 4 * plain_cells); // the inside stays at the far size
  DiskMeshSettings bad;
  bad.arc_size = 2 * bad.far_size;
  EXPECT_THROW(write_disk_mesh(bad, std::filesystem::temp_directory_path() / "never.msh"),
               InputError);
}

TEST(FullDiskMesh, ContactAnglesAreNodesWithFineFacesAndThePinsAreVertices)
{
  // The multi-contact cell's disk: a vertex at every contact angle (one
  // off the quadrants), the rim faces there contact_size R long, coarser
  // away from them, and vertices at the centre and (R/2, 0) for the pin.
  FullDiskMeshSettings settings;
  settings.radius         = 5;
  settings.boundary_size  = 0.1;
  settings.centre_size    = 0.3;
  settings.contact_angles = {0, 2.0, M_PI};
  settings.contact_size   = 0.01;
  settings.grading        = 0.3;
  settings.pin_points     = true;
  const auto file = std::filesystem::temp_directory_path() / "softcrystal_full_disk_contacts.msh";
  write_full_disk_mesh(settings, file);
  dealii::Triangulation<2> tria;
  read_crystal_mesh({{file, dealii::Point<2>(), 0}}, tria);
  std::filesystem::remove(file);
  const auto has_vertex = [&](const dealii::Point<2> &p) {
    for (const auto &v : tria.get_vertices())
      if (v.distance(p) < 1e-9)
        return true;
    return false;
  };
  const double R = settings.radius;
  EXPECT_TRUE(has_vertex(dealii::Point<2>()));
  EXPECT_TRUE(has_vertex(dealii::Point<2>(R / 2, 0)));
  for (const double a : settings.contact_angles)
    {
      EXPECT_TRUE(has_vertex(dealii::Point<2>(R * std::cos(a), R * std::sin(a)))) << a;
      double at_contact = INFINITY;
      for (const auto &face : tria.active_face_iterators())
        if (face->at_boundary() &&
            face->center().distance(dealii::Point<2>(R * std::cos(a), R * std::sin(a))) < 0.05 * R)
          at_contact = std::min(at_contact, face->measure());
      EXPECT_LT(at_contact, 2.5 * settings.contact_size * R) << a;
    }
  double far_from_contacts = 0; // at 3 pi / 2, 1.6 R from the nearest contact
  for (const auto &face : tria.active_face_iterators())
    if (face->at_boundary() && face->center().distance(dealii::Point<2>(0, -R)) < 0.2 * R)
      far_from_contacts = std::max(far_from_contacts, face->measure());
  EXPECT_GT(far_from_contacts, 0.5 * settings.boundary_size * R);
  EXPECT_GT(area(tria).second, 0);
}

TEST(FullDiskMesh, ContactAnglesBesideAQuadrantPointOrEachOtherMakeNoSliverFace)
{
  // The FE crystal's graded rims: contact angles come from the lattice, in
  // each disk's rotated frame, so one may fall a hair from a quadrant point
  // or from another contact angle.  Points closer than half a contact
  // element are one node; no rim face is shorter than a fraction of the
  // contact size (a sliver face would set the whole body's node spacing,
  // hence its penalty and penetration tolerance).
  FullDiskMeshSettings settings;
  settings.radius         = 5;
  settings.boundary_size  = 0.2;
  settings.centre_size    = 0.4;
  settings.contact_size   = 0.05;
  settings.contact_angles = {1e-4, 2.0, 2.0 + 1e-3, M_PI / 2 - 2e-3};
  const auto file = std::filesystem::temp_directory_path() / "softcrystal_full_disk_merged.msh";
  write_full_disk_mesh(settings, file);
  dealii::Triangulation<2> tria;
  read_crystal_mesh({{file, dealii::Point<2>(), 0}}, tria);
  std::filesystem::remove(file);
  const double R        = settings.radius;
  double       shortest = INFINITY;
  for (const auto &face : tria.active_face_iterators())
    if (face->at_boundary())
      shortest = std::min(shortest, face->measure());
  EXPECT_GT(shortest, 0.2 * settings.contact_size * R);
  for (const double a : settings.contact_angles)
    {
      double nearest = INFINITY;
      for (const auto &v : tria.get_vertices())
        nearest = std::min(nearest, v.distance(dealii::Point<2>(R * std::cos(a), R * std::sin(a))));
      EXPECT_LT(nearest, 0.5 * settings.contact_size * R) << a;
    }
  EXPECT_GT(area(tria).second, 0);
}
