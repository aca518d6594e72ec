// The multi-contact model's coupled solve (see multi_contact.h).
#include "dem/multi_contact.h"

#include "common/errors.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>

namespace softcrystal
{
  MultiContactSolver::MultiContactSolver(const MultiContactSettings &settings)
    : settings_(settings)
  {
    if (!(settings.kappa >= 0 && settings.kappa <= 10))
      throw InputError("Contact/kappa", "= " + short_string(settings.kappa), "0 to 10");
    if (!(settings.saturation >= 0 && settings.saturation <= 100))
      throw InputError("Contact/coupling saturation", "= " + short_string(settings.saturation),
                       "0 to 100");
    if (!(settings.radius[0] > 0 && settings.radius[1] > 0))
      throw InputError("multi-contact model",
                       "radii " + short_string(settings.radius[0]) + ", " +
                           short_string(settings.radius[1]) + " mm",
                       "> 0");
    if (!(settings.thickness > 0))
      throw InputError("multi-contact model", "thickness = " + short_string(settings.thickness),
                       "> 0");
    for (const DiskCompliance &disk : settings.disk)
      if (!(disk.modulus > 0) || !(disk.poisson_ratio > -1 && disk.poisson_ratio < 1))
        throw InputError("multi-contact model",
                         "disk modulus " + short_string(disk.modulus) + " MPa, Poisson ratio " +
                             short_string(disk.poisson_ratio),
                         "E' > 0, -1 < nu' < 1");
    for (std::size_t kind = 0; kind < settings.disk.size(); ++kind)
      kernel_floor_[kind] = settings.disk[kind].lowest_kernel(settings.frame);
  }

  void MultiContactSolver::begin()
  {
    contacts_.clear();
    slot_.clear();
    watched_.clear();
    closed_seen_ = 0;
    std::swap(candidate_keys_, last_candidate_keys_);
    candidate_keys_.clear();
  }

  void MultiContactSolver::add(const int i, const int j, const double overlap, const double angle_i,
                               const Law *law)
  {
    if (!law || !std::isfinite(overlap))
      {
        slot_.push_back(-1);
        return;
      }
    candidate_keys_.push_back(key(i, j));
    const Candidate candidate{slot_.size(), i, j, overlap, angle_i, law};
    slot_.push_back(-1);
    if (!(overlap > -settings_.reach))
      {
        if (!closed_beyond_reach(i, j))
          {
            watched_.push_back(candidate);
            return;
          }
        ++closed_seen_;
      }
    take_part(candidate);
  }

  void MultiContactSolver::take_part(const Candidate &candidate)
  {
    slot_[candidate.index] = long(contacts_.size());
    Contact &c             = contacts_.emplace_back();
    c.i                    = candidate.i;
    c.j                    = candidate.j;
    c.overlap              = candidate.overlap;
    c.angle_i              = candidate.angle_i;
    c.law                  = candidate.law;
  }

  double MultiContactSolver::compliance_scale(const int kind) const
  {
    const DiskCompliance &disk = settings_.disk[kind];
    return settings_.kappa / (disk.modulus * settings_.thickness);
  }

  namespace
  {
    /// The top of h(s) = s + C_cc f(s) (C_cc < 0, f convex): where its
    /// slope 1 + C_cc f'(s) vanishes, in [0, above] (slope <= 0 at `above`).
    double top_of_coupled_law(const PowerLawContact &law, const double self, const double above)
    {
      double low = 0, high = above;
      if (!(1 + self * law.stiffness(0) > 0))
        return 0;
      for (int k = 0; k < 200 && high - low > 1e-15 * high; ++k)
        {
          const double middle                                 = 0.5 * (low + high);
          (1 + self * law.stiffness(middle) > 0 ? low : high) = middle;
        }
      return low;
    }

    /// u(F) = F (1 + (F / F0)^2)^(-1/2) and its first two derivatives.
    struct SaturatedLoad
    {
      double load, slope, curvature;
    };
    SaturatedLoad saturated(const double force, const double saturation)
    {
      if (!std::isfinite(saturation))
        return {force, 1, 0};
      const double inverse = 1 / saturation, x = force * inverse, sigma = 1 / std::sqrt(1 + x * x);
      const double cube = sigma * sigma * sigma;
      return {force * sigma, cube, -3 * x * cube * sigma * sigma * inverse};
    }

    /// Adds a contact's coupling terms at its force F: sum_p u_p'(F) (A_p +
    /// G^p_cc u_p(F)) to `overlap` and their derivative in F, sum_p [u_p''
    /// (A_p + G^p_cc u_p) + G^p_cc u_p'^2], to `curvature` (one formula for
    /// the scalar solve and the Newton step's Hessian).
    void add_side_terms(const CouplingSide &side, const SaturatedLoad &u, double &overlap,
                        double &curvature)
    {
      const double due = side.coupled + side.self * u.load; // (G u)_c
      overlap += u.slope * due;
      curvature += u.curvature * due + side.self * u.slope * u.slope;
    }
    /// At a trial force F (the scalar solve).
    void add_coupling_terms(const std::array<CouplingSide, 2> &sides, const double force,
                            double &overlap, double &curvature)
    {
      for (const CouplingSide &side : sides)
        add_side_terms(side, saturated(force, side.saturation), overlap, curvature);
    }
    /// At the contact's own force, from its sides' stored load and
    /// derivatives (set_force).
    void add_coupling_terms(const std::array<CouplingSide, 2> &sides, double &overlap,
                            double &curvature)
    {
      for (const CouplingSide &side : sides)
        add_side_terms(side, {side.load, side.load_slope, side.load_curvature}, overlap, curvature);
    }

