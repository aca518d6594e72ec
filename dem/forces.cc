// The contact force pass (see forces.h): one visitor of the contact walk
// (contact_walk.h); pairs and walls share the per-contact kernel
// (contact_kernels.h) and differ only in their geometry (branch lengths,
// effective mass, what takes the reaction).
#include "dem/forces.h"

#include "dem/contact_kernels.h"
#include "dem/contact_walk.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  ForceField::ForceField(LawSet laws, const ForceSettings &settings, const Particles &particles)
    : laws_(std::move(laws))
    , settings_(settings)
  {
    if (!(settings.friction >= 0) || !(settings.tangential_ratio >= 0) ||
        !(settings.damping_ratio >= 0) || !(settings.background_damping >= 0))
      throw InputError("DEM", "friction, tangential ratio and damping", ">= 0");
    omega2_.assign(particles.size(), 0);
    stiffness_.assign(particles.size(), 0);
    if (laws_.multi_contact.enabled)
      coupled_ = std::make_unique<MultiContactSolver>(laws_.multi_contact);
  }

  double critical_time_step(const double omega, const double damping_ratio)
  {
    if (!(omega > 0))
      return INFINITY;
    return 2 / omega * (std::sqrt(1 + damping_ratio * damping_ratio) - damping_ratio);
  }

  namespace
  {
    /// Hands every candidate contact of the walk to the multi-contact
    /// solve, in the walk's order (the force pass reads them back so).
    class GatherPass
    {
    public:
      GatherPass(const Particles &p, const Domain &walls, const LawSet &laws,
                 MultiContactSolver &solver)
        : p_(p)
        , walls_(walls)
        , laws_(laws)
        , solver_(solver)
        , sight_(solver.settings().sight())
      {
      }
      void begin_particle(int) {}
      void end_particle(int) {}
      void begin_wall(int) {}
      void end_wall(int) {}
      // Every listed pair is a candidate (beyond reach, watched: its disks'
      // bulge may close it), and so is every particle within sight of a
      // wall.
      void pair(const PairCandidate &c)
      {
        // The contact point seen from i: towards j, along -n.
        solver_.add(c.i, c.j, c.reach - std::sqrt(c.dist2), std::atan2(-c.dy, -c.dx),
                    &laws_.pair(p_.species[c.i], p_.species[c.j]));
      }
      void wall(const WallCandidate &c)
      {
        if (!(c.overlap > -sight_) && !solver_.closed_beyond_reach(c.i, -1 - c.wall))
          {
            solver_.add(c.i, -1 - c.wall, -INFINITY, 0, nullptr);
            return;
          }
        const Wall &wall = walls_.walls[c.wall];
        solver_.add(c.i, -1 - c.wall, c.overlap, std::atan2(-wall.ny, -wall.nx),
                    &laws_.wall(p_.species[c.i]));
      }

    private:
      const Particles    &p_;
      const Domain       &walls_;
      const LawSet       &laws_;
      MultiContactSolver &solver_;
      const double        sight_;
    };

    /// One force pass: forces and torques, the frequency bound, the
    /// per-particle stiffness and, when measuring, energy and stress.
    /// `coupled`: the elastic forces come from the multi-contact solve.
    template <bool friction, bool measure, bool coupled>
    class ForcePass
    {
    public:
      ForcePass(Particles &p, NeighbourList &list, const Domain &walls, const LawSet &laws,
                const ForceSettings &settings, std::vector<double> &wall_history, double *omega2,
                double *stiffness, const double dt, const MultiContactSolver *solver)
        : p_(p)
        , walls_(walls)
        , laws_(laws)
        , kernel_{settings.damping_ratio, settings.friction, settings.tangential_ratio, dt}
        , pair_history_(list.history.data())
        , wall_history_(wall_history.data())
        , wall_count_(static_cast<int>(walls.walls.size()))
        , virial_(walls.driven < 0)
        , omega2_(omega2)
        , stiffness_(stiffness)
        , solver_(solver)
      {
        summary.wall_force_x.assign(walls.walls.size(), 0.0);
        summary.wall_force_y.assign(walls.walls.size(), 0.0);
      }

      void begin_particle(int) { fxi_ = fyi_ = ti_ = 0; }

      void end_particle(const int i)
      {
        p_.fx[i] += fxi_;
        p_.fy[i] += fyi_;
        if (friction)
          p_.torque[i] += ti_;
      }

      /// The stiffness candidate k sets the time step with: with the
      /// multi-contact model, the solver's bound of its coupled stiffness.
      double time_step_stiffness(const ContactResponse &elastic, const std::size_t k) const
      {
        if constexpr (coupled)
          return solver_->time_step_stiffness(k);
        return elastic.stiffness;
      }

      // Inlined into the walk: it is the hot loop, and gcc stops inlining it
      // on its own once the walk has a second (periodic) instantiation.
      [[gnu::always_inline]] void pair(const PairCandidate &c)
      {
        ContactResponse   elastic;
        const std::size_t k = coupled ? next_++ : 0; // the solver's candidate
        if constexpr (coupled)
          {
            // Pressed by the model (perhaps closed by the others' loads
            // across a gap), or apart (perhaps opened by them although
            // the disks overlap).
            elastic = solver_->response(k);
            if (!(elastic.force > 0))
              {
                pair_apart(c);
                return;
              }
            coupling_forces(c, solver_->angular(k));
          }
        else if (!c.touching())
          {
            pair_apart(c);
            return;
          }
        const int     i = c.i, j = c.j;
        const double  dist    = std::sqrt(c.dist2);
        const double  overlap = c.reach - dist;
        ContactMotion motion;
        motion.nx       = c.dx / dist;
        motion.ny       = c.dy / dist;
        motion.dvx      = p_.vx[i] - p_.vx[j];
        motion.dvy      = p_.vy[i] - p_.vy[j];
        const double ai = p_.radius[i] - 0.5 * overlap, aj = p_.radius[j] - 0.5 * overlap;
        if (friction)
          motion.spin = ai * p_.omega[i] + aj * p_.omega[j];
        if constexpr (!coupled)
          elastic = response(law_of(c), overlap);
        const ContactForce f = kernel_.force<friction, measure, false>(
            elastic, motion, p_.inv_mass[i] + p_.inv_mass[j], pair_history_[c.slot],
            summary.damping_power, summary.slip_dissipation, summary.elastic_energy);
        fxi_ += f.fx;
        fyi_ += f.fy;
        p_.fx[j] -= f.fx;
        p_.fy[j] -= f.fy;
        if (friction)
          {
            ti_ += -ai * f.tangential;
            p_.torque[j] += -aj * f.tangential;
          }
        const double cross    = p_.root_inv_mass[i] * p_.root_inv_mass[j];
        const double for_step = time_step_stiffness(elastic, k);
        omega2_[i] += for_step * (p_.inv_mass[i] + cross);
        omega2_[j] += for_step * (p_.inv_mass[j] + cross);
        stiffness_[i] += elastic.stiffness;
        stiffness_[j] += elastic.stiffness;
        count(f.normal, overlap / std::min(p_.radius[i], p_.radius[j]), i, j);
        if (measure)
          summary.elastic_energy += elastic.energy;
        if (measure || virial_)
          {
            summary.stress_sum[0] += c.dx * f.fx;
            summary.stress_sum[1] += c.dy * f.fy;
            summary.stress_sum[2] += c.dx * f.fy;
          }
      }

      void begin_wall(int) { wall_fx_ = wall_fy_ = 0; }

      void end_wall(const int w)
      {
        summary.wall_force_x[w] = wall_fx_;
        summary.wall_force_y[w] = wall_fy_;
      }

      void wall(const WallCandidate &c)
      {
        const int     i      = c.i;
        const Wall   &wall   = walls_.walls[c.wall];
        const auto   &law    = laws_.wall(p_.species[i]);
        double       &spring = wall_history_[i * wall_count_ + c.wall];
        ContactMotion motion;
        motion.nx  = wall.nx;
        motion.ny  = wall.ny;
        motion.dvx = p_.vx[i] - wall.vx;
        motion.dvy = p_.vy[i] - wall.vy;
        ContactResponse   elastic;
        bool              pressed = c.touching();
        const std::size_t k       = coupled ? next_++ : 0; // the solver's candidate
        if constexpr (coupled)
          {
            elastic = solver_->response(k);
            pressed = elastic.force > 0;
          }
        if (!pressed)
          {
            if (friction)
              spring = 0;
            // A wall about to touch within two steps sets the time step.
            const double approach = -(motion.dvx * wall.nx + motion.dvy * wall.ny);
            if (approach * 2 * kernel_.dt > -c.overlap)
              omega2_[i] += law.onset_stiffness() * p_.inv_mass[i];
            return;
          }
        const double a = c.dist; // branch: centre to the wall surface
        if (friction)
          motion.spin = a * p_.omega[i];
        if constexpr (!coupled)
          elastic = response(law, c.overlap);
        const ContactForce f = kernel_.force<friction, measure, true>(
            elastic, motion, p_.inv_mass[i], spring, summary.damping_power,
            summary.slip_dissipation, summary.elastic_energy);
        p_.fx[i] += f.fx;
        p_.fy[i] += f.fy;
        wall_fx_ -= f.fx;
        wall_fy_ -= f.fy;
        if (friction)
          p_.torque[i] += -a * f.tangential;
        omega2_[i] += time_step_stiffness(elastic, k) * p_.inv_mass[i];
        stiffness_[i] += elastic.stiffness;
        count(f.normal, c.overlap / p_.radius[i], i, -1 - c.wall);
        if (measure)
          summary.elastic_energy += elastic.energy;
        // Branch from the centre to the contact on the wall: -a n.
        if (measure || virial_)
          {
            summary.stress_sum[0] += a * wall.nx * f.fx;
            summary.stress_sum[1] += a * wall.ny * f.fy;
            summary.stress_sum[2] += a * wall.nx * f.fy;
          }
      }

      ForceSummary summary;

    private:
      /// -dE/dtheta grad(theta) on both particles of a pair, theta the
      /// direction from i to j: grad_j theta = (dy, -dx) / r^2 = -grad_i theta.
      void coupling_forces(const PairCandidate &c, const double angular)
      {
        if (angular == 0)
          return;
        const double scale = angular / c.dist2;
        const double fx = scale * c.dy, fy = -scale * c.dx; // on i
        fxi_ += fx;
        fyi_ += fy;
        p_.fx[c.j] -= fx;
        p_.fy[c.j] -= fy;
        if (measure || virial_)
          {
            summary.stress_sum[0] += c.dx * fx;
            summary.stress_sum[1] += c.dy * fy;
            summary.stress_sum[2] += c.dx * fy;
          }
      }

      static ContactResponse response(const LawSet::Law &law, const double overlap)
      {
        if (measure)
          return law.response(overlap);
        const ForceAndStiffness fs = law.force_and_stiffness(overlap);
        return {0, fs.force, fs.stiffness};
      }

      /// A listed pair not (yet) touching.
      /// Looked up only where it is used: most listed pairs do not touch.
      const LawSet::Law &law_of(const PairCandidate &c) const
      {
        return laws_.pair(p_.species[c.i], p_.species[c.j]);
      }

      void pair_apart(const PairCandidate &c)
      {
        const int i = c.i, j = c.j;
        if (friction)
          pair_history_[c.slot] = 0;
        if (measure)
          {
            const double onset = law_of(c).onset_stiffness();
            // Anticipated stiffness of listed pairs (within the skin): the
            // minimiser's masses must not be caught out by a contact that
            // forms during an increment.
            stiffness_[i] += onset;
            stiffness_[j] += onset;
          }
        // A pair about to touch within two steps sets the time step already:
        // a stiff contact must not open with a step that is too long for it
        // (hard disks pairing up during a snap).  gap ~ (dist^2 - reach^2) /
        // (2 reach), approach ~ -(dv.d) / reach: no square root on this path,
        // which most pairs take.
        const double approach = -((p_.vx[i] - p_.vx[j]) * c.dx + (p_.vy[i] - p_.vy[j]) * c.dy);
        if (approach > 0 && 4 * kernel_.dt * approach > c.dist2 - c.reach * c.reach)
          {
            const double onset = law_of(c).onset_stiffness();
            const double cross = p_.root_inv_mass[i] * p_.root_inv_mass[j];
            omega2_[i] += onset * (p_.inv_mass[i] + cross);
            omega2_[j] += onset * (p_.inv_mass[j] + cross);
          }
      }

      void count(const double normal_force, const double overlap_ratio, const int i, const int j)
      {
        summary.normal_force_sum += normal_force;
        ++summary.contacts;
        if (overlap_ratio > summary.worst_overlap_ratio)
          {
            summary.worst_overlap_ratio = overlap_ratio;
            summary.worst_i             = i;
            summary.worst_j             = j;
          }
      }

      Particles          &p_;
      const Domain       &walls_;
      const LawSet       &laws_;
      const ContactKernel kernel_;
      double *const       pair_history_;
      double *const       wall_history_;
      const int           wall_count_;
      /// The stress sum in every pass, not only when measuring: a loaded
      /// periodic height works against it (DemSystem's power).
      const bool                virial_;
      double *const             omega2_;
      double *const             stiffness_;
      const MultiContactSolver *solver_;   ///< coupled only
      std::size_t               next_ = 0; ///< the next candidate's index in it
      double                    fxi_ = 0, fyi_ = 0, ti_ = 0, wall_fx_ = 0, wall_fy_ = 0;
    };
  } // namespace

  ForceSummary ForceField::compute(Particles &particles, NeighbourList &list, const Domain &walls,
                                   const double dt, const bool measure)
  {
    const bool friction = settings_.friction > 0 && settings_.tangential_ratio > 0;
    if (coupled_)
      {
        GatherPass gather(particles, walls, laws_, *coupled_);
        coupled_->begin();
        visit_contacts(particles, list, walls, gather);
        coupled_->solve(particles.species, dt > 0);
        if (friction)
          return measure ? compute_impl<true, true, true>(particles, list, walls, dt)
                         : compute_impl<true, false, true>(particles, list, walls, dt);
        return measure ? compute_impl<false, true, true>(particles, list, walls, dt)
                       : compute_impl<false, false, true>(particles, list, walls, dt);
      }
    if (friction)
      return measure ? compute_impl<true, true, false>(particles, list, walls, dt)
                     : compute_impl<true, false, false>(particles, list, walls, dt);
    return measure ? compute_impl<false, true, false>(particles, list, walls, dt)
                   : compute_impl<false, false, false>(particles, list, walls, dt);
  }

  template <bool friction, bool measure, bool coupled>
  ForceSummary ForceField::compute_impl(Particles &p, NeighbourList &list, const Domain &walls,
                                        const double dt)
  {
    const std::size_t n = p.size();
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    if (friction)
      std::fill(p.torque.begin(), p.torque.end(), 0.0);
    std::fill(omega2_.begin(), omega2_.end(), 0.0);
    std::fill(stiffness_.begin(), stiffness_.end(), 0.0);
    wall_history.resize(n * walls.walls.size(), 0.0);

    ForcePass<friction, measure, coupled> pass(p, list, walls, laws_, settings_, wall_history,
                                               omega2_.data(), stiffness_.data(), dt,
                                               coupled_.get());
    visit_contacts(p, list, walls, pass);
    ForceSummary &s = pass.summary;

    // Body forces: background damping and gravity (tests).
    const double c = settings_.background_damping;
    if (c > 0)
      for (std::size_t i = 0; i < n; ++i)
        {
          const double m = p.mass[i];
          p.fx[i] -= m * c * p.vx[i];
          p.fy[i] -= m * c * p.vy[i];
          s.damping_power += m * c * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
        }
    if (settings_.gravity_x != 0 || settings_.gravity_y != 0)
      for (std::size_t i = 0; i < n; ++i)
        {
          const double m = p.mass[i];
          p.fx[i] += m * settings_.gravity_x;
          p.fy[i] += m * settings_.gravity_y;
          s.body_power += m * (settings_.gravity_x * p.vx[i] + settings_.gravity_y * p.vy[i]);
        }

    double max_omega2 = 0;
    for (std::size_t i = 0; i < n; ++i)
      max_omega2 = std::max(max_omega2, omega2_[i]);
    s.max_omega = std::sqrt(max_omega2);
    return std::move(pass.summary); // its wall vectors moved, not copied
  }
} // namespace softcrystal
