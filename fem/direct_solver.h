// The sparse direct solve of a Newton step, K du = r, by MUMPS (through
// PETSc, distributed over the communicator).
//
// Why a type of its own: a MUMPS solve is analysis (ordering, symbolic
// factorisation: a function of the sparsity pattern only) + numeric
// factorisation + triangular solves.  Newton re-solves with the same
// pattern many times, so the PETSc solver object is kept between solves
// (PETSc then redoes only the numeric factorisation) and dropped when the
// caller rebuilds its matrix (a new pattern).  The FE problems' tangents
// are Hessians of one potential: symmetric, so LDL^T (about half of LU's
// work and memory); not definite past an instability, which LDL^T with
// MUMPS' pivoting allows.
#pragma once

#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/solver_control.h>

#include <memory>

namespace softcrystal
{
  class DirectSolver
  {
  public:
    DirectSolver(const MPI_Comm comm, const bool symmetric)
      : comm_(comm)
      , symmetric_(symmetric)
    {
    }

    /// The caller's matrix has a new sparsity pattern (or is a new object).
    void pattern_changed() { solver_.reset(); }

    /// du = K^-1 r.
    void solve(const dealii::PETScWrappers::MPI::SparseMatrix &matrix,
               dealii::PETScWrappers::MPI::Vector             &update,
               const dealii::PETScWrappers::MPI::Vector       &rhs)
    {
      if (!solver_)
        {
          solver_ = std::make_unique<dealii::PETScWrappers::SparseDirectMUMPS>(control_, comm_);
          solver_->set_symmetric_mode(symmetric_);
        }
      solver_->solve(matrix, update, rhs);
    }

  private:
    MPI_Comm                                                  comm_;
    bool                                                      symmetric_;
    dealii::SolverControl                                     control_{1, 0};
    std::unique_ptr<dealii::PETScWrappers::SparseDirectMUMPS> solver_;
  };
} // namespace softcrystal