    /// A Newton step changes no force by more than this: half the larger of
    /// its own and a tenth of the largest (where the coupling has several
    /// solutions, a long step may leave the one the sweeps follow).
    double trust_region(const double force, const double largest)
    {
      return 0.5 * std::max(force, 0.1 * largest);
    }

    /// r(s) = s + sum_p u_p' (A_p + G_p u_p) - delta and dr/ds.
    std::pair<double, double> coupled_residual(const PowerLawContact             &law,
                                               const std::array<CouplingSide, 2> &sides,
                                               const double delta, const double s)
    {
      const ForceAndStiffness fs = law.force_and_stiffness(s);
      double                  r = s - delta, curvature = 0;
      add_coupling_terms(sides, fs.force, r, curvature);
      return {r, 1 + fs.stiffness * curvature};
    }
  } // namespace

  double coupled_pair_overlap_of(const PowerLawContact             &law,
                                 const std::array<CouplingSide, 2> &sides, const double delta,
                                 const double guess, bool &beyond, double &slope)
  {
    beyond            = false;
    const bool linear = !std::isfinite(sides[0].saturation) && !std::isfinite(sides[1].saturation);
    const double at_zero = sides[0].coupled + sides[1].coupled - delta; // r(0): u(0) = 0, u'(0) = 1
    if (!(at_zero < 0))
      {
        slope = coupled_residual(law, sides, delta, 0).second;
        return 0; // the others' loads hold it open: F >= 0
      }
    if (linear && sides[0].self == 0 && sides[1].self == 0)
      {
        slope = 1;
        return -at_zero; // kappa = 0 or rigid bodies: the pair law at delta - A, exactly
      }
    if (linear)
      {
        // h(s) = s + C_cc f(s) - rhs, C_cc < 0 and f convex: concave, -rhs
        // at 0.  Newton's tangent lies above it, so after the first step
        // every iterate is at or below the root and rises to it
        // monotonically (the DEM's hot path: one or two steps from the
        // warm start); past the top of h the root, if any, lies below it.
        const double self = sides[0].self + sides[1].self, rhs = -at_zero;
        double       s = guess > 0 ? guess : rhs;
        for (int iteration = 0; iteration < 100; ++iteration)
          {
            const ForceAndStiffness fs    = law.force_and_stiffness(s);
            const double            value = s + self * fs.force - rhs;
            slope                         = 1 + self * fs.stiffness;
            if (!(slope > 0))
              {
                const double top = top_of_coupled_law(law, self, s);
                if (top + self * law.force(top) < rhs)
                  {
                    beyond = true;
                    slope  = 1 + self * law.stiffness(top);
                    return top;
                  }
                s = 0;
                continue;
              }
            const double next = std::max(0.0, s - value / slope);
            if (std::abs(next - s) <= 1e-15 * std::max(s, next))
              return next;
            s = next;
          }
        return s;
      }
    // Saturated: r -> infinity with s (u' -> 0), so a root exists.  Newton
    // from the warm start, safeguarded by the bracket [low, high] found on
    // the way (r(low) < 0 < r(high)): bisection where a step leaves it,
    // doubling while no r > 0 is known.
    // r's rounding floor: delta and the A_p are of the size of the
    // overlaps, the root s can be far smaller (a contact at a gap that
    // its disks' other loads just close), and there r cannot be resolved
    // better than this.
    const double noise =
        8 * std::numeric_limits<double>::epsilon() *
        (std::abs(delta) + std::abs(sides[0].coupled) + std::abs(sides[1].coupled));
    double low = 0, high = INFINITY;
    double s = guess > 0 ? guess : -at_zero; // the pair law's overlap at the others' loads
    for (int iteration = 0; iteration < 300; ++iteration)
      {
        const auto [r, dr] = coupled_residual(law, sides, delta, s);
        slope              = dr;
        if (std::abs(r) <= noise)
          return s;
        if (r < 0)
          low = std::max(low, s);
        else
          high = std::min(high, s);
        double next = dr > 0 ? s - r / dr : NAN;
        if (std::abs(next - s) <= 1e-15 * std::max(s, next) ||
            (std::isfinite(high) && high - low <= 1e-15 * high))
          return std::isfinite(next) ? next : s;
        if (!(next >= low && next <= high))
          next = std::isfinite(high) ? 0.5 * (low + high) : 2 * std::max({s, low, 1e-12});
        s = next;
      }
    beyond = !std::isfinite(high);
    return s;
  }

  std::string no_pair_overlap(const int i, const int j, const double overlap, const double rhs,
                              const double top)
  {
    return "multi-contact: contact " + std::to_string(i) + "-" + std::to_string(j) +
           " at overlap " + short_string(overlap) + " mm has no pair overlap for a " +
           "load-free overlap of " + short_string(rhs) +
           " mm: its disks' own share of the far field outweighs the pair law's compliance "
           "beyond " +
           short_string(top) + " mm (the coupling does not hold at these loads)";
  }

  double coupled_pair_overlap(const PowerLawContact &law, const double self, const double rhs,
                              const double guess, const int i, const int j, const double overlap)
  {
    std::array<CouplingSide, 2> sides{};
    sides[0].self       = self;
    bool         beyond = false;
    double       slope  = 0;
    const double s      = coupled_pair_overlap_of(law, sides, rhs, guess, beyond, slope);
    if (beyond)
      throw NumericalError(no_pair_overlap(i, j, overlap, rhs, s));
    return s;
  }

