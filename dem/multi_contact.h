// The multi-contact model (issue #21): in 2D a disk's contacts are not
// independent, because each load moves the whole rim (disk_compliance.h).
// With the pair law f_c of contact c (the FE contact cell: the disk pressed
// against an opposite support) its overlap is
//
//   delta_c = s_c + sum_j C_cj F_j,       F_c = f_c(s_c),  s_c >= 0 its pair overlap,
//   C_cj    = kappa sum_{p in c and j} g_o,p(theta_c^p - theta_j^p) / (E'_p t)   (j != c),
//   C_cc    = 0,
//
// p the deformable bodies (disks; walls are rigid, and so is a species the
// table's rule takes rigid against the other, 3 E_soft / E_hard below FE
// contact/rigid counter-body limit: PTFE against rubber, as in the FE
// crystal and the calibration cells), theta_c^p the angle of
// contact c's point seen from p's centre, kappa = 1 linear elasticity, and
// g_o = g + g(pi) cos the kernel in the frame of the pair cell, which holds
// the point opposite its load (disk_compliance.h): the pair law holds all
// of a contact's response to its own load there.  Michell's kernel fixes
// the disk's rigid motion only up to such a translation, which cancels for
// loads in equilibrium; seen from the centre instead (Contact/kernel frame
// = centre), C_cj uses g and C_cc = -kappa sum_p g_p(pi) / (E'_p t) takes
// off the pair cell's opposite load.  The two agree on every disk whose
// loads balance, so a static crystal has the same equilibria with both;
// they differ for loads that do not balance, and there the centre's frame
// is not the pair cell's: on a straight chain of disks its coupling of
// opposite contacts, 2 g(pi) / (E' t) per disk against each contact's
// alternation, outgrows the FE pair laws' compliance as they stiffen (on
// fe-small at 17 % strain, chi053 at 17 %), and the model loses convexity
// along that mode of the chain; in the pair cell's frame opposite contacts
// do not couple (g_o(pi) = 0) and the chains carry their pair laws.
// Large loads: the FE multi-contact cell (fem/multi_contact_cell.h) shows
// the coupling weakening as the contacts widen (four rigid indenters on a
// rubber disk: the linear coupling overshoots by 6 % at 0.2 R and has no
// solution from 0.25 R), and in a crystal the linear coupling of a disk's
// heavily loaded contacts loses its solution altogether (a contact pushed
// beyond its pair law's range by its neighbours' bulge).  So each contact
// enters body p's couplings with a saturated load u_p(F) = F (1 + (F /
// F0_p)^2)^(-1/2) in place of F: the complementary energy below becomes
// sum_c Phi_c(F_c) + sum_p u^p.G^p.u^p / 2 (G^p = the kernel terms of
// body p), the overlap delta_c = s_c + sum_p u_p'(F_c) (G^p u^p)_c, and
// since u_p' -> 0 a solution exists at every load.  F0 = infinity is the
// linear model above.
// C is symmetric (g is even), so the forces are the maximiser of
//
//   E(delta) = max_{F >= 0} [ F.delta - sum_c Phi_c(F_c) - sum_p u^p.G^p.u^p / 2 ],  Phi_c' = f_c^-1,
//
// the Legendre transform of the complementary energy: E is the elastic
// energy, F_c = dE/d delta_c exactly at the solution (F = -dE/dx for the
// particles, the DEM conserves energy, the minimiser minimises E), and
// at the solution E = sum_c [ phi_c(s_c) + F_c (delta_c - s_c) - sum_p u_p (G^p u^p)_c / 2 ]
// (linear: phi_c(s_c) + F_c (delta_c - s_c) / 2).
// Two opposite contacts of equal force give s = delta: the pair law.
//
// Solved per configuration by Gauss-Seidel sweeps over the contacts, each
// a scalar solve of s_c + sum_p u_p'(F) (A_p + G^p_cc u_p(F)) = delta_c, F =
// f_c(s_c), A_p = sum_{j != c} G^p_cj u_p(F_j) (s_c = 0 where A - delta_c
// >= 0: F >= 0; linear: s_c + C_cc f_c(s_c) = delta_c - sum C_cj F_j), warm-started from the
// last configuration's forces (the DEM: extrapolated from the last two),
// to a relative change of the forces below the tolerance.  The sweeps are
// exact coordinate descent on the complementary energy Psi(F) = sum_c
// [Phi_c(F_c) - F_c delta_c] + sum_p u^p.G^p.u^p / 2, and slow where its
// Hessian H is ill-conditioned; after each sweep that does not converge, a
// Newton step on the loaded contacts (H dF = -dPsi/dF, sparse Cholesky
// kept over a few configurations while the same contacts are loaded,
// damped until Psi falls) makes the convergence (nearly) quadratic, and where H is
// not positive definite (the model has lost convexity: no unique solution)
// the error says so with its eigenvalues.  The DEM's time step resolves
// the coupled stiffness dF/d delta = H^-1 contact by contact: H >=
// diag(H_cc - sum_j |H_cj|) bounds it by 1 / (H_cc - sum_j |H_cj|) where a
// row is diagonally dominant, and the stiffest coupled mode, 1 /
// lambda_min(H) followed by inverse iteration, caps that and serves where
// a row is not (a stiff uncoupled contact, two PTFE disks, sets only its
// own disks' step, not every contact's).  Contacts with a gap up to `reach` take part: the others'
// loads can close them (a disk bulges at 90 degrees from its loads).
// Farther candidates, within sight (twice the reach: the neighbour list's
// range, and the walls'), are watched: after the solve, one that its disks' loads
// close (A_0 + A_1 < delta, its bulge at its point; checked exactly only
// where the bound -min(g) sum_j u_j / (E' t) of each rim's bulge could
// reach across its gap) takes part and the configuration is solved again,
// and it keeps taking part while it stays closed.  Without that the energy
// jumps where such a contact crosses `reach` (its force springs from 0 to
// what the bulge gives), and the minimiser stalls at that cliff (chi053 at
// 23.4 %: two rubber disks at a gap of 0.675 mm that their bulge closes by
// 0.22 mm).  A watched candidate that comes into sight already closed (a
// neighbour-list rebuild adds it), or one that leaves it still closed (a
// rebuild drops it; a wall's stays in sight while closed), would make that
// jump: at a DEM step the solve says so (the minimiser's configurations
// jump, and its last one is no neighbour of this).
// The DEM's hot path skips the sweeps: from the warm start (extrapolated
// quadratically from the last three steps) Newton steps with the kept
// factorisation alone converge, linearly by |1 - H_old^-1 H| (some 1e-3
// per step), in one to four steps (at a DEM step the first may end the
// solve, judged by the rate a last solve measured), while no contact opens
// or closes; the sweeps take over where they do not (1.8x the speed of
// sweeps and Newton steps in every configuration on the LAMMPS peer's
// crystal).
// Units: mm, N, MPa.
#pragma once

