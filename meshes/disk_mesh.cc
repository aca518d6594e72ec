// Gmsh half- and quarter-disk meshes (see disk_mesh.h).
#include "meshes/disk_mesh.h"

#include "common/errors.h"
#include "common/files.h"

#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/manifold_lib.h>

#include <gmsh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    std::mutex gmsh_lock; // the Gmsh API has one global model

    /// Meshes the current Gmsh model (size from its background field) into
    /// quadrilaterals and writes it as MSH 2.2 (atomically); finalizes Gmsh.
    void generate_and_write(const std::filesystem::path &file)
    {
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

    /// Background size: `near` within `near_distance` of what the Distance
    /// field measures from, growing linearly to `far` at `far_distance`.
    int size_from(const int distance_field, const double near, const double far,
                  const double near_distance, const double far_distance)
    {
      const int threshold = gmsh::model::mesh::field::add("Threshold");
      gmsh::model::mesh::field::setNumber(threshold, "InField", distance_field);
      gmsh::model::mesh::field::setNumber(threshold, "SizeMin", near);
      gmsh::model::mesh::field::setNumber(threshold, "SizeMax", far);
      gmsh::model::mesh::field::setNumber(threshold, "DistMin", near_distance);
      gmsh::model::mesh::field::setNumber(threshold, "DistMax", far_distance);
      return threshold;
    }
    void grow_size_from(const int distance_field, const double near, const double far,
                        const double near_distance, const double far_distance)
    {
      gmsh::model::mesh::field::setAsBackgroundMesh(
          size_from(distance_field, near, far, near_distance, far_distance));
    }

    /// Reads an MSH file into `mesh` (boundary ids from its physical groups).
    void read_msh(const std::filesystem::path &file, dealii::Triangulation<2> &mesh)
    {
      dealii::GridIn<2> in;
      in.attach_triangulation(mesh);
      std::ifstream stream(file);
      if (!stream)
        throw InputError(file.string(), "cannot open mesh", "a readable .msh file");
      in.read_msh(stream);
    }

    /// Appends one body's mesh to the lists create_triangulation takes:
    /// vertices moved by `place`, cell vertices in `order`, material id
    /// `body`, each boundary line with boundary_of(id) and manifold_of(id)
    /// of its Gmsh boundary id.
    void append_body(const dealii::Triangulation<2>                                  &mesh,
                     const std::function<dealii::Point<2>(const dealii::Point<2> &)> &place,
                     const std::array<unsigned, 4> &order, const unsigned body,
                     const std::function<unsigned(unsigned)> &boundary_of,
                     const std::function<unsigned(unsigned)> &manifold_of,
                     std::vector<dealii::Point<2>>           &vertices,
                     std::vector<dealii::CellData<2>> &cells, dealii::SubCellData &faces)
    {
      const unsigned offset = vertices.size();
      for (const auto &v : mesh.get_vertices())
        vertices.push_back(place(v));
      for (const auto &cell : mesh.active_cell_iterators())
        {
          dealii::CellData<2> data;
          for (unsigned i = 0; i < 4; ++i)
            data.vertices[i] = offset + cell->vertex_index(order[i]);
          data.material_id = body;
          cells.push_back(data);
          for (const unsigned f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                dealii::CellData<1> line;
                line.vertices[0] = offset + cell->face(f)->vertex_index(0);
                line.vertices[1] = offset + cell->face(f)->vertex_index(1);
                line.boundary_id = boundary_of(cell->face(f)->boundary_id());
                line.manifold_id = manifold_of(cell->face(f)->boundary_id());
                faces.boundary_lines.push_back(line);
              }
        }
    }

    /// The rigid placement v -> origin + Q(rotation) v.
    std::function<dealii::Point<2>(const dealii::Point<2> &)>
    placed_at(const dealii::Point<2> &origin, const double rotation)
    {
      const double c = std::cos(rotation), s = std::sin(rotation);
      return [origin, c, s](const dealii::Point<2> &v) {
        return dealii::Point<2>(origin[0] + c * v[0] - s * v[1], origin[1] + s * v[0] + c * v[1]);
      };
    }

    /// Appends a whole disk of the FE crystal (rim boundary::contact,
    /// manifold id body + 1, placed at its centre and rotation).
    void append_whole_disk(const dealii::Triangulation<2> &mesh, const CrystalBodyMesh &body,
                           std::vector<dealii::Point<2>>    &vertices,
                           std::vector<dealii::CellData<2>> &cells, dealii::SubCellData &faces)
    {
      append_body(
          mesh, placed_at(body.centre, body.rotation), {0, 1, 2, 3}, body.body,
          [](unsigned) { return boundary::contact; }, [&body](unsigned) { return body.body + 1; },
          vertices, cells, faces);
    }
  } // namespace

  void write_disk_mesh(const DiskMeshSettings &s, const std::filesystem::path &file)
  {
    if (!(s.radius > 0) || !(s.contact_size > 0) || !(s.far_size >= s.contact_size) ||
        !(s.grading > 0) || !(s.arc_size >= 0 && s.arc_size <= s.far_size))
      throw InputError("disk mesh", "radius, sizes or grading",
                       "R > 0, 0 < contact size <= far size, 0 <= arc size <= far size, "
                       "grading > 0");
    const std::lock_guard<std::mutex> lock(gmsh_lock);
    const double                      R = s.radius;
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::model::add("disk");
    namespace geo            = gmsh::model::geo;
    const int        centre  = geo::addPoint(0, R, 0);
    const int        contact = geo::addPoint(0, 0, 0);
    const int        right   = geo::addPoint(R, R, 0);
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
    namespace field    = gmsh::model::mesh::field;
    const int distance = field::add("Distance");
    field::setNumbers(distance, "PointsList", {double(contact)});
    if (!(s.arc_size > 0))
      grow_size_from(distance, s.contact_size * R, s.far_size * R, 0.5 * s.contact_size * R,
                     s.grading * R);
    else
      {
        const int from_point = size_from(distance, s.contact_size * R, s.far_size * R,
                                         0.5 * s.contact_size * R, s.grading * R);
        const int from_arc   = field::add("Distance");
        field::setNumbers(from_arc, "CurvesList", std::vector<double>(arcs.begin(), arcs.end()));
        field::setNumber(from_arc, "NumPointsPerCurve", 200);
        const int along_arc = size_from(from_arc, std::max(s.arc_size, s.contact_size) * R,
                                        s.far_size * R, 0, s.grading * R);
        const int smallest  = field::add("Min");
        field::setNumbers(smallest, "FieldsList", {double(from_point), double(along_arc)});
        field::setAsBackgroundMesh(smallest);
      }
    generate_and_write(file);
  }

  void write_full_disk_mesh(const FullDiskMeshSettings &s, const std::filesystem::path &file)
  {
    if (!(s.radius > 0) || !(s.boundary_size > 0) || !(s.centre_size >= s.boundary_size))
      throw InputError("full disk mesh",
                       "R = " + short_string(s.radius) + ", boundary size " +
                           short_string(s.boundary_size) + ", centre size " +
                           short_string(s.centre_size),
                       "R > 0, 0 < boundary size <= centre size");
    if (!s.contact_angles.empty() &&
        (!(s.contact_size > 0 && s.contact_size <= s.boundary_size) || !(s.grading > 0)))
      throw InputError("full disk mesh",
                       "contact size " + short_string(s.contact_size) + ", grading " +
                           short_string(s.grading),
                       "0 < contact size <= boundary size, grading > 0");
    const std::lock_guard<std::mutex> lock(gmsh_lock);
    const double                      R = s.radius;
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::model::add("full disk");
    namespace geo    = gmsh::model::geo;
    const int centre = geo::addPoint(0, 0, 0);
    // The rim through the contact points and the quadrant points (every arc
    // below pi), in order of angle.  Points closer than half a contact
    // element are one (a contact point takes a quadrant point's place), so
    // that no sliver arc makes a tiny element.
    const auto wrapped = [](double a) {
      return std::fmod(std::fmod(a, 2 * M_PI) + 2 * M_PI, 2 * M_PI);
    };
    const double        merge = s.contact_angles.empty() ? 1e-9 : 0.5 * s.contact_size;
    std::vector<double> angles;
    const auto          add_point = [&](const double a) {
      for (const double b : angles)
        if (std::abs(std::remainder(a - b, 2 * M_PI)) < merge)
          return;
      angles.push_back(wrapped(a));
    };
    for (const double a : s.contact_angles)
      add_point(a);
    for (const double a : {0.0, M_PI / 2, M_PI, 3 * M_PI / 2})
      add_point(a);
    std::sort(angles.begin(), angles.end());
    std::vector<int> rim, arcs;
    for (const double a : angles)
      rim.push_back(geo::addPoint(R * std::cos(a), R * std::sin(a), 0));
    for (std::size_t k = 0; k < rim.size(); ++k)
      arcs.push_back(geo::addCircleArc(rim[k], centre, rim[(k + 1) % rim.size()]));
    const int surface = geo::addPlaneSurface({geo::addCurveLoop(arcs)});
    const int pin     = s.pin_points ? geo::addPoint(R / 2, 0, 0) : 0;
    geo::synchronize();
    if (s.pin_points)
      gmsh::model::mesh::embed(0, {centre, pin}, 2, surface);
    gmsh::model::addPhysicalGroup(1, arcs, boundary::contact);
    gmsh::model::addPhysicalGroup(2, {surface}, 1);
    namespace field    = gmsh::model::mesh::field;
    const int distance = field::add("Distance");
    field::setNumbers(distance, "CurvesList", std::vector<double>(arcs.begin(), arcs.end()));
    field::setNumber(distance, "NumPointsPerCurve", 200);
    // Recombination and subdivision halve the edges: ask for twice the size.
    const int rim_size =
        size_from(distance, 2 * s.boundary_size * R, 2 * s.centre_size * R, 0, 0.6 * R);
    if (s.contact_angles.empty())
      field::setAsBackgroundMesh(rim_size);
    else
      {
        std::vector<double> points;
        for (const double a : s.contact_angles)
          for (std::size_t k = 0; k < angles.size(); ++k)
            if (std::abs(std::remainder(a - angles[k], 2 * M_PI)) < merge)
              {
                points.push_back(rim[k]);
                break;
              }
        const int contacts = field::add("Distance");
        field::setNumbers(contacts, "PointsList", points);
        const int contact_size = size_from(contacts, 2 * s.contact_size * R, 2 * s.centre_size * R,
                                           0.5 * s.contact_size * R, s.grading * R);
        const int smallest     = field::add("Min");
        field::setNumbers(smallest, "FieldsList", {double(rim_size), double(contact_size)});
        field::setAsBackgroundMesh(smallest);
      }
    generate_and_write(file);
  }

  void read_crystal_mesh(const std::vector<CrystalBodyMesh> &bodies,
                         dealii::Triangulation<2>           &triangulation)
  {
    using namespace dealii;
    std::vector<Point<2>>                                              vertices;
    std::vector<CellData<2>>                                           cells;
    SubCellData                                                        faces;
    std::map<std::filesystem::path, std::unique_ptr<Triangulation<2>>> read;
    for (const CrystalBodyMesh &body : bodies)
      {
        auto &mesh = read[body.file];
        if (!mesh)
          {
            mesh = std::make_unique<Triangulation<2>>();
            read_msh(body.file, *mesh);
          }
        append_whole_disk(*mesh, body, vertices, cells, faces);
      }
    triangulation.create_triangulation(vertices, cells, faces);
    for (const CrystalBodyMesh &body : bodies)
      triangulation.set_manifold(body.body + 1, SphericalManifold<2>(body.centre));
  }

  void read_multi_contact_cell_mesh(const std::filesystem::path       &disk,
                                    const std::vector<PlacedHalfDisk> &indenters,
                                    dealii::Triangulation<2>          &triangulation)
  {
    using namespace dealii;
    std::vector<Point<2>>    vertices;
    std::vector<CellData<2>> cells;
    SubCellData              faces;
    Triangulation<2>         whole;
    read_msh(disk, whole);
    append_whole_disk(whole, {disk, Point<2>(), 0, 0}, vertices, cells, faces);
    std::vector<Point<2>> centres;
    for (unsigned k = 0; k < indenters.size(); ++k)
      {
        const PlacedHalfDisk &indenter = indenters[k];
        Triangulation<2>      half;
        read_msh(indenter.file, half);
        // The rotation by angle - pi/2 takes the mesh's +y (contact point to
        // centre) to e; a rotation keeps the cells' vertex order.
        const auto place = placed_at(indenter.contact_point, indenter.angle - M_PI / 2);
        centres.push_back(place(Point<2>(0, indenter.radius)));
        const unsigned body = k + 1;
        append_body(
            half, place, {0, 1, 2, 3}, body,
            [body](unsigned id) { return body_boundary(body, id); },
            [body](unsigned id) {
              return id == boundary::contact ? body + 1 : numbers::flat_manifold_id;
            },
            vertices, cells, faces);
      }
    triangulation.create_triangulation(vertices, cells, faces);
    triangulation.set_manifold(1, SphericalManifold<2>(Point<2>()));
    for (unsigned k = 0; k < centres.size(); ++k)
      triangulation.set_manifold(k + 2, SphericalManifold<2>(centres[k]));
  }

  void read_disk_mesh(const std::filesystem::path &file, const double radius,
                      dealii::Triangulation<2> &triangulation)
  {
    read_msh(file, triangulation);
    for (const auto &face : triangulation.active_face_iterators())
      if (face->at_boundary() && face->boundary_id() == boundary::contact)
        face->set_manifold_id(1);
    triangulation.set_manifold(1, dealii::SphericalManifold<2>(dealii::Point<2>(0, radius)));
  }

  void read_contact_cell_mesh(const std::vector<CellBodyMesh> &bodies,
                              dealii::Triangulation<2>        &triangulation)
  {
    using namespace dealii;
    if (bodies.empty() || bodies.size() > 2)
      throw InputError("contact cell mesh", std::to_string(bodies.size()) + " bodies", "1 or 2");
    std::vector<Point<2>>    vertices;
    std::vector<CellData<2>> cells;
    SubCellData              faces;
    for (unsigned b = 0; b < bodies.size(); ++b)
      {
        Triangulation<2> body;
        read_disk_mesh(bodies[b].file, bodies[b].radius, body);
        const bool mirrored = b == 1;
        // Mirroring y swaps the rows of a cell's lexicographic vertex order.
        append_body(
            body, [&](const Point<2> &v) { return Point<2>(v[0], mirrored ? -v[1] : v[1]); },
            mirrored ? std::array<unsigned, 4>{2, 3, 0, 1} : std::array<unsigned, 4>{0, 1, 2, 3}, b,
            [b](unsigned id) { return body_boundary(b, id); },
            [b](unsigned id) {
              return id == boundary::contact ? b + 1 : numbers::flat_manifold_id;
            },
            vertices, cells, faces);
      }
    triangulation.create_triangulation(vertices, cells, faces);
    for (unsigned b = 0; b < bodies.size(); ++b)
      triangulation.set_manifold(
          b + 1, SphericalManifold<2>(Point<2>(0, b == 0 ? bodies[b].radius : -bodies[b].radius)));
  }
} // namespace softcrystal