  std::string MultiContactSolver::neighbourhood(const std::size_t k) const
  {
    // What loads contact k's disks: every other contact on them, its angle
    // from k's point, its geometric overlap and current force.
    const Contact     &c = contacts_[k];
    std::ostringstream out;
    out << "its disks' other contacts (angle from it [deg], overlap [mm], force [N]):";
    for (const int body : {c.i, c.j})
      {
        if (body < 0)
          continue;
        out << " disk " << body << ":";
        const double own = body == c.i ? c.angle_i : c.angle_i + M_PI;
        for (const auto &[other, angle] : on_body_[body])
          if (other != k)
            out << " (" << std::lround(std::remainder(angle - own, 2 * M_PI) * 180 / M_PI) << ", "
                << short_string(contacts_[other].overlap) << ", "
                << short_string(contacts_[other].force) << ")";
      }
    return out.str();
  }

  void MultiContactSolver::set_force(Contact &c, const double force)
  {
    c.force = force;
    for (CouplingSide &side : c.side)
      {
        const SaturatedLoad u = saturated(force, side.saturation);
        side.load             = u.load;
        side.load_slope       = u.slope;
        side.load_curvature   = u.curvature;
      }
  }

  void MultiContactSolver::set_pair_overlap(Contact &c, const double pair_overlap)
  {
    c.pair_overlap = pair_overlap;
    c.pair         = c.law->response(pair_overlap);
    set_force(c, c.pair.force);
  }

  void MultiContactSolver::gather(const std::size_t k)
  {
    Contact &c = contacts_[k];
    for (CouplingSide &side : c.side)
      side.coupled = 0;
    for (std::size_t m = coupling_start_[k]; m < coupling_start_[k + 1]; ++m)
      {
        const Coupling &coupling = couplings_[m];
        c.side[coupling.side].coupled +=
            coupling.compliance * contacts_[coupling.other].side[coupling.other_side].load;
      }
  }

  double MultiContactSolver::complementary_energy()
  {
    // Psi(F) = sum_c [Phi_c(F_c) - F_c delta_c] + sum_p u^p.G^p.u^p / 2, Phi_c(F)
    // = F s - phi_c(s): convex where the model holds, its minimum the
    // solution (the sweeps are exact coordinate descent on it).
    double energy = 0;
    for (std::size_t k = 0; k < contacts_.size(); ++k)
      {
        Contact &c = contacts_[k];
        if (!(c.force > 0))
          continue;
        gather(k);
        energy += c.force * (c.pair_overlap - c.overlap) - c.pair.energy;
        for (const CouplingSide &side : c.side)
          energy += 0.5 * side.load * (side.coupled + side.self * side.load);
      }
    return energy;
  }

  std::vector<std::size_t> MultiContactSolver::loaded_contacts()
  {
    // Loaded: s > 0, below the top of its coupled law.
    std::vector<std::size_t> free;
    std::vector<long>       &index = newton_index_;
    index.assign(contacts_.size(), -1);
    for (std::size_t k = 0; k < contacts_.size(); ++k)
      {
        const Contact &c = contacts_[k];
        if (!c.beyond && c.pair_overlap > 0 && c.pair.stiffness > 0)
          {
            index[k] = long(free.size());
            free.push_back(k);
          }
      }
    return free;
  }

  void MultiContactSolver::hessian(const std::vector<std::size_t> &free,
                                   Eigen::SparseMatrix<double> *matrix, Eigen::VectorXd &gradient)
  {
    // Over the loaded contacts:
    // dPsi/dF_c = s_c + sum_p u_p'(F_c) (G^p u^p)_c - delta_c and
    //   d2Psi/dF_c2     = 1 / f_c'(s_c) + sum_p [u_p'' (G^p u^p)_c + G^p_cc u_p'^2],
    //   d2Psi/dF_c dF_j = sum_p u_p'(F_c) G^p_cj u_p'(F_j).
    const std::vector<long>             &index   = newton_index_;
    std::vector<Eigen::Triplet<double>> &entries = newton_entries_;
    entries.clear();
    gradient.resize(long(free.size()));
    for (std::size_t a = 0; a < free.size(); ++a)
      {
        const std::size_t k = free[a];
        Contact          &c = contacts_[k];
        gather(k);
        double diagonal = 1 / c.pair.stiffness;
        double residual = c.pair_overlap - c.overlap;
        add_coupling_terms(c.side, residual, diagonal);
        gradient(long(a)) = residual;
        if (!matrix)
          continue;
        entries.emplace_back(long(a), long(a), diagonal);
        for (std::size_t m = coupling_start_[k]; m < coupling_start_[k + 1]; ++m)
          {
            const Coupling &coupling = couplings_[m];
            const long      b        = index[coupling.other];
            if (b < 0)
              continue;
            entries.emplace_back(long(a), b, hessian_entry(c, coupling));
          }
      }
    if (matrix)
      {
        matrix->resize(long(free.size()), long(free.size()));
        matrix->setFromTriplets(entries.begin(), entries.end());
      }
  }

