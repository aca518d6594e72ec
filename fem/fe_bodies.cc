// The shared discretisation of the FE problems (see fe_bodies.h).
#include "fem/fe_bodies.h"

#include "common/errors.h"
#include "common/files.h"
#include "fem/deformed_output.h"
#include "fem/elastic_cell.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/data_out.h>

#include <unistd.h>

namespace softcrystal
{
  using namespace dealii;

  FeBodies::FeBodies(const MPI_Comm comm, const unsigned degree)
    : triangulation(comm)
    , fe(FE_Q<2>(QGaussLobatto<1>(degree + 1)), 2)
    , mapping(degree)
    , dof_handler(triangulation)
    , cell_quadrature(degree + 1)
    , linear_solver(comm, true)
    , comm_(comm)
    , rank_(Utilities::MPI::this_mpi_process(comm))
    , degree_(degree)
    , timer(timer_stream_, TimerOutput::never, TimerOutput::wall_times)
  {
  }

  std::filesystem::path FeBodies::mesh_file(const std::filesystem::path &folder,
                                            const std::string &prefix, const std::string &name)
  {
    if (!folder.empty())
      return folder / name;
    return std::filesystem::temp_directory_path() /
           (prefix + "_" + std::to_string(::getpid()) + "_" + name);
  }

  void FeBodies::create_output_folder(const std::filesystem::path &folder)
  {
    if (folder.empty())
      return;
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error)
      throw InputError(folder.string(), "cannot create the output folder", "a writable path");
  }

  void FeBodies::distribute_dofs(const std::vector<ExtraDof> &extra)
  {
    dof_handler.distribute_dofs(fe);
    const unsigned n_mesh = dof_handler.n_dofs();
    owned                 = IndexSet(n_mesh + extra.size());
    owned.add_indices(dof_handler.locally_owned_dofs());
    if (rank_ + 1 == Utilities::MPI::n_mpi_processes(comm_))
      owned.add_range(n_mesh, n_mesh + extra.size());
    dofs = make_dof_table(dof_handler, mapping);
    for (const ExtraDof &dof : extra)
      {
        dofs.support_point.push_back(dof.position);
        dofs.component.push_back(dof.component);
        dofs.body.push_back(dof.body);
      }
    rhs.reinit(owned, comm_);
    update.reinit(owned, comm_);
    lambda3.assign(triangulation.n_active_cells() * cell_quadrature.size(), 1.0);
  }

  void FeBodies::reinit_matrix(DynamicSparsityPattern &pattern, const IndexSet &relevant)
  {
    SparsityTools::distribute_sparsity_pattern(pattern, owned, comm_, relevant);
    matrix.reinit(owned, owned, pattern, comm_);
    linear_solver.pattern_changed();
  }

  void FeBodies::begin_assembly(const bool with_matrix)
  {
    if (with_matrix)
      matrix = 0;
    rhs = 0;
  }

  CellsAssembly FeBodies::assemble_cells(const Vector<double> &u, const bool with_matrix,
                                         const UpdateFlags flags, const MaterialOf &material_of,
                                         const CellTerm &cell_term, const bool name_body)
  {
    CellsAssembly                        result;
    FEValues<2>                          values(mapping, fe, cell_quadrature, flags);
    const unsigned                       n_dofs = fe.n_dofs_per_cell();
    const unsigned                       n_q    = cell_quadrature.size();
    FullMatrix<double>                   cell_matrix(n_dofs, n_dofs);
    Vector<double>                       cell_rhs(n_dofs);
    std::vector<types::global_dof_index> cell_dofs(n_dofs);
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned() || !result.valid)
          continue;
        values.reinit(cell);
        cell->get_dof_indices(cell_dofs);
        cell_matrix = 0;
        cell_rhs    = 0;
        try
          {
            result.strain_energy += assemble_elastic_cell(
                values, material_of(cell->material_id()), u,
                &lambda3[cell->active_cell_index() * n_q], with_matrix, cell_matrix, cell_rhs);
          }
        catch (const NumericalError &error)
          {
            result.valid = false;
            result.error = error.what();
            if (name_body)
              result.error += " (disk " + std::to_string(cell->material_id()) + ")";
            continue;
          }
        if (cell_term)
          cell_term(cell, values, cell_dofs, cell_matrix, cell_rhs);
        distribute(cell_matrix, cell_rhs, cell_dofs, with_matrix);
      }
    return result;
  }

  void FeBodies::distribute(const FullMatrix<double> &local_matrix, const Vector<double> &local_rhs,
                            const std::vector<types::global_dof_index> &local_dofs,
                            const bool                                  with_matrix)
  {
    if (with_matrix)
      constraints.distribute_local_to_global(local_matrix, local_rhs, local_dofs, matrix, rhs);
    else
      constraints.distribute_local_to_global(local_rhs, local_dofs, rhs);
  }

  bool FeBodies::finish_assembly(const bool with_matrix, const bool valid, std::string &error)
  {
    if (with_matrix)
      matrix.compress(VectorOperation::add);
    rhs.compress(VectorOperation::add);
    if (Utilities::MPI::min(valid ? 1 : 0, comm_) == 1)
      return true;
    const auto all = Utilities::MPI::all_gather(comm_, error);
    error          = "invalid state";
    for (const auto &message : all)
      if (!message.empty())
        {
          error = message;
          break;
        }
    return false;
  }

  std::pair<Vector<double>, double> FeBodies::newton_step()
  {
    const TimerOutput::Scope scope(timer, "linear solve (MUMPS)");
    linear_solver.solve(matrix, update, rhs);
    return std::make_pair(Vector<double>(update), -(rhs * update));
  }

  void FeBodies::write_vtu(const std::filesystem::path &folder, const std::string &name,
                           const unsigned index, const double time, const Vector<double> &u,
                           const MaterialOf &material_of)
  {
    const TimerOutput::Scope scope(timer, "output");
    Vector<double>           mesh_part(dof_handler.n_dofs()); // without the extra dofs
    std::copy_n(u.begin(), mesh_part.size(), mesh_part.begin());
    const DeformedOutput output{dof_handler, degree_,     cell_quadrature,
                                mesh_part,   material_of, lambda3};
    records_.emplace_back(time, write_deformed_vtu(output, folder, name, index, comm_));
  }

  void FeBodies::write_pvd(const std::filesystem::path &folder, const std::string &name)
  {
    const TimerOutput::Scope scope(timer, "output");
    if (rank_ == 0)
      softcrystal::write_pvd(folder, name, records_);
  }

  std::string FeBodies::timing()
  {
    timer.print_summary();
    return timer_stream_.str();
  }
} // namespace softcrystal
