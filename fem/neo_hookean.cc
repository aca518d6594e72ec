// Compressible neo-Hookean stress and tangent (see neo_hookean.h).
#include "fem/neo_hookean.h"

#include <cmath>
#include <sstream>

namespace softcrystal
{
  NeoHookean::NeoHookean(const double c1, const double bulk_modulus, const Plane plane)
    : c1_(c1)
    , K_(bulk_modulus)
    , plane_(plane)
  {
    if (!(c1 > 0) || !(bulk_modulus > 0))
      throw InputError("neo-Hookean material",
                       "c1 = " + short_string(c1) + ", K = " + short_string(bulk_modulus),
                       "c1 > 0 and K > 0");
  }

  void NeoHookean::response_3d(const Tensor<2, 3> &F, Tensor<2, 3> &P, Tensor<4, 3> &A,
                               double &energy) const
  {
    const double J = dealii::determinant(F);
    if (!(J > 0))
      {
        std::ostringstream out;
        out << "inverted material point: det F = " << J << " (element turned inside out)";
        throw NumericalError(out.str());
      }
    const Tensor<2, 3> Finv_T = dealii::transpose(dealii::invert(F));
    const double       I1     = dealii::scalar_product(F, F);
    const double       a      = c1_ * std::pow(J, -2.0 / 3.0);
    energy                    = a * I1 - 3 * c1_ + 0.5 * K_ * (J - 1) * (J - 1);
    const double b            = K_ * (J - 1) * J; // pressure part: P = ... + b F^-T
    for (unsigned i = 0; i < 3; ++i)
      for (unsigned j = 0; j < 3; ++j)
        P[i][j] = a * (2 * F[i][j] - 2.0 / 3.0 * I1 * Finv_T[i][j]) + b * Finv_T[i][j];
    // dP_ij / dF_kl, from d(J^-2/3) = -2/3 J^-2/3 F^-T, dF^-T_ij = -F^-T_il F^-T_kj.
    const double db = K_ * (2 * J * J - J); // d(b)/dF_kl = db F^-T_kl
    for (unsigned i = 0; i < 3; ++i)
      for (unsigned j = 0; j < 3; ++j)
        for (unsigned k = 0; k < 3; ++k)
          for (unsigned l = 0; l < 3; ++l)
            {
              const double iso   = 2 * F[i][j] - 2.0 / 3.0 * I1 * Finv_T[i][j];
              double       value = -2.0 / 3.0 * a * Finv_T[k][l] * iso;
              value += a * (2 * (i == k && j == l) - 4.0 / 3.0 * F[k][l] * Finv_T[i][j] +
                            2.0 / 3.0 * I1 * Finv_T[i][l] * Finv_T[k][j]);
              value += db * Finv_T[k][l] * Finv_T[i][j] - b * Finv_T[i][l] * Finv_T[k][j];
              A[i][j][k][l] = value;
            }
  }

  MaterialResponse NeoHookean::response(const Tensor<2, 2> &F2, const double lambda3_guess) const
  {
    Tensor<2, 3> F;
    for (unsigned i = 0; i < 2; ++i)
      for (unsigned j = 0; j < 2; ++j)
        F[i][j] = F2[i][j];
    F[2][2] = plane_ == Plane::strain ? 1.0 : (lambda3_guess > 0 ? lambda3_guess : 1.0);
    Tensor<2, 3> P;
    Tensor<4, 3> A;
    double       energy = 0;
    response_3d(F, P, A, energy);
    if (plane_ == Plane::stress)
      {
        // Local Newton on P33(lambda3) = 0, halving steps that would make
        // lambda3 <= 0; P33 is monotone in lambda3 for this W.
        const double scale     = c1_ + K_;
        int          iteration = 0;
        while (std::abs(P[2][2]) > 1e-13 * scale)
          {
            if (++iteration > 50)
              throw NumericalError("plane-stress Newton for lambda3 did not converge (P33 = " +
                                   short_string(P[2][2]) + " MPa)");
            double step = -P[2][2] / A[2][2][2][2];
            while (F[2][2] + step <= 0)
              step *= 0.5;
            F[2][2] += step;
            response_3d(F, P, A, energy);
          }
      }
    MaterialResponse r;
    r.lambda3 = F[2][2];
    r.energy  = energy;
    r.J       = dealii::determinant(F);
    for (unsigned i = 0; i < 2; ++i)
      for (unsigned j = 0; j < 2; ++j)
        {
          r.piola[i][j] = P[i][j];
          for (unsigned k = 0; k < 2; ++k)
            for (unsigned l = 0; l < 2; ++l)
              r.tangent[i][j][k][l] =
                  A[i][j][k][l] -
                  (plane_ == Plane::stress ? A[i][j][2][2] * A[2][2][k][l] / A[2][2][2][2] : 0.0);
        }
    r.cauchy = P * dealii::transpose(F) / r.J;
    return r;
  }
} // namespace softcrystal