  bool MultiContactSolver::factorise(const Eigen::SparseMatrix<double> &matrix,
                                     const std::vector<std::size_t>    &free)
  {
    // The pattern (which contacts are loaded, and their couplings) mostly
    // stays from one configuration to the next: its ordering and symbolic
    // factorisation are kept while it does.
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> &factor = newton_factor_;
    const bool                                          same_pattern =
        matrix.rows() == newton_pattern_rows_ &&
        matrix.nonZeros() == long(newton_pattern_.size()) &&
        std::equal(newton_pattern_.begin(), newton_pattern_.end(), matrix.innerIndexPtr()) &&
        std::equal(newton_pattern_starts_.begin(), newton_pattern_starts_.end(),
                   matrix.outerIndexPtr());
    if (!same_pattern)
      {
        factor.analyzePattern(matrix);
        newton_pattern_rows_ = matrix.rows();
        newton_pattern_.assign(matrix.innerIndexPtr(), matrix.innerIndexPtr() + matrix.nonZeros());
        newton_pattern_starts_.assign(matrix.outerIndexPtr(),
                                      matrix.outerIndexPtr() + matrix.outerSize() + 1);
      }
    factor.factorize(matrix);
    factor_contacts_.clear();
    if (factor.info() != Eigen::Success || !(factor.vectorD().minCoeff() > 0))
      return false; // not convex here: the sweeps go on (and report it if they fail)
    for (const std::size_t k : free)
      factor_contacts_.push_back(key(contacts_[k].i, contacts_[k].j));
    factor_generation_ = generation_;
    return true;
  }

  void MultiContactSolver::follow_lowest_mode()
  {
    // One step of inverse iteration per Newton step (from the last one's
    // vector) follows H's lowest eigenvalue: 1 / lambda_min is the
    // stiffest coupled mode [N/mm], which the DEM's time step must resolve
    // (a contact's own tangent, at the others' loads, can be far softer).
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> &factor = newton_factor_;
    const long                                                rows = long(factor_contacts_.size());
    if (lowest_mode_.size() != rows)
      {
        // A start with a part in every mode (a uniform one is an
        // eigenvector of a symmetric disk's couplings).
        lowest_mode_.resize(rows);
        for (long a = 0; a < rows; ++a)
          lowest_mode_(a) = 1 + 0.5 * std::sin(1.0 + 2.3 * double(a));
      }
    const Eigen::VectorXd image = factor.solve(lowest_mode_);
    if (image.allFinite() && image.norm() > 0)
      {
        stiffest_mode_ = lowest_mode_.dot(image) / lowest_mode_.squaredNorm();
        lowest_mode_   = image / image.norm();
      }
  }

  bool MultiContactSolver::factorisation_serves(const std::vector<std::size_t> &free) const
  {
    bool serves = !factor_contacts_.empty() && factor_contacts_.size() == free.size() &&
                  factor_generation_ + long(settings_.factor_reuse) >= long(generation_);
    for (std::size_t a = 0; serves && a < free.size(); ++a)
      serves = factor_contacts_[a] == key(contacts_[free[a]].i, contacts_[free[a]].j);
    return serves;
  }

  bool MultiContactSolver::track()
  {
    // The DEM's hot path.  A time step moves the contacts so little that,
    // from the extrapolated warm start, Newton's step with the kept
    // factorisation of H (for the same loaded contacts) converges in two
    // or three steps: each costs one pass over the contacts and one pair
    // of triangular solves, where a sweep solves every scalar equation
    // anew.  It serves only while nothing else changes: no contact opens
    // (s would fall to 0) or closes (an open one's others' loads would
    // press it, A_0 + A_1 < delta), no step leaves the trust region of
    // descend(), and the steps contract; else the state is put back as the
    // warm start left it and the sweeps take over.  The solution is the
    // sweeps' (the same equations, to the same tolerance on the forces'
    // change).
    track_steps_ = 0;
    if (!settings_.newton || settings_.factor_reuse == 0)
      return false;
    const std::vector<std::size_t> free = loaded_contacts();
    if (free.empty())
      return false;
    // Too old, or other contacts loaded: H afresh at the warm start (its
    // pattern's analysis is kept while the contacts are the same), and
    // with it the first step's gradient.
    const bool fresh = !factorisation_serves(free);
    if (fresh)
      {
        Eigen::SparseMatrix<double> matrix;
        hessian(free, &matrix, track_gradient_);
        if (!factorise(matrix, free))
          return false;
      }
    std::vector<double> &start = track_start_; // only the loaded ones move
    start.resize(free.size());
    for (std::size_t a = 0; a < free.size(); ++a)
      start[a] = contacts_[free[a]].pair_overlap;
    const auto give_back = [&] {
      for (std::size_t a = 0; a < free.size(); ++a)
        set_pair_overlap(contacts_[free[a]], start[a]);
      return false;
    };
    constexpr int    max_steps = 4;
    Eigen::VectorXd &gradient = track_gradient_, &dforce = track_step_;
    double           last_change = INFINITY;
    // An open contact stays open (F = 0) while its disks' other loads do
    // not press it, A_0 + A_1 >= delta.
    const auto none_closes = [&] {
      for (std::size_t k = 0; k < contacts_.size(); ++k)
        if (newton_index_[k] < 0)
          {
            Contact &c = contacts_[k];
            gather(k);
            if (!(c.side[0].coupled + c.side[1].coupled - c.overlap >= 0))
              return false;
          }
      return true;
    };
    for (int step = 0; step < max_steps; ++step)
      {
        if (step > 0 || !fresh)
          hessian(free, nullptr, gradient);
        gradient = -gradient;
        dforce   = newton_factor_.solve(gradient);
        if (!dforce.allFinite())
          return give_back();
        double largest = 0;
        for (const std::size_t k : free)
          largest = std::max(largest, contacts_[k].force);
        double change = 0;
        for (std::size_t a = 0; a < free.size(); ++a)
          {
            Contact     &c    = contacts_[free[a]];
            const double room = trust_region(c.force, largest);
            const double next = c.pair_overlap + dforce(long(a)) / c.pair.stiffness;
            if (!(std::abs(dforce(long(a))) <= room) || !(next > 0))
              return give_back(); // a long step, or opening
            const double before = c.force;
            set_pair_overlap(c, next);
            change  = std::max(change, std::abs(c.force - before));
            largest = std::max(largest, c.force);
          }
        // The steps contract linearly, by |1 - H_old^-1 H| (the older the
        // factorisation, the slower): what is left after this one is about
        // the observed rate times its change.  At a time step (the DEM:
        // each configuration close to the last) the first step goes by the
        // rate a last solve measured, scaled with the factorisation's age
        // (|H - H_old| grows about linearly with it) and doubled; elsewhere
        // (the minimiser's jumps, whose energies must match their forces
        // to the tolerance) it has no rate to go by.
        const double age = double(generation_) - double(factor_generation_) + 1;
        const double first_rate =
            time_step_ ? std::min(1.0, 2 * track_rate_.value * age / track_rate_.age) : 1.0;
        const double rate = step == 0 ? first_rate : change / last_change;
        if (rate * change <= settings_.tolerance * largest)
          {
            if (!none_closes())
              return give_back();
            if (step > 0)
              track_rate_ = {rate, age};
            track_steps_ = unsigned(step + 1);
            follow_lowest_mode();
            return true;
          }
        if (step > 0 && !(rate < 0.5))
          return give_back(); // not contracting
        last_change = change;
      }
    return give_back();
  }

