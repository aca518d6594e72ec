// The multi-contact model (issue #21): in 2D a disk's contacts are not
// independent, because each load moves the whole rim (disk_compliance.h).
// With the pair law f_c of contact c (the FE contact cell: the disk pressed
// against an opposite support) its overlap is
//
//   delta_c = s_c + sum_j C_cj F_j,       F_c = f_c(s_c),  s_c >= 0 its pair overlap,
//   C_cj    = kappa sum_{p in c and j} g_p(theta_c^p - theta_j^p) / (E'_p t)   (j != c),
//   C_cc    = -kappa sum_{p in c} g_p(pi) / (E'_p t)   (the cell's own opposite load),
//
// p the deformable bodies (disks; walls are rigid), theta_c^p the angle of
// contact c's point seen from p's centre, kappa = 1 linear elasticity.
// Large overlaps: the FE multi-contact cell (fem/multi_contact_cell.h)
// shows the coupling weakening as the contacts widen (four rigid indenters
// on a rubber disk: the kappa that fits falls from 0.99 at 0.05 R to 0.92
// at 0.2 R, and kappa = 1 has no solution from 0.25 R), so each term is
// scaled by h_c^p h_j^p (h_c^p h_c^p on the diagonal), h = (1 + b
// (delta/R_p)^2)^(-1/2) of the contact's geometric overlap: a function of
// the configuration, so the energy below stays exact; its gradient gains
// dE/d delta_c = F_c [1 - (h_c'/h_c) (delta_c - s_c)] (envelope theorem).
// C is symmetric (g is even), so the forces are the maximiser of
//
//   E(delta) = max_{F >= 0} [ F.delta - sum_c Phi_c(F_c) - F.C.F / 2 ],  Phi_c' = f_c^-1,
//
// the Legendre transform of the complementary energy: E is the elastic
// energy, F_c = dE/d delta_c exactly at the solution (F = -dE/dx for the
// particles, the DEM conserves energy, the minimiser minimises E), and
// at the solution E = sum_c [ phi_c(s_c) + F_c (delta_c - s_c) / 2 ].
// Two opposite contacts of equal force give s = delta: the pair law.
//
// Solved per configuration by Gauss-Seidel sweeps over the contacts, each
// a scalar solve of s_c + C_cc f_c(s_c) = delta_c - sum_{j != c} C_cj F_j
// (s_c = 0 where the right side is <= 0: F >= 0), warm-started from the
// last configuration's forces, to a relative change of the forces below the
// tolerance.  Contacts with a gap up to `reach` take part: the others'
// loads can close them (a disk bulges at 90 degrees from its loads).
// Units: mm, N, MPa.
#pragma once

#include "dem/disk_compliance.h"
#include "fit/contact_law.h"

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace softcrystal
{
  /// The model's settings beyond the pair laws (scene `Contact/model`).
  struct MultiContactSettings
  {
    bool                          enabled = false;
    std::array<DiskCompliance, 2> disk;          ///< per species
    double                        thickness = 9; ///< t [mm]
    double                        kappa     = 1; ///< coupling scale (1: linear elasticity)
    /// Softening of the coupling as contacts widen: contact c's share of
    /// each coupling on body p is h = (1 + b (delta_c / R_p)^2)^(-1/2)
    /// (b = 0: linear elasticity at every load); R per species [mm].
    double                softening = 0;
    std::array<double, 2> radius{1, 1};
    double                reach      = 0;     ///< largest gap of a contact taking part [mm]
    double                tolerance  = 1e-13; ///< relative force change ending the sweeps
    unsigned              max_sweeps = 1000;
  };

  /// s >= 0 with s + self f(s) = rhs (self = C_cc <= 0), Newton from
  /// `guess`; NumericalError naming contact i-j (at geometric `overlap`)
  /// when there is none: the linear coupling does not hold at that load.
  double coupled_pair_overlap(const PowerLawContact &law, double self, double rhs, double guess,
                              int i, int j, double overlap);

  class MultiContactSolver
  {
  public:
    using Law = PowerLawContact;

    explicit MultiContactSolver(const MultiContactSettings &settings);

    const MultiContactSettings &settings() const { return settings_; }

    /// Starts a configuration.
    void begin();
    /// Candidate k (in call order): particle i against particle j (j >= 0)
    /// or wall w (j = -1 - w), geometric overlap [mm] (negative: a gap), the
    /// direction of the contact point seen from i's centre [rad]; `law` null
    /// or the gap beyond reach: it takes no part (force 0).
    void add(int i, int j, double overlap, double angle_i, const Law *law);
    /// The forces of all candidates; `species` per particle.  Throws
    /// NumericalError when the sweeps do not converge.
    void solve(const std::vector<int> &species);

    std::size_t size() const { return contacts_.size(); }
    /// Candidate k's share of the energy (phi(s) + F (delta - s) / 2), its
    /// force, and its tangent f'(s) / (1 + C_kk f'(s)) [N mm, N, N/mm].
    ContactResponse response(const std::size_t k) const { return contacts_[k].response; }
    /// dE/dtheta of candidate k [N mm]: its angle theta (the direction
    /// between the two centres) enters the couplings, so a pair feels the
    /// tangential forces -dE/dtheta grad(theta) on its two particles.
    double angular(const std::size_t k) const { return contacts_[k].angular; }
    /// Its pair overlap s [mm].
    double   pair_overlap(const std::size_t k) const { return contacts_[k].pair_overlap; }
    unsigned sweeps() const { return sweeps_; } ///< of the last solve

  private:
    struct Contact
    {
      int             i = 0, j = 0;
      double          overlap = 0, angle_i = 0;
      const Law      *law            = nullptr; ///< null: out of reach
      double          self           = 0;       ///< C_cc [mm/N]
      double          pair_overlap   = 0;       ///< s
      double          force          = 0;
      double          angular        = 0; ///< dE/dtheta [N mm]
      double          self_softening = 0; ///< sum_p (h'/h)_p C_cc^p [mm/N / mm]
      ContactResponse response;
    };
    struct Coupling
    {
      std::size_t other;
      double      compliance; ///< C_cj [mm/N]
      double      derivative; ///< dC_cj / dtheta_c [mm/N/rad]
      double      softening;  ///< h'/h of contact c on the body they share [1/mm]
    };

    static std::uint64_t key(const int i, const int j)
    {
      return (std::uint64_t(std::uint32_t(i)) << 32) | std::uint32_t(j);
    }
    /// s >= 0 with s + C_cc f(s) = rhs.
    double pair_overlap_for(const Contact &c, double rhs, double guess) const;

    MultiContactSettings     settings_;
    std::vector<Contact>     contacts_;
    std::vector<std::size_t> coupling_start_;
    std::vector<Coupling>    couplings_;
    /// Warm start: a contact's force and pair overlap in the configuration
    /// solved `generation` (only the last one's are used).  Entries are
    /// overwritten in place, not rebuilt each pass (the DEM's hot path).
    struct WarmStart
    {
      double   force = 0, pair_overlap = 0;
      unsigned generation = 0;
    };
    std::unordered_map<std::uint64_t, WarmStart> last_;
    unsigned                                     generation_ = 0; ///< of the last solve
    /// Per body its contacts and their angles; per contact its couplings
    /// (buffers kept between configurations).
    std::vector<std::vector<std::pair<std::size_t, double>>> on_body_;
    std::vector<std::vector<Coupling>>                       coupled_;
    std::vector<double> share_, growth_; ///< h and h'/h of one body's contacts
    unsigned            sweeps_ = 0;
  };
} // namespace softcrystal
