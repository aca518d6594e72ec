// The discretisation every FE problem of the project stands on: deformable
// bodies on one shared triangulation (each rank holds the whole mesh and
// assembles the cells it owns), displacement Q(degree) with Gauss-Lobatto
// nodes and MappingQ(degree), the tangent K = d2 Pi / du2 (a PETSc matrix,
// factorised by MUMPS, direct_solver.h) and the residual -dPi/du, the
// plane-stress stretch lambda3 per quadrature point, the TimerOutput, and
// the deformed VTU/PVD output.
//
// The problems (contact_cell.cc, crystal_fe.cc) own the mesh, the
// constraints, the extra terms of their potential and what they measure;
// the elastic part of Pi, integral W(F) dA (elastic_cell.h), is assembled
// here once for both, with a per-cell hook for a problem's own cell terms.
// Units: mm, MPa; energies and forces per unit thickness.
#pragma once

#include "fem/body_boundary.h"
#include "fem/direct_solver.h"
#include "fem/neo_hookean.h"

#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/shared_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/vector.h>

#include <mpi.h>

#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace softcrystal
{
  /// What the cell loop found: the strain energy of this rank's cells, or
  /// the first inverted element.
  struct CellsAssembly
  {
    double      strain_energy = 0; ///< integral W dA of this rank's cells
    bool        valid         = true;
    std::string error;
  };

  class FeBodies
  {
  public:
    using Cell = dealii::DoFHandler<2>::active_cell_iterator;
    /// The material of a body (cell material id).
    using MaterialOf = std::function<const NeoHookean &(unsigned body)>;
    /// A problem's own terms of one cell, added to its local matrix and
    /// right-hand side before they are distributed.
    using CellTerm = std::function<void(const Cell &, const dealii::FEValues<2> &,
                                        const std::vector<dealii::types::global_dof_index> &,
                                        dealii::FullMatrix<double> &, dealii::Vector<double> &)>;

    FeBodies(MPI_Comm comm, unsigned degree);

    MPI_Comm comm() const { return comm_; }
    unsigned rank() const { return rank_; }
    unsigned degree() const { return degree_; }

    /// Where a problem writes a mesh it makes: `folder`, or the temporary
    /// folder under a name unique to this process (removed after reading).
    static std::filesystem::path mesh_file(const std::filesystem::path &folder,
                                           const std::string &prefix, const std::string &name);

    /// Creates a problem's output folder before it runs (none: nothing);
    /// InputError when it cannot be made.
    static void create_output_folder(const std::filesystem::path &folder);

    /// A degree of freedom outside the mesh (a rigid body's): its
    /// reference position, vector component and body.
    struct ExtraDof
    {
      dealii::Point<2> position;
      unsigned         component = 0, body = 0;
    };

    /// After the mesh is read: the dofs, their table (reference position,
    /// component, body), the vectors and the plane-stress stretches.  The
    /// `extra` dofs are numbered after the mesh's, owned by the last rank.
    void distribute_dofs(const std::vector<ExtraDof> &extra = {});

    /// All dofs: the mesh's, then the extra ones.
    unsigned n_dofs() const { return dofs.body.size(); }

    /// The matrix for a new pattern (rows this rank owns, columns from
    /// every rank); MUMPS redoes its analysis.
    void reinit_matrix(dealii::DynamicSparsityPattern &pattern, const dealii::IndexSet &relevant);

    /// Zeroes the system (the matrix only if asked) before an assembly.
    void begin_assembly(bool with_matrix);

    /// The elastic term of every owned cell, then `cell_term`, distributed.
    /// Stops at the first inverted element (`name_body`: its message names
    /// the disk).
    CellsAssembly assemble_cells(const dealii::Vector<double> &u, bool with_matrix,
                                 dealii::UpdateFlags flags, const MaterialOf &material_of,
                                 const CellTerm &cell_term, bool name_body);

    void distribute(const dealii::FullMatrix<double>                   &local_matrix,
                    const dealii::Vector<double>                       &local_rhs,
                    const std::vector<dealii::types::global_dof_index> &dofs, bool with_matrix);

    /// Compresses the system and makes every rank agree on `valid`; an
    /// invalid state gets the first rank's message.  Returns `valid`.
    bool finish_assembly(bool with_matrix, bool valid, std::string &error);

    /// The plain Newton step du = K^-1 r and the slope -(r . du).
    std::pair<dealii::Vector<double>, double> newton_step();

    /// The deformed state `u` as a VTU file named `name` (index `index`)
    /// in `folder`, recorded at `time` for the PVD.
    void write_vtu(const std::filesystem::path &folder, const std::string &name, unsigned index,
                   double time, const dealii::Vector<double> &u, const MaterialOf &material_of);
    /// The PVD `name` in `folder` of the VTU files written (rank 0,
    /// atomically); none (or no folder): no file.
    void write_pvd(const std::filesystem::path &folder, const std::string &name);

    /// The TimerOutput summary.
    std::string timing();

    dealii::parallel::shared::Triangulation<2> triangulation;
    const dealii::FESystem<2>                  fe;
    const dealii::MappingQ<2>                  mapping;
    dealii::DoFHandler<2>                      dof_handler;
    const dealii::QGauss<2>                    cell_quadrature;
    dealii::IndexSet                           owned;
    DofTable                                 dofs; ///< per dof: reference position, component, body
    dealii::AffineConstraints<double>        constraints;
    dealii::PETScWrappers::MPI::SparseMatrix matrix;
    dealii::PETScWrappers::MPI::Vector       rhs, update;
    DirectSolver                             linear_solver; ///< the tangent: a Hessian, symmetric
    std::vector<double> lambda3; ///< plane-stress guess per cell quadrature point

  private:
    const MPI_Comm                              comm_;
    const unsigned                              rank_;
    const unsigned                              degree_;
    std::vector<std::pair<double, std::string>> records_;
    std::ostringstream                          timer_stream_;

  public:
    dealii::TimerOutput timer;
  };
} // namespace softcrystal