  bool MultiContactSolver::newton_step()
  {
    // Newton on the loaded contacts, in s: J ds = -dPsi/dF with J = H
    // diag(f'(s)), so H dF = -dPsi/dF and ds_c = dF_c / f_c'(s_c); H
    // symmetric (sparse Cholesky, which also checks it positive definite),
    // the step halved until Psi falls.  Contacts opening or closing are
    // the sweeps' (the bound F >= 0).  H's factorisation is kept for the
    // same loaded contacts over a few configurations (a DEM step moves
    // them little): with a slightly older H the step still lowers Psi and
    // the iteration contracts by |1 - H_old^-1 H|, and the solution is
    // the same, to the sweeps' tolerance; where a kept one gives no
    // descent, H is factorised afresh.
    const std::vector<std::size_t> free = loaded_contacts();
    if (free.empty())
      return false;
    // Kept while young enough, and for one solve's later steps unless
    // the sweeps slow down (then once afresh in this configuration).
    const bool kept =
        factorisation_serves(free) && (factor_generation_ == long(generation_) || sweeps_ <= 3);
    Eigen::SparseMatrix<double> matrix;
    Eigen::VectorXd             gradient;
    hessian(free, kept ? nullptr : &matrix, gradient);
    if (!kept && !factorise(matrix, free))
      return false;
    follow_lowest_mode();
    if (descend(free, gradient))
      return true;
    if (!kept)
      return false;
    hessian(free, &matrix, gradient); // descend left the state as it was
    return factorise(matrix, free) && descend(free, gradient);
  }

  bool MultiContactSolver::descend(const std::vector<std::size_t> &free,
                                   const Eigen::VectorXd          &gradient)
  {
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> &factor = newton_factor_;
    const Eigen::VectorXd                                     step   = factor.solve(-gradient);
    if (!step.allFinite())
      return false;
    std::vector<double> start(free.size()), slope(free.size());
    for (std::size_t a = 0; a < free.size(); ++a)
      {
        const Contact &c = contacts_[free[a]];
        start[a]         = c.pair_overlap;
        slope[a]         = c.pair.stiffness;
      }
    const double before = complementary_energy();
    double       scale  = 0; // of Psi's terms, for a fall lost in rounding
    for (const Contact &c : contacts_)
      scale += c.force * std::abs(c.overlap);
    // The step scaled into the trust region.
    double largest = 0, first = 1;
    for (const std::size_t k : free)
      largest = std::max(largest, contacts_[k].force);
    for (std::size_t a = 0; a < free.size(); ++a)
      {
        const double room = trust_region(contacts_[free[a]].force, largest);
        if (std::abs(step(long(a))) > room)
          first = std::min(first, room / std::abs(step(long(a))));
      }
    for (double fraction = first; fraction > 1e-3 * first; fraction /= 2)
      {
        for (std::size_t a = 0; a < free.size(); ++a)
          {
            set_pair_overlap(contacts_[free[a]],
                             std::max(0.0, start[a] + fraction * step(long(a)) / slope[a]));
          }
        if (complementary_energy() <= before + 1e-14 * scale)
          return true;
      }
    for (std::size_t a = 0; a < free.size(); ++a)
      {
        set_pair_overlap(contacts_[free[a]], start[a]);
      }
    return false;
  }

