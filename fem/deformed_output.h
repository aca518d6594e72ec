// VTU output of a deformed FE body (contact cell, FE crystal): the mesh
// moved by the displacement (MappingQEulerian of the problem's degree), with
// displacement per node and, per cell, the area-averaged Cauchy stress
// (xx, yy, xy), von Mises stress, J, lambda3, the cell's body (material id)
// and the MPI rank that owns it.  One piece per rank plus a .pvtu record.
// Rigid disks (the FE crystal's, not meshed) go into a VTK PolyData file
// of their own: each a 64-gon at its current centre, with its body,
// rotation and a radial spoke that shows it.
// Units: mm, MPa.
#pragma once

#include "fem/neo_hookean.h"

#include <deal.II/base/quadrature.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/lac/vector.h>

#include <mpi.h>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace softcrystal
{
  struct DeformedOutput
  {
    const dealii::DoFHandler<2>  &dof_handler;
    unsigned                      degree;
    const dealii::Quadrature<2>  &quadrature;
    const dealii::Vector<double> &solution;
    /// The material of a cell (by material id).
    std::function<const NeoHookean &(unsigned material_id)> material;
    /// Stored lambda3 per (active cell index x quadrature size + q).
    const std::vector<double> &lambda3;
  };

  /// A rigid disk as drawn: current centre, radius, rotation [rad], body.
  struct DrawnRigidDisk
  {
    double   x = 0, y = 0, radius = 0, rotation = 0;
    unsigned body = 0;
  };

  /// Writes <folder>/<name>.vtp (atomically) and returns its name (for a
  /// .pvd record).
  std::string write_rigid_disks_vtp(const std::vector<DrawnRigidDisk> &disks,
                                    const std::filesystem::path &folder, const std::string &name);

  /// The PVD `name` in `folder` of the files written, by time (atomically;
  /// none, or no folder: no file).
  void write_pvd(const std::filesystem::path &folder, const std::string &name,
                 const std::vector<std::pair<double, std::string>> &records);

  /// Writes <folder>/<name>_<index>.*.vtu and .pvtu; returns the .pvtu name
  /// (for a .pvd record).  Collective.
  std::string write_deformed_vtu(const DeformedOutput &output, const std::filesystem::path &folder,
                                 const std::string &name, unsigned index, MPI_Comm comm);
} // namespace softcrystal