#include "dem/disk_compliance.h"
#include "fit/contact_law.h"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <array>
#include <cmath>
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
    std::array<DiskCompliance, 2> disk; ///< per species
    /// Per species: taken rigid (the table's rule, as in the FE crystal
    /// and the calibration cells: PTFE against rubber, whose kernel terms
    /// are 1/2800 of the rubber's): no rim compliance, no couplings.
    std::array<bool, 2>        rigid{false, false};
    std::array<std::string, 2> species_name;  ///< for the model's description
    double                     thickness = 9; ///< t [mm]
    double                     kappa     = 1; ///< coupling scale (1: linear elasticity)
    /// Where the kernel is seen from: the pair cell's opposite support, or
    /// the centre (the first model; the same for loads in equilibrium).
    KernelFrame frame = KernelFrame::opposite_support;
    /// Saturation of the coupling at large loads: contact c enters body
    /// p's terms with its load u = F (1 + (F / F0_p)^2)^(-1/2), F0_p = this x
    /// E'_p t R_p (0: u = F, linear elasticity at every load); R per species.
    double      saturation = 0;
    std::string saturation_source;      ///< where beta came from (provenance), if not the scene
    std::array<double, 2> radius{1, 1}; ///< R per species [mm]
    double                reach = 0; ///< largest gap of a contact taking part from the start [mm]
    /// How far the neighbour list (and the walls' watch) sees: candidates
    /// beyond reach and within sight are watched [mm].
    double   sight() const { return 2 * reach; }
    double   tolerance  = 1e-12; ///< relative force change ending the sweeps
    unsigned max_sweeps = 1000;
    /// A Newton step on the whole coupled system after each sweep that does
    /// not converge (false: sweeps alone, the reference the tests compare).
    bool newton = true;
    /// The Newton step's factorisation of H is kept for the same loaded
    /// contacts over this many later configurations (0: afresh for each;
    /// a kept one that gives no descent is refreshed at once).
    unsigned factor_reuse = 8;
    /// Warm start extrapolated from the last three configurations (a time
    /// series).  Every DemSystem sets it, the minimiser's too: FIRE's
    /// steps are a trajectory as well, and where a rejected step or L-BFGS's
    /// line search jumps, the solve corrects a poor start like any other.
    /// Where the coupling has several solutions the start picks one.
    bool extrapolate = false;
  };

  /// A contact's part in one body's couplings.
  struct CouplingSide
  {
    double self           = 0;        ///< G^p_cc [mm/N]
    double saturation     = INFINITY; ///< F0_p [N]
    double load           = 0;        ///< u_p(F) [N]
    double load_slope     = 1;        ///< u_p'(F)
    double load_curvature = 0;        ///< u_p''(F) [1/N]
    double coupled        = 0;        ///< A_p = sum_{j != c} G^p_cj u_p(F_j) [mm]
  };

  /// s >= 0 with s + sum_p u_p'(f(s)) (A_p + G^p_cc u_p(f(s))) = delta (a
  /// bracketed Newton from `guess`); where the linear coupling (no
  /// saturation) has none, the top of the left side, `beyond` set.
  /// `slope` is the left side's derivative in s there.
  double coupled_pair_overlap_of(const PowerLawContact             &law,
                                 const std::array<CouplingSide, 2> &sides, double delta,
                                 double guess, bool &beyond, double &slope);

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
    /// or the overlap not finite: it takes no part (force 0); the gap
    /// beyond reach: watched, taking part only where its disks' other loads
    /// close it.
    void add(int i, int j, double overlap, double angle_i, const Law *law);
    /// The forces of all candidates; `species` per particle; `time_step`:
    /// the configuration is a DEM step on from the last one.  Throws
    /// NumericalError when the sweeps do not converge.
    void solve(const std::vector<int> &species, bool time_step = false);

    std::size_t size() const { return slot_.size(); } ///< candidates
    /// Candidate k's share of the energy (phi(s) + F (delta - s) - sum_p
    /// u_p (G^p u^p)_k / 2; linear: phi(s) + F (delta - s) / 2), its
    /// force, and its tangent dF/d delta at the others' loads [N mm, N, N/mm].
    ContactResponse response(const std::size_t k) const
    {
      const Contact *c = taking_part(k);
      return c ? c->response : ContactResponse{};
    }
    /// dE/dtheta of candidate k [N mm]: its angle theta (the direction
    /// between the two centres) enters the couplings, so a pair feels the
    /// tangential forces -dE/dtheta grad(theta) on its two particles.
    double angular(const std::size_t k) const
    {
      const Contact *c = taking_part(k);
      return c ? c->angular : 0.0;
    }
    /// Whether particle i against j (j = -1 - w: wall w) was closed beyond
    /// reach in the last configuration: it stays a candidate however far
    /// it moves (a wall beyond sight too) while it stays closed.
    bool closed_beyond_reach(const int i, const int j) const
    {
      return !closed_beyond_reach_.empty() &&
             std::binary_search(closed_beyond_reach_.begin(), closed_beyond_reach_.end(),
                                key(i, j));
    }
    /// Its pair overlap s [mm].
    double pair_overlap(const std::size_t k) const
    {
      const Contact *c = taking_part(k);
      return c ? c->pair_overlap : 0.0;
    }
    /// Of the last solve; 0 where Newton steps with the kept
    /// factorisation alone converged from the warm start.
    unsigned sweeps() const { return sweeps_; }
    /// Of the last solve: the Newton steps with the kept factorisation
    /// alone that converged it (0: the sweeps did).
    unsigned track_steps() const { return track_steps_; }
    /// The stiffest coupled mode of the loaded contacts [N/mm] (1 / the
    /// lowest eigenvalue of the complementary energy's Hessian, followed by
    /// inverse iteration; 0 before the first Newton step).
    double stiffest_mode() const { return stiffest_mode_; }
    /// The stiffness candidate k sets the DEM's time step with [N/mm], a
    /// bound of its coupled stiffness dF/d delta so that the pair law's
    /// per-particle (Gershgorin) bound of the critical step serves the
    /// coupled system: the complementary energy's Hessian H >= diag(H_kk -
    /// sum_{j != k} |H_kj|) gives 1 / (H_kk - sum |H_kj|) where that is
    /// positive, capped by the stiffest mode, which serves elsewhere; local,
    /// so a stiff uncoupled contact (two PTFE disks) sets only its own
    /// disks' step.
    double time_step_stiffness(const std::size_t k) const
    {
      const Contact *c = taking_part(k);
      return c ? c->time_step_stiffness : 0.0;
    }

  private:
    struct Contact
    {
      int                         i = 0, j = 0;
      double                      overlap = 0, angle_i = 0;
      const Law                  *law = nullptr;
      std::array<CouplingSide, 2> side;             ///< body i, body j
      double                      pair_overlap = 0; ///< s
      ContactResponse             pair;             ///< the pair law at s
      double                      force   = 0;
      double                      angular = 0; ///< dE/dtheta [N mm]
      /// The others' loads its last scalar solve saw (A of each side; NaN:
      /// none yet): unchanged, the solve would return the same s.
      std::array<double, 2> solved_for{NAN, NAN};
      bool                  beyond = false; ///< past the top of its coupled law at its last solve
      ContactResponse       response;
      double                time_step_stiffness = 0; ///< N/mm
    };
    struct Coupling
    {
      std::size_t other;
      double      compliance;       ///< G^p_cj [mm/N]
      double      derivative;       ///< dG^p_cj / dtheta_c [mm/N/rad]
      unsigned    side, other_side; ///< the shared body p as side of c and of j
    };

    /// Candidate k among the contacts taking part; null where it takes none.
    const Contact *taking_part(const std::size_t k) const
    {
      return slot_[k] < 0 ? nullptr : &contacts_[std::size_t(slot_[k])];
    }

    static std::uint64_t key(const int i, const int j)
    {
      return (std::uint64_t(std::uint32_t(i)) << 32) | std::uint32_t(j);
    }
    /// The other contacts on contact k's disks, for an error message.
    std::string neighbourhood(std::size_t k) const;
    /// The smallest and largest eigenvalue of the complementary energy's
    /// Hessian and its lowest mode, for an error message.
    std::string definiteness();

    static void set_force(Contact &c, double force);
    /// s, the pair law's response there and the force f(s) (one power term).
    static void set_pair_overlap(Contact &c, double pair_overlap);
    /// Contact k's A_p = sum_{j != c} G^p_cj u_p(F_j) from the others' loads.
    void gather(std::size_t k);
    /// Psi(F) = sum_c [Phi_c(F_c) - F_c delta_c] + sum_p u^p.G^p.u^p / 2 [N mm].
    double complementary_energy();
    /// The loaded contacts in order (and each one's place among them).
    std::vector<std::size_t> loaded_contacts();
    /// dPsi/dF and (`matrix` not null) d2Psi/dF2 over `free`, the loaded
    /// contacts of the last loaded_contacts().
    void hessian(const std::vector<std::size_t> &free, Eigen::SparseMatrix<double> *matrix,
                 Eigen::VectorXd &gradient);
    /// Factorises H, `matrix` over the loaded contacts `free`; false where
    /// it is not positive definite.
    bool factorise(const Eigen::SparseMatrix<double> &matrix, const std::vector<std::size_t> &free);
    /// One step of inverse iteration with the kept factorisation.
    void follow_lowest_mode();
    /// The step -H^-1 dPsi/dF from the kept factorisation, damped until
    /// Psi falls; false (nothing changed) where it does not.
    bool descend(const std::vector<std::size_t> &free, const Eigen::VectorXd &gradient);
    /// A damped Newton step on the loaded contacts; false where none is
    /// taken (not convex there, or Psi does not fall).
    bool newton_step();
    /// Whether the kept factorisation is of these loaded contacts and
    /// young enough to serve.
    bool factorisation_serves(const std::vector<std::size_t> &free) const;
    /// Newton steps alone with the kept factorisation from the warm start,
    /// while no contact opens or closes; false (the warm start put back)
    /// where they do not converge so.
    bool track();
    /// Sweeps, each followed by a Newton step, to the tolerance.
    void sweep_to_convergence();
    /// The warm starts of the last configuration's candidates, put in the
    /// order of this one's (found by key where the candidates changed).
    void carry_warm_starts();
    /// A candidate as add() had it (index: its place in call order).
    struct Candidate
    {
      std::size_t index;
      int         i, j;
      double      overlap, angle_i;
      const Law  *law;
    };
    /// The candidate joins the contacts taking part.
    void take_part(const Candidate &candidate);
    /// kappa / (E' t) of a disk species: a unit kernel's compliance [mm/N].
    double compliance_scale(int kind) const;
    /// Each body's contacts and couplings, the contacts' sides, and the
    /// warm start: what a solve of the contacts taking part starts from.
    void set_up(const std::vector<int> &species);
    /// The watched candidates that the solved loads close join the
    /// contacts taking part; whether any did.  NumericalError where one
    /// was not a candidate in the last configuration, a time step ago (its
    /// force would jump).
    bool take_in_closed_candidates(const std::vector<int> &species);
    /// d2Psi/dF_c dF_j = sum_p u_p'(F_c) G^p_cj u_p'(F_j), of one shared body.
    double hessian_entry(const Contact &c, const Coupling &coupling) const
    {
      return c.side[coupling.side].load_slope * coupling.compliance *
             contacts_[coupling.other].side[coupling.other_side].load_slope;
    }
    /// A loaded contact's time_step_stiffness from its tangent dF/d delta
    /// at the others' loads and its row's sum_{j != c} |H_cj|.
    double time_step_bound(double stiffness, double off_diagonal) const;

    MultiContactSettings settings_;
    /// The candidates taking part (a law, within reach), and each
    /// candidate's place among them (-1: none; force 0).  Most of the
    /// walk's candidates are out of reach: the solve does not see them.
    std::vector<Contact> contacts_;
    std::vector<long>    slot_;
    /// The candidates beyond reach, watched.
    std::vector<Candidate> watched_;
    /// The keys of this configuration's candidates (taking part or watched)
    /// and of the last one's.
    std::vector<std::uint64_t> candidate_keys_, last_candidate_keys_;
    /// The watched candidates taking part because they were closed in the
    /// last configuration (sorted keys): they take part again.
    std::vector<std::uint64_t> closed_beyond_reach_;
    std::size_t closed_seen_ = 0; ///< how many of them came as candidates beyond reach so far
    /// Per species, the kernel's lower bound (DiskCompliance::lowest_kernel).
    std::array<double, 2>    kernel_floor_{};
    std::vector<double>      bulge_bound_; ///< per body [mm], of the last check
    std::vector<std::size_t> coupling_start_;
    std::vector<Coupling>    couplings_;
    /// Warm start: a contact's pair overlap in the configuration solved
    /// `generation` (only the last one's are used) and the ones before it,
    /// while consecutive.  Entries are overwritten in place, not rebuilt
    /// each pass (the DEM's hot path).
    struct WarmStart
    {
      std::array<double, 3> pair_overlap{}; ///< newest first
      unsigned              generation = 0; ///< of the newest
      unsigned              depth      = 0; ///< how many are of consecutive configurations
      void                  add(const double s, const unsigned now)
      {
        depth        = depth > 0 && generation + 1 == now ? std::min(depth + 1, 3u) : 1;
        pair_overlap = {s, pair_overlap[0], pair_overlap[1]};
        generation   = now;
      }
      /// Extrapolated to the next configuration, quadratically where three
      /// are known (the DEM's step is constant): the error of a smooth
      /// motion falls from O(dt^2) to O(dt^3).
      double predicted() const
      {
        const std::array<double, 3> &p = pair_overlap;
        if (depth == 3)
          return 3 * p[0] - 3 * p[1] + p[2];
        return depth == 2 ? 2 * p[0] - p[1] : p[0];
      }
    };
    /// Of the last configuration's candidates taking part, in its order
    /// (carry_warm_starts puts them in this one's).
    std::vector<WarmStart>                         warm_;
    std::vector<std::uint64_t>                     warm_keys_;
    std::unordered_map<std::uint64_t, std::size_t> warm_place_;     ///< carry_warm_starts' buffer
    unsigned                                       generation_ = 0; ///< of the last solve
    /// Per body its contacts and their angles; per contact its couplings
    /// (buffers kept between configurations).
    std::vector<std::vector<std::pair<std::size_t, double>>> on_body_;
    std::vector<std::vector<Coupling>>                       coupled_;
    unsigned                                                 sweeps_      = 0;
    unsigned                                                 track_steps_ = 0;
    bool                                time_step_ = false; ///< of the solve under way
    std::vector<long>                   newton_index_;
    std::vector<Eigen::Triplet<double>> newton_entries_;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> newton_factor_;
    long                                               newton_pattern_rows_ = -1;
    /// The loaded contacts (keys, in order) of the kept factorisation and
    /// the configuration it was made in.
    std::vector<std::uint64_t> factor_contacts_;
    long                       factor_generation_ = -1;
    Eigen::VectorXd            lowest_mode_;
    double                     stiffest_mode_ = 0;
    std::vector<int>    newton_pattern_, newton_pattern_starts_; ///< of the factorised matrix
    std::vector<double> track_start_;                 ///< the warm start, for track() to put back
    Eigen::VectorXd     track_gradient_, track_step_; ///< track()'s buffers
    /// The steps' contraction in the last solve that measured it, and the
    /// factorisation's age then (configurations since it was made, + 1).
    struct TrackRate
    {
      double value = 1, age = 1;
    } track_rate_;
  };
} // namespace softcrystal