  std::string MultiContactSolver::definiteness()
  {
    Eigen::SparseMatrix<double>    matrix;
    Eigen::VectorXd                gradient;
    const std::vector<std::size_t> free = loaded_contacts();
    hessian(free, &matrix, gradient);
    if (free.empty() || free.size() > 2000)
      return "";
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen{Eigen::MatrixXd(matrix)};
    const Eigen::VectorXd                               &values = eigen.eigenvalues();
    std::ostringstream                                   out;
    out << "; the Hessian of its complementary energy over the " << free.size()
        << " loaded contacts has eigenvalues " << short_string(values(0)) << " .. "
        << short_string(values(values.size() - 1)) << " mm/N";
    if (!(values(0) > 0))
      out << " (not convex: the model does not hold at these loads)";
    else
      out << " (convex, the sweeps slowed by its condition)";
    out << ", its lowest mode on contacts";
    const Eigen::VectorXd mode = eigen.eigenvectors().col(0);
    for (long a = 0; a < mode.size(); ++a)
      if (std::abs(mode(a)) > 0.2)
        {
          const Contact &c = contacts_[free[std::size_t(a)]];
          out << " " << c.i << "-" << c.j << " (" << short_string(c.force) << " N)";
        }
    return out.str();
  }

  void MultiContactSolver::sweep_to_convergence()
  {
    const std::size_t n             = contacts_.size();
    constexpr double  divergence    = 1e6;
    double            first_largest = 0;
    for (sweeps_ = 1;; ++sweeps_)
      {
        double change = 0, largest = 0;
        for (std::size_t k = 0; k < n; ++k)
          {
            Contact &c = contacts_[k];
            gather(k);
            // The others' loads as at its last solve: the same s again
            // (the sweeps' hot path once most contacts have settled).
            if (c.side[0].coupled == c.solved_for[0] && c.side[1].coupled == c.solved_for[1])
              {
                largest = std::max(largest, c.force);
                continue;
              }
            c.solved_for = {c.side[0].coupled, c.side[1].coupled};
            // A contact past the top of its coupled law waits there for
            // the others: only a converged state with one there has none.
            const double previous = c.force;
            double       slope    = 1;
            set_pair_overlap(c, coupled_pair_overlap_of(*c.law, c.side, c.overlap, c.pair_overlap,
                                                        c.beyond, slope));
            change  = std::max(change, std::abs(c.force - previous));
            largest = std::max(largest, c.force);
          }
        if (change <= settings_.tolerance * largest)
          {
            const auto stuck = std::find_if(contacts_.begin(), contacts_.end(),
                                            [](const Contact &c) { return c.beyond; });
            if (stuck != contacts_.end())
              {
                const Contact &c = *stuck;
                throw NumericalError(
                    no_pair_overlap(c.i, c.j, c.overlap,
                                    c.overlap - c.side[0].coupled - c.side[1].coupled,
                                    c.pair_overlap) +
                    "; " + neighbourhood(std::size_t(stuck - contacts_.begin())) + definiteness());
              }
            break;
          }
        // Diverging sweeps (a non-convex coupling) are stopped at once, not
        // after max_sweeps: no solution is a million times the first sweep's.
        if (sweeps_ == 1)
          first_largest = largest;
        const bool diverging = !(largest <= divergence * first_largest);
        if (sweeps_ == settings_.max_sweeps || diverging)
          throw NumericalError("multi-contact: the coupled contact forces " +
                               std::string(diverging ? "diverge" : "did not converge") + " in " +
                               std::to_string(sweeps_) + " sweeps (last change " +
                               short_string(change) + " N, largest force " + short_string(largest) +
                               " N)" + definiteness());
        if (settings_.newton)
          newton_step();
      }
  }

  void MultiContactSolver::carry_warm_starts()
  {
    // Between neighbour-list rebuilds the candidates come in the same
    // order each configuration: the warm starts stay in place.  Otherwise
    // they are found by key.
    const std::size_t n    = contacts_.size();
    bool              same = warm_keys_.size() == n;
    for (std::size_t k = 0; same && k < n; ++k)
      same = warm_keys_[k] == key(contacts_[k].i, contacts_[k].j);
    if (same)
      return;
    std::unordered_map<std::uint64_t, std::size_t> &place = warm_place_;
    place.clear();
    for (std::size_t k = 0; k < warm_keys_.size(); ++k)
      place.emplace(warm_keys_[k], k);
    std::vector<WarmStart> carried(n);
    warm_keys_.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      {
        warm_keys_[k] = key(contacts_[k].i, contacts_[k].j);
        const auto it = place.find(warm_keys_[k]);
        if (it != place.end())
          carried[k] = warm_[it->second];
      }
    warm_ = std::move(carried);
  }

