// Gmsh half- and quarter-disk meshes (see disk_mesh.h).
#include "disk_mesh.h"

#include "common/errors.h"
#include "common/files.h"

#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/manifold_lib.h>

#include <gmsh.h>

#include <fstream>
#include <mutex>
#include <sstream>

namespace softcrystal
{
  void write_disk_mesh(const DiskMeshSettings &s, const std::filesystem::path &file)
  {
    if (!(s.radius > 0) || !(s.contact_size > 0) || !(s.far_size >= s.contact_size) ||
        !(s.grading > 0))
      throw InputError("disk mesh", "radius, sizes or grading",
                       "R > 0, 0 < contact size <= far size, grading > 0");
    static std::mutex gmsh_lock; // the Gmsh API has one global model
    const std::lock_guard<std::mutex> lock(gmsh_lock);
    const double R = s.radius;
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::model::add("disk");
    namespace geo = gmsh::model::geo;
    const int centre  = geo::addPoint(0, R, 0);
    const int contact = geo::addPoint(0, 0, 0);
    const int right   = geo::addPoint(R, R, 0);
    std::vector<int> arcs, cut, symmetry, loop;
    arcs.push_back(geo::addCircleArc(contact, centre, right));
    if (s.quarter)
      {
        cut.push_back(geo::addLine(right, centre));
        symmetry.push_back(geo::addLine(centre, contact));
        loop = {arcs[0], cut[0], symmetry[0]};
      }
    else
      {
        const int left = geo::addPoint(-R, R, 0);
        cut.push_back(geo::addLine(right, left));
        arcs.push_back(geo::addCircleArc(left, centre, contact));
        loop = {arcs[0], cut[0], arcs[1]};
      }
    const int surface = geo::addPlaneSurface({geo::addCurveLoop(loop)});
    geo::synchronize();
    gmsh::model::addPhysicalGroup(1, arcs, boundary::contact);
    gmsh::model::addPhysicalGroup(1, cut, boundary::cut);
    if (s.quarter)
      gmsh::model::addPhysicalGroup(1, symmetry, boundary::symmetry);
    gmsh::model::addPhysicalGroup(2, {surface}, 1);
    // Size grows from contact_size R at the contact point to far_size R.
    const int distance = gmsh::model::mesh::field::add("Distance");
    gmsh::model::mesh::field::setNumbers(distance, "PointsList", {double(contact)});
    const int threshold = gmsh::model::mesh::field::add("Threshold");
    gmsh::model::mesh::field::setNumber(threshold, "InField", distance);
    gmsh::model::mesh::field::setNumber(threshold, "SizeMin", s.contact_size * R);
    gmsh::model::mesh::field::setNumber(threshold, "SizeMax", s.far_size * R);
    gmsh::model::mesh::field::setNumber(threshold, "DistMin", 0.5 * s.contact_size * R);
    gmsh::model::mesh::field::setNumber(threshold, "DistMax", s.grading * R);
    gmsh::model::mesh::field::setAsBackgroundMesh(threshold);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    // Frontal-Delaunay triangles, recombined, then split into quadrilaterals
    // (Gmsh 4.8 crashes in its quad-oriented algorithm 8 with a background field).
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    gmsh::option::setNumber("Mesh.RecombineAll", 1);
    gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 1);
    gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 1); // all quadrilaterals
    gmsh::option::setNumber("Mesh.MshFileVersion", 2.2);
    gmsh::model::mesh::generate(2);
    const auto temp = std::filesystem::temp_directory_path() /
                      ("softcrystal_mesh_" + std::to_string(::getpid()) + ".msh");
    gmsh::write(temp.string());
    gmsh::finalize();
    const std::string text = read_file(temp);
    std::filesystem::remove(temp);
    write_file_atomically(file, text);
  }

  void read_disk_mesh(const std::filesystem::path &file, const double radius,
                      dealii::Triangulation<2> &triangulation)
  {
    dealii::GridIn<2> in;
    in.attach_triangulation(triangulation);
    std::ifstream stream(file);
    if (!stream)
      throw InputError(file.string(), "cannot open mesh", "a readable .msh file");
    in.read_msh(stream);
    for (const auto &face : triangulation.active_face_iterators())
      if (face->at_boundary() && face->boundary_id() == boundary::contact)
        face->set_manifold_id(1);
    triangulation.set_manifold(1, dealii::SphericalManifold<2>(dealii::Point<2>(0, radius)));
  }
} // namespace softcrystal
