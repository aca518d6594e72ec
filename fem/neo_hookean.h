// Compressible neo-Hookean material (Abaqus NEO_HOOKE form, physics brief 2):
//
//   W = c1 (Ibar1 - 3) + K/2 (J - 1)^2,  Ibar1 = J^(-2/3) tr(F^T F),  J = det F
//   P = dW/dF = c1 J^(-2/3) (2 F - 2/3 I1 F^-T) + K (J - 1) J F^-T
//   sigma = P F^T / J = (2 c1 / J) dev(Bbar) + K (J - 1) I
//
// 2D problems use 3D kinematics with F33 = lambda3: plane strain fixes
// lambda3 = 1; plane stress solves P33 = 0 at each quadrature point by a
// local Newton from the stored lambda3 (kept > 0), and the in-plane tangent
// is statically condensed: A_abcd - A_ab33 A_33cd / A_3333.
//
// A small value type as in step-44: in-plane F (2 x 2) in, first
// Piola-Kirchhoff stress and its tangent dP/dF out (MPa).  Nothing else.
#pragma once

#include "common/errors.h"
#include "common/plane.h"

#include <deal.II/base/tensor.h>

namespace softcrystal
{
  using dealii::Tensor;

  struct MaterialResponse
  {
    Tensor<2, 2> piola;       ///< P, in-plane components [MPa]
    Tensor<4, 2> tangent;     ///< dP/dF, condensed in plane stress [MPa]
    Tensor<2, 3> cauchy;      ///< sigma, all 3D components [MPa]
    double       lambda3 = 1; ///< out-of-plane stretch
    double       energy  = 0; ///< W [MPa = mJ/mm^3]
    double       J       = 1; ///< det of the 3D deformation gradient
  };

  class NeoHookean
  {
  public:
    NeoHookean(double c1, double bulk_modulus, Plane plane);

    double c1() const { return c1_; }
    double bulk_modulus() const { return K_; }
    Plane  plane() const { return plane_; }

    /// Response to the in-plane deformation gradient; lambda3_guess starts
    /// the plane-stress Newton (the stored value of the quadrature point).
    /// Throws NumericalError for J <= 0 (an inverted element) or a local
    /// Newton that does not converge.
    MaterialResponse response(const Tensor<2, 2> &F, double lambda3_guess = 1) const;

    /// The full 3D P and dP/dF for a 3D F (used by response and by tests).
    void response_3d(const Tensor<2, 3> &F, Tensor<2, 3> &P, Tensor<4, 3> &A, double &energy) const;

  private:
    double c1_, K_;
    Plane  plane_;
  };
} // namespace softcrystal