  void MultiContactSolver::set_up(const std::vector<int> &species)
  {
    const std::size_t n = contacts_.size();
    // Each deformable body's contacts, with the angle of each seen from it.
    std::vector<std::vector<std::pair<std::size_t, double>>> &on_body = on_body_;
    on_body.resize(species.size());
    for (auto &list : on_body)
      list.clear();
    const auto saturation_of = [&](const int body) {
      const int             kind = species[body];
      const DiskCompliance &disk = settings_.disk[kind];
      return settings_.saturation > 0 ? settings_.saturation * disk.modulus * settings_.thickness *
                                            settings_.radius[kind]
                                      : INFINITY;
    };
    for (std::size_t k = 0; k < n; ++k)
      {
        Contact &c   = contacts_[k];
        c.side       = {};
        c.solved_for = {NAN, NAN};
        c.beyond     = false;
        // A rigid disk's side keeps no compliance: u = F, no terms.
        if (!settings_.rigid[species[c.i]])
          {
            on_body[c.i].push_back({k, c.angle_i});
            c.side[0].saturation = saturation_of(c.i);
          }
        if (c.j >= 0 && !settings_.rigid[species[c.j]])
          {
            on_body[c.j].push_back({k, c.angle_i + M_PI});
            c.side[1].saturation = saturation_of(c.j);
          }
      }
    std::vector<std::vector<Coupling>> &coupled = coupled_;
    coupled.resize(std::max(coupled.size(), n));
    for (std::size_t k = 0; k < n; ++k)
      coupled[k].clear();
    for (std::size_t b = 0; b < on_body.size(); ++b)
      {
        const auto &list = on_body[b];
        if (list.empty())
          continue;
        const DiskCompliance &disk        = settings_.disk[species[b]];
        const double          scale       = compliance_scale(species[b]);
        const KernelFrame     frame       = settings_.frame;
        const double          self_kernel = disk.opposite_share(frame);
        const auto            side_of     = [&](const std::size_t k) {
          return contacts_[k].i == int(b) ? 0u : 1u;
        };
        for (std::size_t a = 0; a < list.size(); ++a)
          {
            const std::size_t ka                 = list[a].first;
            contacts_[ka].side[side_of(ka)].self = -scale * self_kernel;
            for (std::size_t z = a + 1; z < list.size(); ++z)
              {
                const std::size_t                 kz    = list[z].first;
                const double                      angle = list[a].second - list[z].second;
                const DiskCompliance::KernelValue g     = disk.kernel_and_derivative(angle, frame);
                const double                      compliance = scale * g.value,
                             derivative                      = scale * g.derivative; // dg odd
                coupled[ka].push_back({kz, compliance, derivative, side_of(ka), side_of(kz)});
                coupled[kz].push_back({ka, compliance, -derivative, side_of(kz), side_of(ka)});
              }
          }
      }
    coupling_start_.assign(n + 1, 0);
    couplings_.clear();
    for (std::size_t k = 0; k < n; ++k)
      {
        coupling_start_[k] = couplings_.size();
        couplings_.insert(couplings_.end(), coupled[k].begin(), coupled[k].end());
      }
    coupling_start_[n] = couplings_.size();

    // Warm start: the last configuration's force of the same contact, else
    // the pair law at the geometric overlap.
    carry_warm_starts();
    for (std::size_t k = 0; k < n; ++k)
      {
        Contact         &c    = contacts_[k];
        const WarmStart &last = warm_[k];
        if (last.generation == generation_ && last.depth > 0)
          set_pair_overlap(
              c, std::max(0.0, settings_.extrapolate ? last.predicted() : last.pair_overlap[0]));
        else
          set_pair_overlap(c, std::max(0.0, c.overlap));
      }
  }

  bool MultiContactSolver::take_in_closed_candidates(const std::vector<int> &species)
  {
    if (watched_.empty())
      return false;
    // Each rim's bulge is at most -min(g) sum_j u_j / (E' t) anywhere: a
    // watched candidate whose gap is wider than its two bodies' bounds stays
    // open without a look at the kernel (most of them, before the pattern).
    bulge_bound_.assign(species.size(), 0.0);
    for (const Contact &c : contacts_)
      if (c.force > 0)
        {
          bulge_bound_[c.i] += c.side[0].load;
          if (c.j >= 0)
            bulge_bound_[c.j] += c.side[1].load;
        }
    for (std::size_t body = 0; body < species.size(); ++body)
      bulge_bound_[body] *= settings_.rigid[species[body]]
                                ? 0.0
                                : -kernel_floor_[species[body]] * compliance_scale(species[body]);
    bool taken = false;
    for (const Candidate &w : watched_)
      {
        const double gap = -w.overlap;
        if (gap >= bulge_bound_[w.i] + (w.j >= 0 ? bulge_bound_[w.j] : 0.0))
          continue;
        // A = sum_p A_p at its point, A_p = sum_j G^p_wj u_p(F_j): closed
        // where A < delta (u'(0) = 1), as an open contact in the solve.
        double coupled = 0;
        bool   behind  = false; // another contact at its very point
        for (const int body : {w.i, w.j})
          {
            if (body < 0 || settings_.rigid[species[body]])
              continue;
            const DiskCompliance &disk  = settings_.disk[species[body]];
            const double          own   = body == w.i ? w.angle_i : w.angle_i + M_PI;
            const double          scale = compliance_scale(species[body]);
            for (const auto &[k, angle] : on_body_[body])
              {
                const Contact &c = contacts_[k];
                if (!(c.force > 0))
                  continue;
                const double apart = std::remainder(own - angle, 2 * M_PI);
                if (std::abs(apart) < 1e-9)
                  behind = true;
                else
                  coupled += scale * disk.kernel_and_derivative(apart, settings_.frame).value *
                             c.side[c.i == body ? 0 : 1].load;
              }
          }
        if (behind || !(coupled < w.overlap))
          continue;
        const std::uint64_t id = key(w.i, w.j);
        if (time_step_ && generation_ > 0 &&
            std::find(last_candidate_keys_.begin(), last_candidate_keys_.end(), id) ==
                last_candidate_keys_.end())
          throw NumericalError("multi-contact: contact " + std::to_string(w.i) + "-" +
                               std::to_string(w.j) + " comes into sight at a gap of " +
                               short_string(gap) + " mm already closed by its disks' bulge (" +
                               short_string(-coupled) +
                               " mm): its force would jump from 0; raise Contact/reach (now " +
                               short_string(settings_.reach) + " mm, seen to twice it) above " +
                               short_string(0.5 * gap) + " mm");
        take_part(w);
        taken = true;
      }
    if (taken)
      watched_.erase(std::remove_if(watched_.begin(), watched_.end(),
                                    [&](const Candidate &w) { return slot_[w.index] >= 0; }),
                     watched_.end());
    return taken;
  }

