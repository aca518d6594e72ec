// VTU of a deformed FE body (see deformed_output.h).
#include "fem/deformed_output.h"

#include "common/files.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/fe/mapping_q_eulerian.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace softcrystal
{
  using namespace dealii;

  std::string write_deformed_vtu(const DeformedOutput &o, const std::filesystem::path &folder,
                                 const std::string &name, const unsigned index, const MPI_Comm comm)
  {
    const auto    &triangulation = o.dof_handler.get_triangulation();
    const unsigned n_cells       = triangulation.n_active_cells();
    const unsigned n_q           = o.quadrature.size();
    const unsigned rank          = Utilities::MPI::this_mpi_process(comm);
    Vector<float>  sxx(n_cells), syy(n_cells), sxy(n_cells), mises(n_cells), jac(n_cells),
        lambda3(n_cells), body(n_cells), owner(n_cells);
    const MappingQ<2>                mapping(o.degree);
    FEValues<2>                      values(mapping, o.dof_handler.get_fe(), o.quadrature,
                                            update_gradients | update_JxW_values);
    const FEValuesExtractors::Vector displacement(0);
    std::vector<Tensor<2, 2>>        gradients(n_q);
    for (const auto &cell : o.dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        values.reinit(cell);
        values[displacement].get_function_gradients(o.solution, gradients);
        Tensor<2, 3> sigma;
        double       area = 0, J = 0, stretch = 0;
        for (unsigned q = 0; q < n_q; ++q)
          {
            const MaterialResponse r =
                o.material(cell->material_id())
                    .response(unit_symmetric_tensor<2>() + gradients[q],
                              o.lambda3[cell->active_cell_index() * n_q + q]);
            sigma += r.cauchy * values.JxW(q);
            J += r.J * values.JxW(q);
            stretch += r.lambda3 * values.JxW(q);
            area += values.JxW(q);
          }
        sigma /= area;
        const unsigned c            = cell->active_cell_index();
        sxx[c]                      = sigma[0][0];
        syy[c]                      = sigma[1][1];
        sxy[c]                      = sigma[0][1];
        const Tensor<2, 3> deviator = sigma - trace(sigma) / 3 * unit_symmetric_tensor<3>();
        mises[c]                    = std::sqrt(1.5 * scalar_product(deviator, deviator));
        jac[c]                      = J / area;
        lambda3[c]                  = stretch / area;
        body[c]                     = cell->material_id();
        owner[c]                    = rank;
      }
    const MappingQEulerian<2, Vector<double>> deformed(o.degree, o.dof_handler, o.solution);
    DataOut<2>                                out;
    out.attach_dof_handler(o.dof_handler);
    out.add_data_vector(o.solution, std::vector<std::string>(2, "displacement_mm"),
                        DataOut<2>::type_dof_data,
                        std::vector<DataComponentInterpretation::DataComponentInterpretation>(
                            2, DataComponentInterpretation::component_is_part_of_vector));
    out.add_data_vector(sxx, "sigma_xx_MPa");
    out.add_data_vector(syy, "sigma_yy_MPa");
    out.add_data_vector(sxy, "sigma_xy_MPa");
    out.add_data_vector(mises, "von_mises_MPa");
    out.add_data_vector(jac, "J");
    out.add_data_vector(lambda3, "lambda3");
    out.add_data_vector(body, "body");
    out.add_data_vector(owner, "mpi_rank");
    out.build_patches(deformed, o.degree, DataOut<2>::curved_inner_cells);
    return out.write_vtu_with_pvtu_record(folder.string() + "/", name, index, comm, 3);
  }

  std::string write_rigid_disks_vtp(const std::vector<DrawnRigidDisk> &disks,
                                    const std::filesystem::path &folder, const std::string &name)
  {
    constexpr unsigned sides = 64; // of a disk's rim polygon
    std::ostringstream points, polygons, polygon_offsets, spokes, spoke_offsets, body, rotation;
    points << std::setprecision(10);
    unsigned n_points = 0;
    for (unsigned d = 0; d < disks.size(); ++d)
      {
        const DrawnRigidDisk &disk   = disks[d];
        const unsigned        centre = n_points++;
        points << disk.x << ' ' << disk.y << " 0\n";
        for (unsigned k = 0; k < sides; ++k)
          {
            const double angle = disk.rotation + 2 * M_PI * k / sides;
            points << disk.x + disk.radius * std::cos(angle) << ' '
                   << disk.y + disk.radius * std::sin(angle) << " 0\n";
            polygons << n_points++ << ' ';
          }
        polygon_offsets << (d + 1) * sides << ' ';
        spokes << centre << ' ' << centre + 1 << ' '; // to the rim point at the rotation
        spoke_offsets << 2 * (d + 1) << ' ';
        body << disk.body << ' ';
        rotation << disk.rotation << ' ';
      }
    const auto array = [](const std::string &type, const std::string &name,
                          const std::string &values) {
      return "        <DataArray type=\"" + type + "\" Name=\"" + name + "\" format=\"ascii\">" +
             values + "</DataArray>\n";
    };
    // VTK orders cell data lines first, then polygons: each disk twice.
    std::ostringstream vtp;
    vtp << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "  <PolyData>\n"
        << "    <Piece NumberOfPoints=\"" << n_points << "\" NumberOfVerts=\"0\" NumberOfLines=\""
        << disks.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << disks.size() << "\">\n"
        << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
           "format=\"ascii\">\n"
        << points.str() << "        </DataArray>\n      </Points>\n"
        << "      <CellData Scalars=\"body\">\n"
        << array("UInt32", "body", body.str() + body.str())
        << array("Float64", "rotation_rad", rotation.str() + rotation.str())
        << "      </CellData>\n"
        << "      <Lines>\n"
        << array("UInt32", "connectivity", spokes.str())
        << array("UInt32", "offsets", spoke_offsets.str()) << "      </Lines>\n"
        << "      <Polys>\n"
        << array("UInt32", "connectivity", polygons.str())
        << array("UInt32", "offsets", polygon_offsets.str()) << "      </Polys>\n"
        << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
    write_file_atomically(folder / (name + ".vtp"), vtp.str());
    return name + ".vtp";
  }

  void write_pvd(const std::filesystem::path &folder, const std::string &name,
                 const std::vector<std::pair<double, std::string>> &records)
  {
    if (folder.empty() || records.empty())
      return;
    std::ostringstream out;
    DataOutBase::write_pvd_record(out, records);
    write_file_atomically(folder / name, out.str());
  }
} // namespace softcrystal
