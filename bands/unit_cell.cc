// The contact search and the Bloch dynamical matrix of a periodic cell
// (equations in unit_cell.h).
#include "bands/unit_cell.h"

#include "common/errors.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

namespace softcrystal
{
  Eigen::Matrix2d UnitCell::reciprocal() const { return 2 * M_PI * lattice.inverse().transpose(); }

  namespace
  {
    const PowerLawContact &law_of(const UnitCell &cell, const LawSet &laws, const std::size_t c)
    {
      return laws.pair(cell.particles[cell.contacts[c].p].species,
                       cell.particles[cell.contacts[c].q].species);
    }

    /// The spring of a contact at `overlap`: the law's tangent, and at
    /// overlaps <= 0 (the undeformed crystal's contacts sit at zero) the
    /// onset stiffness, not the law's 0 outside.
    double spring_stiffness(const PowerLawContact &law, const double overlap)
    {
      return overlap > 0 ? law.stiffness(overlap) : law.onset_stiffness();
    }

    /// exp(i k.T shift): the Bloch phase of an image `shift` cells away.
    std::complex<double> bloch_phase(const UnitCell &cell, const Eigen::Vector2d &k,
                                     const Eigen::Vector2i &shift)
    {
      return std::exp(std::complex<double>(0, k.dot(cell.lattice * shift.cast<double>())));
    }

    /// Whether (p, q, shift) is the one of the pair's two descriptions
    /// (p, q, m) and (q, p, -m) that the cell keeps.
    bool counted_once(const int p, const int q, const Eigen::Vector2i &shift)
    {
      if (p != q)
        return p < q;
      return shift[0] > 0 || (shift[0] == 0 && shift[1] > 0);
    }

    /// The largest |m_i| for which an image can reach: the distance between
    /// the lines of cells along t_i is area / |t_other|.
    Eigen::Vector2i image_range(const UnitCell &cell, const double reach)
    {
      const double width   = cell.lattice.col(0).norm() + cell.lattice.col(1).norm();
      const double height0 = cell.area() / cell.lattice.col(1).norm();
      const double height1 = cell.area() / cell.lattice.col(0).norm();
      return {int(std::ceil((reach + width) / height0)), int(std::ceil((reach + width) / height1))};
    }
    /// The coupled compliance and the static forces of the multi-contact
    /// model (find_contacts, unit_cell.h).
    void couple_contacts(UnitCell &cell, const LawSet &laws, const SpringSettings &settings)
    {
      const MultiContactSettings &model = laws.multi_contact;
      if (!model.enabled)
        throw InputError("Bands/multi-contact", "= true with Contact/model = pair",
                         "Contact/model = multi-contact (the states and the Hessian of one model)");
      if (model.saturation != 0)
        throw InputError("Bands/multi-contact",
                         "= true with Contact/coupling saturation = " +
                             short_string(model.saturation),
                         "coupling saturation = 0 (the Hessian of the saturated coupling is not "
                         "built yet)");
      struct Touch
      {
        int             contact;
        Eigen::Vector2i cell; ///< the instance of the contact touching the disk at cell 0
        double          angle;
      };
      std::vector<std::vector<Touch>> touches(cell.particles.size());
      for (std::size_t c = 0; c < cell.contacts.size(); ++c)
        {
          const CellContact    &contact = cell.contacts[c];
          const Eigen::Vector2d n       = contact.normal;
          touches[contact.p].push_back({int(c), {0, 0}, std::atan2(n[1], n[0])});
          touches[contact.q].push_back({int(c), -contact.shift, std::atan2(-n[1], -n[0])});
        }
      const std::size_t n                 = cell.contacts.size();
      Eigen::MatrixXd   static_compliance = Eigen::MatrixXd::Zero(n, n);
      for (std::size_t b = 0; b < touches.size(); ++b)
        {
          const DiskCompliance &disk  = model.disk[cell.particles[b].species];
          const double          scale = model.kappa / (disk.modulus * model.thickness);
          for (std::size_t u = 0; u < touches[b].size(); ++u)
            for (std::size_t v = 0; v < touches[b].size(); ++v)
              {
                const Touch &first = touches[b][u], &second = touches[b][v];
                const double compliance =
                    u == v ? -scale * disk.opposite_share(model.frame)
                           : scale *
                                 disk.kernel_and_derivative(first.angle - second.angle, model.frame)
                                     .value;
                cell.couplings.push_back(
                    {first.contact, second.contact, second.cell - first.cell, compliance});
                static_compliance(first.contact, second.contact) += compliance;
              }
        }
      // The static forces: Gauss-Seidel over the contacts, as the DEM's solver.
      std::vector<double> pair(n, 0), force(n, 0);
      for (std::size_t c = 0; c < n; ++c)
        {
          pair[c]  = std::max(cell.contacts[c].overlap, 0.0);
          force[c] = law_of(cell, laws, c).force(pair[c]);
        }
      for (unsigned sweep = 0;; ++sweep)
        {
          double change = 0, largest = 0;
          for (std::size_t c = 0; c < n; ++c)
            {
              double rhs = cell.contacts[c].overlap;
              for (std::size_t j = 0; j < n; ++j)
                if (j != c)
                  rhs -= static_compliance(c, j) * force[j];
              const PowerLawContact &law = law_of(cell, laws, c);
              pair[c]        = coupled_pair_overlap(law, static_compliance(c, c), rhs, pair[c],
                                                    cell.contacts[c].p, cell.contacts[c].q,
                                                    cell.contacts[c].overlap);
              const double f = law.force(pair[c]);
              change         = std::max(change, std::abs(f - force[c]));
              largest        = std::max(largest, f);
              force[c]       = f;
            }
          if (change <= model.tolerance * largest)
            break;
          if (sweep == model.max_sweeps)
            throw NumericalError(
                "bands: the multi-contact forces of the cell did not converge in " +
                std::to_string(model.max_sweeps) + " sweeps");
        }
      for (std::size_t c = 0; c < n; ++c)
        {
          CellContact           &contact = cell.contacts[c];
          const PowerLawContact &law     = law_of(cell, laws, c);
          contact.force                  = force[c];
          contact.k_normal               = spring_stiffness(law, pair[c]);
          contact.k_tangent              = settings.tangential_ratio * contact.k_normal /
                              (1 + static_compliance(c, c) * contact.k_normal);
        }
    }
  } // namespace