  void MultiContactSolver::solve(const std::vector<int> &species, const bool time_step)
  {
    time_step_ = time_step;
    // A contact closed beyond reach in the last configuration that is no
    // candidate now has left sight still pressed (the neighbour list
    // dropped it): its force would fall from its last value to 0.  (Each
    // one still beyond reach was counted as it came; a search only where
    // some were not, gone or back within reach.)  Both sight errors hold
    // along a trajectory, a DEM step on from the last configuration; the
    // minimiser's line search jumps, and there the last configuration is
    // no neighbour of this one (L-BFGS on chi053 stopped at 15.3 % of its
    // unloading on a trial point's contact).
    if (time_step_ && closed_seen_ != closed_beyond_reach_.size())
      for (const std::uint64_t id : closed_beyond_reach_)
        if (std::find(candidate_keys_.begin(), candidate_keys_.end(), id) == candidate_keys_.end())
          throw NumericalError(
              "multi-contact: contact " + std::to_string(int(std::uint32_t(id >> 32))) + "-" +
              std::to_string(int(std::uint32_t(id))) +
              " leaves sight still closed by its disks' bulge: its force would drop to 0; raise "
              "Contact/reach (now " +
              short_string(settings_.reach) + " mm, seen to twice it)");
    do
      {
        set_up(species);
        if (track())
          sweeps_ = 0;
        else
          sweep_to_convergence();
      }
    while (take_in_closed_candidates(species));
    ++generation_;
    closed_beyond_reach_.clear();
    const std::size_t n = contacts_.size();
    for (std::size_t k = 0; k < n; ++k)
      {
        Contact &c = contacts_[k];
        if (c.force > 0 && !(c.overlap > -settings_.reach))
          closed_beyond_reach_.push_back(key(c.i, c.j));
        c.response = {};
        c.angular  = 0;
        if (!(c.force > 0))
          continue;
        gather(k);
        // dE/dtheta_c = -sum_j u_c dG_cj/dtheta_c u_j (envelope theorem:
        // dE/dG_cj = -u_c u_j / 2 for each of G_cj and G_jc).  A pair's
        // angle seen from either disk moves with the line of centres.
        double off_diagonal = 0; // sum_j |H_cj| over the loaded others
        for (std::size_t m = coupling_start_[k]; m < coupling_start_[k + 1]; ++m)
          {
            const Coupling &coupling = couplings_[m];
            const Contact  &other    = contacts_[coupling.other];
            c.angular -= c.side[coupling.side].load * coupling.derivative *
                         other.side[coupling.other_side].load;
            if (other.force > 0)
              off_diagonal += std::abs(hessian_entry(c, coupling));
          }
        warm_[k].add(c.pair_overlap, generation_);
        const ContactResponse &pair            = c.pair;
        double                 coupling_energy = 0; // sum_p u_p (G^p u^p)_c / 2
        for (const CouplingSide &side : c.side)
          coupling_energy += 0.5 * side.load * (side.coupled + side.self * side.load);
        c.response.force  = c.force; // dE/d delta_c, the envelope theorem
        c.response.energy = pair.energy + c.force * (c.overlap - c.pair_overlap) - coupling_energy;
        // dF/d delta at the others' loads: 1 / (dr/ds) of the scalar
        // equation, r' = 1 + f'(s) sum_p [u_p'' (G^p u^p)_c + G^p_cc u_p'^2].
        double unused = 0, curvature = 0;
        add_coupling_terms(c.side, unused, curvature);
        c.response.stiffness  = pair.stiffness / (1 + pair.stiffness * curvature);
        c.time_step_stiffness = time_step_bound(c.response.stiffness, off_diagonal);
        if (!std::isfinite(c.response.energy) || !std::isfinite(c.response.stiffness) ||
            !std::isfinite(c.angular))
          throw NumericalError("multi-contact: contact " + std::to_string(c.i) + "-" +
                               std::to_string(c.j) + " at overlap " + short_string(c.overlap) +
                               " mm has a non-finite energy, stiffness or angular force (force " +
                               short_string(c.force) + " N, pair overlap " +
                               short_string(c.pair_overlap) + " mm)");
      }
    std::sort(closed_beyond_reach_.begin(), closed_beyond_reach_.end());
  }

  double MultiContactSolver::time_step_bound(const double stiffness,
                                             const double off_diagonal) const
  {
    // dF/d delta = H^-1 over the loaded contacts, and H >= diag(m) with
    // the Gershgorin margins m_c = H_cc - sum_{j != c} |H_cj|: where every
    // m_c > 0, dF/d delta <= diag(1 / m), and the network's critical step
    // is bounded like the pair law's, contact by contact.  Each contact
    // takes the smaller of that and the stiffest mode (a margin near 0
    // bounds nothing useful), and a contact whose row is not dominant
    // takes the stiffest mode.  H_cc is 1 / (dF/d delta at the others'
    // loads).
    const double margin = 1 / stiffness - off_diagonal;
    double       bound  = margin > 0 ? 1 / margin : stiffest_mode_;
    if (stiffest_mode_ > 0)
      bound = std::min(bound, stiffest_mode_);
    return std::max(stiffness, bound);
  }
} // namespace softcrystal
