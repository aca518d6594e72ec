// The multi-contact model's coupled solve (see multi_contact.h).
#include "dem/multi_contact.h"

#include "common/errors.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>

namespace softcrystal
{
  MultiContactSolver::MultiContactSolver(const MultiContactSettings &settings)
    : settings_(settings)
  {
    if (!(settings.kappa >= 0 && settings.kappa <= 10))
      throw InputError("Contact/kappa", "= " + short_string(settings.kappa), "0 to 10");
    if (!(settings.softening >= 0 && settings.softening <= 100))
      throw InputError("Contact/coupling softening", "= " + short_string(settings.softening),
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
  }

  void MultiContactSolver::begin() { contacts_.clear(); }

  void MultiContactSolver::add(const int i, const int j, const double overlap, const double angle_i,
                               const Law *law)
  {
    Contact c;
    c.i       = i;
    c.j       = j;
    c.overlap = overlap;
    c.angle_i = angle_i;
    c.law     = law && overlap > -settings_.reach ? law : nullptr;
    contacts_.push_back(c);
  }

  double coupled_pair_overlap(const PowerLawContact &law, const double self, const double rhs,
                              const double guess, const int i, const int j, const double overlap)
  {
    if (!(rhs > 0))
      return 0;
    if (self == 0) // kappa = 0 or rigid bodies: exactly the pair law
      return rhs;
    // h(s) = s + C_cc f(s) - rhs, C_cc <= 0 and f convex: h is concave,
    // -rhs at s = 0.  Newton's tangent lies above a concave curve, so after
    // the first step every iterate is at or below the root and rises to it
    // monotonically; where the slope 1 + C_cc f'(s) is no longer positive
    // below the root there is none (the disk's own share of the far field
    // outweighs the pair law's compliance).
    double s = guess > 0 ? guess : rhs;
    for (int iteration = 0; iteration < 100; ++iteration)
      {
        const ForceAndStiffness fs    = law.force_and_stiffness(s);
        const double            value = s + self * fs.force - rhs;
        const double            slope = 1 + self * fs.stiffness;
        if (!(slope > 0))
          {
            if (value < 0)
              throw NumericalError(
                  "multi-contact: contact " + std::to_string(i) + "-" + std::to_string(j) +
                  " at overlap " + short_string(overlap) + " mm has no pair overlap for a " +
                  "load-free overlap of " + short_string(rhs) +
                  " mm: its disks' own share of the far field outweighs the pair law's "
                  "compliance at " +
                  short_string(s) + " mm (the linear coupling does not hold at these loads)");
            s *= 0.5; // beyond the top of h: back towards the root
            continue;
          }
        const double next = std::max(0.0, s - value / slope);
        if (std::abs(next - s) <= 1e-15 * std::max(s, next))
          return next;
        s = next;
      }
    return s;
  }

  double MultiContactSolver::pair_overlap_for(const Contact &c, const double rhs,
                                              const double guess) const
  {
    return coupled_pair_overlap(*c.law, c.self, rhs, guess, c.i, c.j, c.overlap);
  }

  void MultiContactSolver::solve(const std::vector<int> &species)
  {
    const std::size_t n = contacts_.size();
    // Each deformable body's contacts, with the angle of each seen from it.
    std::vector<std::vector<std::pair<std::size_t, double>>> &on_body = on_body_;
    on_body.resize(species.size());
    for (auto &list : on_body)
      list.clear();
    for (std::size_t k = 0; k < n; ++k)
      {
        Contact &c       = contacts_[k];
        c.self           = 0;
        c.self_softening = 0;
        if (!c.law)
          continue;
        on_body[c.i].push_back({k, c.angle_i});
        if (c.j >= 0)
          on_body[c.j].push_back({k, c.angle_i + M_PI});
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
        const DiskCompliance &disk  = settings_.disk[species[b]];
        const double          scale = settings_.kappa / (disk.modulus * settings_.thickness);
        const double          self  = -scale * disk.kernel(M_PI);
        // Each contact's share h on this body (1 without softening).
        const double radius = settings_.radius[species[b]];
        share_.resize(list.size());
        growth_.resize(list.size());
        for (std::size_t a = 0; a < list.size(); ++a)
          {
            const double ratio = std::max(contacts_[list[a].first].overlap, 0.0) / radius;
            share_[a]          = 1 / std::sqrt(1 + settings_.softening * ratio * ratio);
            growth_[a]         = -settings_.softening * ratio / radius * share_[a] * share_[a];
          }
        for (std::size_t a = 0; a < list.size(); ++a)
          {
            Contact     &c         = contacts_[list[a].first];
            const double own_share = self * share_[a] * share_[a];
            c.self += own_share;
            c.self_softening += growth_[a] * own_share;
            for (std::size_t z = a + 1; z < list.size(); ++z)
              {
                const double angle      = list[a].second - list[z].second;
                const double shares     = share_[a] * share_[z];
                const double compliance = scale * shares * disk.kernel(angle);
                const double derivative =
                    scale * shares * disk.kernel_derivative(angle); // odd in angle
                coupled[list[a].first].push_back(
                    {list[z].first, compliance, derivative, growth_[a]});
                coupled[list[z].first].push_back(
                    {list[a].first, compliance, -derivative, growth_[z]});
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
    for (Contact &c : contacts_)
      {
        c.force = 0;
        if (!c.law)
          continue;
        const auto it = last_.find(key(c.i, c.j));
        if (it != last_.end() && it->second.generation == generation_)
          {
            c.force        = it->second.force;
            c.pair_overlap = it->second.pair_overlap;
          }
        else
          {
            c.force        = c.law->force(c.overlap);
            c.pair_overlap = std::max(0.0, c.overlap);
          }
      }
    for (sweeps_ = 1;; ++sweeps_)
      {
        double change = 0, largest = 0;
        for (std::size_t k = 0; k < n; ++k)
          {
            Contact &c = contacts_[k];
            if (!c.law)
              continue;
            double rhs = c.overlap;
            for (std::size_t m = coupling_start_[k]; m < coupling_start_[k + 1]; ++m)
              rhs -= couplings_[m].compliance * contacts_[couplings_[m].other].force;
            c.pair_overlap     = pair_overlap_for(c, rhs, c.pair_overlap);
            const double force = c.law->force(c.pair_overlap);
            change             = std::max(change, std::abs(force - c.force));
            largest            = std::max(largest, force);
            c.force            = force;
          }
        if (change <= settings_.tolerance * largest)
          break;
        if (sweeps_ == settings_.max_sweeps)
          throw NumericalError(
              "multi-contact: the coupled contact forces did not converge in " +
              std::to_string(settings_.max_sweeps) + " sweeps (last change " +
              short_string(change) + " N, largest force " + short_string(largest) +
              " N): the coupled compliance is not positive definite there (disks softer than "
              "their pair laws allow, or kappa too large)");
      }
    ++generation_;
    // Contacts long gone are dropped once they outnumber the present ones.
    if (last_.size() > 4 * n + 64)
      for (auto it = last_.begin(); it != last_.end();)
        it = it->second.generation + 1 < generation_ ? last_.erase(it) : std::next(it);
    for (std::size_t k = 0; k < n; ++k)
      {
        Contact &c = contacts_[k];
        c.response = {};
        c.angular  = 0;
        if (!c.law || !(c.force > 0))
          continue;
        // dE/dtheta_c = -F_c sum_j F_j dC_cj/dtheta_c (envelope theorem:
        // dE/dC_cj = -F_c F_j / 2 for each of C_cj and C_jc).  A pair's
        // angle seen from either disk moves with the line of centres.
        double softening = c.self_softening * c.force;
        for (std::size_t m = coupling_start_[k]; m < coupling_start_[k + 1]; ++m)
          {
            const Coupling &coupling = couplings_[m];
            const double    other    = contacts_[coupling.other].force;
            c.angular -= c.force * coupling.derivative * other;
            softening += coupling.softening * coupling.compliance * other;
          }
        last_[key(c.i, c.j)]       = {c.force, c.pair_overlap, generation_};
        const ContactResponse pair = c.law->response(c.pair_overlap);
        // With softening the couplings depend on the overlap too (envelope
        // theorem): dE/d delta_c = F_c [1 - sum_p (h'/h)_p w_c^p], w_c^p
        // body p's part of delta_c - s_c.
        c.response.force     = c.force * (1 - softening);
        c.response.energy    = pair.energy + 0.5 * c.force * (c.overlap - c.pair_overlap);
        c.response.stiffness = pair.stiffness / (1 + c.self * pair.stiffness);
        if (!std::isfinite(c.response.energy) || !std::isfinite(c.response.stiffness) ||
            !std::isfinite(c.angular))
          throw NumericalError("multi-contact: contact " + std::to_string(c.i) + "-" +
                               std::to_string(c.j) + " at overlap " + short_string(c.overlap) +
                               " mm has a non-finite energy, stiffness or angular force (force " +
                               short_string(c.force) + " N, pair overlap " +
                               short_string(c.pair_overlap) + " mm)");
      }
  }
} // namespace softcrystal