  void find_contacts(UnitCell &cell, const LawSet &laws, const SpringSettings &settings)
  {
    require_setting(settings.tangential_ratio, "tangential ratio", settings.tangential_ratio >= 0,
                    ">= 0");
    require_setting(settings.contact_tolerance, "contact tolerance",
                    settings.contact_tolerance >= 0, ">= 0 mm");
    if (!(cell.area() > 0) || !std::isfinite(cell.area()))
      throw InputError("unit cell", "lattice vectors are parallel or not finite",
                       "two independent lattice vectors");
    cell.contacts.clear();
    double largest = 0;
    for (const CellParticle &particle : cell.particles)
      largest = std::max(largest, particle.radius);
    const Eigen::Vector2i range = image_range(cell, 2 * largest + settings.contact_tolerance);
    const int             n     = int(cell.particles.size());
    for (int p = 0; p < n; ++p)
      for (int q = p; q < n; ++q)
        for (int m0 = -range[0]; m0 <= range[0]; ++m0)
          for (int m1 = -range[1]; m1 <= range[1]; ++m1)
            {
              const Eigen::Vector2i shift(m0, m1);
              if (!counted_once(p, q, shift))
                continue;
              const Eigen::Vector2d branch   = cell.image(q, shift) - cell.particles[p].position;
              const double          distance = branch.norm();
              const double overlap = cell.particles[p].radius + cell.particles[q].radius - distance;
              if (overlap < -settings.contact_tolerance)
                continue;
              const LawSet::Law &law =
                  laws.pair(cell.particles[p].species, cell.particles[q].species);
              CellContact contact;
              contact.p         = p;
              contact.q         = q;
              contact.shift     = shift;
              contact.normal    = branch / distance;
              contact.distance  = distance;
              contact.overlap   = overlap;
              contact.force     = law.force(overlap);
              contact.k_normal  = spring_stiffness(law, overlap);
              contact.k_tangent = settings.tangential_ratio * contact.k_normal;
              cell.contacts.push_back(contact);
            }
    cell.couplings.clear();
    if (settings.multi_contact)
      couple_contacts(cell, laws, settings);
  }

