// Lattice dynamics of the contact network (thesis ch. 6, physics brief 9):
// a periodic cell of disks and contacts, and its Bloch dynamical matrix.
//
// Degrees of freedom per particle: u_x, u_y, theta.  A contact between p and
// the image of q at x_q + T m (T = [t1 t2], m integer) is one element with
//   normal       dn = (u_q - u_p).n                          n: p -> q, unit
//   tangential   dt = (u_q - u_p).s - R_p theta_p - R_q theta_q,  s = (-n_y, n_x)
//   energy       k_n dn^2 / 2 + k_t dt^2 / 2
// (a rotation theta_p moves p's contact point R_p n by R_p theta_p s, q's
// contact point -R_q n by -R_q theta_q s), so with b_n = (-n, 0, n, 0) and
// b_t = (-s, -R_p, s, -R_q) over (u_p, theta_p, u_q, theta_q)
//   K_e = k_n b_n b_n^T + k_t b_t b_t^T  [- (f / d) P^T (I - n n^T) P]
// where the bracket is the optional pre-stress (geometric) stiffness of a
// central force f at centre distance d (P: the relative translation).
// Bloch: u(particle, cell m) = u(particle, 0) exp(i k.T m), so q's block
// carries the phase exp(i k.T m) and
//   K(k) = sum_e L_e^H K_e L_e   (Hermitian by construction),
//   M = diag(m, m, J),  det(K(k) - w^2 M) = 0,
// solved as the standard Hermitian problem M^-1/2 K M^-1/2.
// Units: mm, N, t (so N/mm / t = 1/s^2, w in rad/s); k in 1/mm.
#pragma once

#include "common/errors.h"
#include "dem/contact_laws.h"

#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

namespace softcrystal
{
  /// InputError "<name> = <value> (allowed: <allowed>)" unless `ok`.
  inline void require_setting(const double value, const std::string &name, const bool ok,
                              const std::string &allowed)
  {
    if (!ok || !std::isfinite(value))
      throw InputError(name, "= " + short_string(value), allowed);
  }

  struct CellParticle
  {
    Eigen::Vector2d position{0, 0}; ///< mm
    double          radius  = 0;    ///< mm
    double          mass    = 0;    ///< t
    double          inertia = 0;    ///< t mm^2
    int             species = 0;    ///< 0 large, 1 small
  };

  struct CellContact
  {
    int             p = 0, q = 0;
    Eigen::Vector2i shift{0, 0};   ///< q's image is x_q + T shift
    Eigen::Vector2d normal{1, 0};  ///< unit, from p to q's image
    double          distance  = 0; ///< centre distance [mm]
    double          overlap   = 0; ///< R_p + R_q - distance [mm]
    double          force     = 0; ///< static normal force f(overlap) [N]
    double          k_normal  = 0; ///< df/d delta at the static overlap [N/mm]
    double          k_tangent = 0; ///< ratio * k_normal [N/mm]
  };

  /// One term of the multi-contact compliance between contacts c and j of
  /// the cell: C(k)_cj += compliance exp(i k.T shift) (multi_contact.h).
  struct ContactCoupling
  {
    int             c = 0, j = 0;
    Eigen::Vector2i shift{0, 0};    ///< j's instance touching the shared disk, from c's
    double          compliance = 0; ///< mm/N
  };

  struct UnitCell
  {
    Eigen::Matrix2d           lattice = Eigen::Matrix2d::Identity(); ///< columns t1, t2 [mm]
    std::vector<CellParticle> particles;
    std::vector<CellContact>  contacts;
    /// The multi-contact model's couplings (empty: independent springs).
    std::vector<ContactCoupling> couplings;

    double area() const { return std::abs(lattice.determinant()); }
    /// Columns b1, b2 with b_i . t_j = 2 pi delta_ij [1/mm].
    Eigen::Matrix2d reciprocal() const;
    Eigen::Vector2d image(int q, const Eigen::Vector2i &shift) const
    {
      return particles[q].position + lattice * shift.cast<double>();
    }
    /// (|t1| + |t2|) / 2, the length of the nondimensional frequency [mm].
    double mean_lattice_length() const
    {
      return 0.5 * (lattice.col(0).norm() + lattice.col(1).norm());
    }
    /// Number of degrees of freedom (3 per particle).
    int dofs() const { return 3 * int(particles.size()); }
  };

  struct SpringSettings
  {
    double tangential_ratio  = 0.1481; ///< k_t / k_n
    double contact_tolerance = 0;      ///< a pair with overlap >= -tolerance is a contact [mm]
    bool   prestress         = false;  ///< add the geometric stiffness of the static forces
    /// The Hessian of the multi-contact model (the laws' multi_contact
    /// settings): contacts on one disk coupled through its rim compliance.
    bool multi_contact = false;
  };

  /// Fills cell.contacts with every pair (p, image of q), each counted once
  /// (p < q, or p == q with the shift's first nonzero component positive),
  /// whose overlap is at least -tolerance, with k_n = f'(overlap) of the
  /// pair's law (its onset stiffness k1 at overlaps <= 0) and k_t = ratio k_n.
  /// Images are searched far enough out for cells smaller than a contact.
  ///
  /// With multi_contact, the cell's contacts are coupled as in the DEM's
  /// model (dem/multi_contact.h): C_cj = kappa g_b(theta_c - theta_j) / (E'_b t)
  /// for every disk b two contact instances share (with the Bloch shift
  /// between them), C_cc = -kappa g_b(pi) / (E'_b t); the static forces solve
  /// delta = s + C(0) F, F = f(s) on the infinite lattice; k_n = f'(s) and
  /// k_t = ratio f'(s) / (1 + C_cc f'(s)) (the DEM's tangent).  The normal
  /// stiffness is then
  ///   K_n(k) = B(k)^H (diag(1 / k_n) + C(k))^-1 B(k),
  /// B(k) the contacts' normal displacements (phases on the images): the
  /// second derivative of the model's energy at fixed contact angles (the
  /// angles' own terms, like the pre-stress ones, are left out).
  void find_contacts(UnitCell &cell, const LawSet &laws, const SpringSettings &settings);

  /// K(k), 3N x 3N (particle-major: u_x, u_y, theta) [N/mm; N; N mm].
  Eigen::MatrixXcd bloch_stiffness(const UnitCell &cell, const Eigen::Vector2d &k, bool prestress);

  /// The angular frequencies at k, ascending [rad/s].  Round-off negatives
  /// of w^2 (above -1e-9 of the largest) are zero; below that (a pre-stressed
  /// cell that is unstable at k) a NumericalError naming k and w^2.
  Eigen::VectorXd angular_frequencies(const UnitCell &cell, const Eigen::Vector2d &k,
                                      bool prestress);
} // namespace softcrystal