  Eigen::MatrixXcd bloch_stiffness(const UnitCell &cell, const Eigen::Vector2d &k,
                                   const bool prestress)
  {
    using Complex            = std::complex<double>;
    Eigen::MatrixXcd K       = Eigen::MatrixXcd::Zero(cell.dofs(), cell.dofs());
    const bool       coupled = !cell.couplings.empty();
    if (coupled)
      {
        const std::size_t n = cell.contacts.size();
        Eigen::MatrixXcd  B = Eigen::MatrixXcd::Zero(n, cell.dofs());
        Eigen::MatrixXcd  A = Eigen::MatrixXcd::Zero(n, n);
        for (std::size_t i = 0; i < n; ++i)
          {
            const CellContact &c     = cell.contacts[i];
            const Complex      phase = bloch_phase(cell, k, c.shift);
            for (int d = 0; d < 2; ++d)
              {
                B(i, 3 * c.p + d) -= c.normal[d];
                B(i, 3 * c.q + d) += c.normal[d] * phase;
              }
            A(i, i) += 1 / c.k_normal;
          }
        for (const ContactCoupling &coupling : cell.couplings)
          A(coupling.c, coupling.j) += coupling.compliance * bloch_phase(cell, k, coupling.shift);
        const Eigen::LDLT<Eigen::MatrixXcd> solve(A);
        if (solve.info() != Eigen::Success || !(solve.vectorD().real().minCoeff() > 0))
          throw NumericalError("bands: the multi-contact compliance of the cell is not positive "
                               "definite at k = (" +
                               std::to_string(k[0]) + ", " + std::to_string(k[1]) +
                               ") 1/mm (the linear coupling does not hold at these loads)");
        K += B.adjoint() * solve.solve(B);
      }
    for (const CellContact &c : cell.contacts)
      {
        const Eigen::Vector2d       n = c.normal;
        const Eigen::Vector2d       s(-n[1], n[0]);
        const double                radius_p = cell.particles[c.p].radius;
        const double                radius_q = cell.particles[c.q].radius;
        Eigen::Matrix<double, 6, 1> b_n, b_t;
        b_n << -n[0], -n[1], 0, n[0], n[1], 0;
        b_t << -s[0], -s[1], -radius_p, s[0], s[1], -radius_q;
        Eigen::Matrix<double, 6, 6> element = c.k_tangent * b_t * b_t.transpose();
        if (!coupled)
          element += c.k_normal * b_n * b_n.transpose();
        if (prestress && c.force != 0)
          {
            const Eigen::Matrix2d transverse =
                -(c.force / c.distance) * (Eigen::Matrix2d::Identity() - n * n.transpose());
            element.block<2, 2>(0, 0) += transverse;
            element.block<2, 2>(3, 3) += transverse;
            element.block<2, 2>(0, 3) -= transverse;
            element.block<2, 2>(3, 0) -= transverse;
          }
        const Complex phase = bloch_phase(cell, k, c.shift);
        const int     p = 3 * c.p, q = 3 * c.q;
        K.block<3, 3>(p, p) += element.block<3, 3>(0, 0).cast<Complex>();
        K.block<3, 3>(q, q) += element.block<3, 3>(3, 3).cast<Complex>();
        K.block<3, 3>(p, q) += element.block<3, 3>(0, 3).cast<Complex>() * phase;
        K.block<3, 3>(q, p) += element.block<3, 3>(3, 0).cast<Complex>() * std::conj(phase);
      }
    return K;
  }

  Eigen::VectorXd angular_frequencies(const UnitCell &cell, const Eigen::Vector2d &k,
                                      const bool prestress)
  {
    Eigen::MatrixXcd D = bloch_stiffness(cell, k, prestress);
    Eigen::VectorXd  scale(cell.dofs());
    for (std::size_t i = 0; i < cell.particles.size(); ++i)
      {
        const CellParticle &particle = cell.particles[i];
        scale[3 * i]                 = 1 / std::sqrt(particle.mass);
        scale[3 * i + 1]             = 1 / std::sqrt(particle.mass);
        scale[3 * i + 2]             = 1 / std::sqrt(particle.inertia);
      }
    D = scale.asDiagonal() * D * scale.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> solver(D, Eigen::EigenvaluesOnly);
    if (solver.info() != Eigen::Success)
      throw NumericalError("bands: the eigensolver did not converge at k = (" +
                           std::to_string(k[0]) + ", " + std::to_string(k[1]) + ") 1/mm");
    const Eigen::VectorXd squared = solver.eigenvalues();
    const double          largest = std::max(std::abs(squared.maxCoeff()), 1e-300);
    Eigen::VectorXd       omega(squared.size());
    for (int i = 0; i < squared.size(); ++i)
      {
        if (!std::isfinite(squared[i]))
          throw NumericalError("bands: a non-finite eigenvalue at k = (" + std::to_string(k[0]) +
                               ", " + std::to_string(k[1]) + ") 1/mm");
        if (squared[i] < -1e-9 * largest)
          {
            std::ostringstream what;
            what << "bands: the cell is unstable at k = (" << k[0] << ", " << k[1]
                 << ") 1/mm: w^2 = " << squared[i]
                 << " 1/s^2 < 0 (the pre-stress stiffness makes a mode soft; try without it)";
            throw NumericalError(what.str());
          }
        omega[i] = std::sqrt(std::max(squared[i], 0.0));
      }
    return omega;
  }
} // namespace softcrystal
