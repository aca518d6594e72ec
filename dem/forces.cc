// The contact force pass (see forces.h).
#include "forces.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  ForceField::ForceField(LawSet laws, const ForceSettings &settings,
                         const Particles &particles)
    : laws_(std::move(laws))
    , settings_(settings)
  {
    if (!(settings.friction >= 0) || !(settings.tangential_ratio >= 0) ||
        !(settings.damping_ratio >= 0) || !(settings.background_damping >= 0))
      throw InputError("DEM", "friction, tangential ratio and damping", ">= 0");
    wall_history.assign(particles.size(), {0, 0, 0, 0});
    omega2_.assign(particles.size(), 0);
    stiffness_.assign(particles.size(), 0);
  }

  namespace
  {
    ContactResponse as_response(const ForceAndStiffness &fs) { return {0, fs.force, fs.stiffness}; }
  } // namespace

  double critical_time_step(const double omega, const double damping_ratio)
  {
    if (!(omega > 0))
      return INFINITY;
    return 2 / omega * (std::sqrt(1 + damping_ratio * damping_ratio) - damping_ratio);
  }

  ForceSummary ForceField::compute(Particles &particles, NeighbourList &list,
                                   const WallSet &walls, const double dt,
                                   const bool measure)
  {
    const bool friction = settings_.friction > 0 && settings_.tangential_ratio > 0;
    if (friction)
      return measure ? compute_impl<true, true>(particles, list, walls, dt)
                     : compute_impl<true, false>(particles, list, walls, dt);
    return measure ? compute_impl<false, true>(particles, list, walls, dt)
                   : compute_impl<false, false>(particles, list, walls, dt);
  }

  template <bool friction, bool measure>
  ForceSummary ForceField::compute_impl(Particles &p, NeighbourList &list,
                                        const WallSet &walls, const double dt)
  {
    ForceSummary s;
    const int    n      = static_cast<int>(p.size());
    double *const fx    = p.fx.data();
    double *const fy    = p.fy.data();
    double *const tq    = p.torque.data();
    const double *const x  = p.x.data();
    const double *const y  = p.y.data();
    const double *const vx = p.vx.data();
    const double *const vy = p.vy.data();
    const double *const w  = p.omega.data();
    const double *const R  = p.radius.data();
    const double *const im = p.inv_mass.data();
    const double *const rim = p.root_inv_mass.data();
    double *const       ks  = stiffness_.data();
    const int *const    sp = p.species.data();
    double *const       om2 = omega2_.data();
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    if (friction)
      std::fill(p.torque.begin(), p.torque.end(), 0.0);
    std::fill(omega2_.begin(), omega2_.end(), 0.0);
    std::fill(stiffness_.begin(), stiffness_.end(), 0.0);

    const double zeta  = settings_.damping_ratio;
    const double mu    = settings_.friction;
    const double ratio = settings_.tangential_ratio;
    double       damping_power = 0, slip = 0, worst = 0, normal_sum = 0;
    long         contacts = 0;
    const int   *first   = list.first.data();
    const int   *partner = list.partner.data();
    double      *hist    = list.history.data();

    for (int i = 0; i < n; ++i)
      {
        const double xi = x[i], yi = y[i], Ri = R[i];
        const int    si = sp[i];
        double       fxi = 0, fyi = 0, ti = 0;
        for (int k = first[i]; k < first[i + 1]; ++k)
          {
            const int    j  = partner[k];
            const double dx = xi - x[j], dy = yi - y[j];
            const double reach = Ri + R[j];
            const double dist2 = dx * dx + dy * dy;
            if (dist2 >= reach * reach)
              {
                if (friction)
                  hist[k] = 0;
                if (measure)
                  {
                    // Anticipated stiffness of listed pairs (within the
                    // skin): the minimiser's masses must not be caught out
                    // by a contact that forms during an increment.
                    const double k1 = laws_.laws[laws_.pair_law[si][sp[j]]].onset_stiffness();
                    ks[i] += k1;
                    ks[j] += k1;
                  }
                // A pair about to touch within two steps sets the time step
                // already: a stiff contact must not open with a step that
                // is too long for it (hard disks pairing up during a snap).
                // gap ~ (dist^2 - reach^2) / (2 reach), approach ~ -(dv.d) / reach:
                // no square root on this path, which most pairs take.
                const double approach = -((vx[i] - vx[j]) * dx + (vy[i] - vy[j]) * dy);
                if (approach > 0 && 4 * dt * approach > dist2 - reach * reach)
                  {
                    const double k1 = laws_.laws[laws_.pair_law[si][sp[j]]].onset_stiffness();
                    const double cross = rim[i] * rim[j];
                    om2[i] += k1 * (im[i] + cross);
                    om2[j] += k1 * (im[j] + cross);
                  }
                continue;
              }
            const double dist    = std::sqrt(dist2);
            const double overlap = reach - dist;
            const double nx = dx / dist, ny = dy / dist;
            const int    sj = sp[j];
            const PowerLawContact &law = laws_.laws[laws_.pair_law[si][sj]];
            const ContactResponse elastic =
              measure ? law.response(overlap) : as_response(law.force_and_stiffness(overlap));
            double fn = elastic.force;
            const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j];
            if (zeta > 0)
              {
                const double rate   = -(dvx * nx + dvy * ny);
                const double m_eff  = 1 / (im[i] + im[j]);
                double       f_damp = 2 * zeta * std::sqrt(elastic.stiffness * m_eff) * rate;
                if (fn + f_damp < 0)
                  f_damp = -fn; // no attraction
                fn += f_damp;
                damping_power += f_damp * rate;
              }
            double fxk = fn * nx, fyk = fn * ny, ft = 0;
            if (friction)
              {
                const double tx = -ny, ty = nx;
                const double ai = Ri - 0.5 * overlap, aj = R[j] - 0.5 * overlap;
                const double vt = dvx * tx + dvy * ty - (ai * w[i] + aj * w[j]);
                const double kt = ratio * elastic.stiffness;
                hist[k] = coulomb_spring(hist[k], vt * dt, kt, mu * fn / kt, slip);
                const double spring = hist[k];
                ft      = -kt * spring;
                fxk += ft * tx;
                fyk += ft * ty;
                ti += -ai * ft;
                tq[j] += -aj * ft;
                if (measure)
                  s.elastic_energy += 0.5 * kt * spring * spring;
              }
            fxi += fxk;
            fyi += fyk;
            fx[j] -= fxk;
            fy[j] -= fyk;
            const double cross = rim[i] * rim[j];
            om2[i] += elastic.stiffness * (im[i] + cross);
            om2[j] += elastic.stiffness * (im[j] + cross);
            ks[i] += elastic.stiffness;
            ks[j] += elastic.stiffness;
            normal_sum += fn;
            ++contacts;
            const double ratio_overlap = overlap / std::min(Ri, R[j]);
            if (ratio_overlap > worst)
              {
                worst       = ratio_overlap;
                s.worst_i   = i;
                s.worst_j   = j;
              }
            if (measure)
              {
                s.elastic_energy += elastic.energy;
                s.stress_sum[0] += dx * fxk;
                s.stress_sum[1] += dy * fyk;
                s.stress_sum[2] += dx * fyk;
              }
          }
        fx[i] += fxi;
        fy[i] += fyi;
        if (friction)
          tq[i] += ti;
      }

    // Walls.
    for (int wi = 0; wi < 4; ++wi)
      {
        const Wall &wall = walls.walls[wi];
        double      wfx = 0, wfy = 0;
        for (int i = 0; i < n; ++i)
          {
            const double dist    = (x[i] - wall.px) * wall.nx + (y[i] - wall.py) * wall.ny;
            const double overlap = R[i] - dist;
            if (overlap <= 0)
              {
                if (friction)
                  wall_history[i][wi] = 0;
                const double approach = -((vx[i] - wall.vx) * wall.nx + (vy[i] - wall.vy) * wall.ny);
                if (approach * 2 * dt > -overlap)
                  om2[i] += laws_.laws[laws_.wall_law[sp[i]]].onset_stiffness() * im[i];
                continue;
              }
            const PowerLawContact  &law     = laws_.laws[laws_.wall_law[sp[i]]];
            const ContactResponse elastic =
              measure ? law.response(overlap) : as_response(law.force_and_stiffness(overlap));
            double fn = elastic.force;
            const double dvx = vx[i] - wall.vx, dvy = vy[i] - wall.vy;
            if (zeta > 0)
              {
                const double rate   = -(dvx * wall.nx + dvy * wall.ny);
                double       f_damp = 2 * zeta * std::sqrt(elastic.stiffness / im[i]) * rate;
                if (fn + f_damp < 0)
                  f_damp = -fn;
                fn += f_damp;
                damping_power += f_damp * rate;
              }
            double fxk = fn * wall.nx, fyk = fn * wall.ny;
            const double a = dist;
            if (friction)
              {
                const double tx = -wall.ny, ty = wall.nx;
                const double vt = dvx * tx + dvy * ty - a * w[i];
                const double kt = ratio * elastic.stiffness;
                wall_history[i][wi] =
                  coulomb_spring(wall_history[i][wi], vt * dt, kt, mu * fn / kt, slip);
                const double spring = wall_history[i][wi];
                const double ft = -kt * spring;
                fxk += ft * tx;
                fyk += ft * ty;
                tq[i] += -a * ft;
                if (measure)
                  s.elastic_energy += 0.5 * kt * spring * spring;
              }
            fx[i] += fxk;
            fy[i] += fyk;
            wfx -= fxk;
            wfy -= fyk;
            om2[i] += elastic.stiffness * im[i];
            ks[i] += elastic.stiffness;
            normal_sum += fn;
            ++contacts;
            const double ratio_overlap = overlap / R[i];
            if (ratio_overlap > worst)
              {
                worst     = ratio_overlap;
                s.worst_i = i;
                s.worst_j = -1 - wi;
              }
            if (measure)
              {
                s.elastic_energy += elastic.energy;
                // Branch from the centre to the contact on the wall: -a n.
                s.stress_sum[0] += a * wall.nx * fxk;
                s.stress_sum[1] += a * wall.ny * fyk;
                s.stress_sum[2] += a * wall.nx * fyk;
              }
          }
        s.wall_force_x[wi] = wfx;
        s.wall_force_y[wi] = wfy;
      }

    const double c = settings_.background_damping;
    if (c > 0)
      for (int i = 0; i < n; ++i)
        {
          const double m = p.mass[i];
          fx[i] -= m * c * vx[i];
          fy[i] -= m * c * vy[i];
          damping_power += m * c * (vx[i] * vx[i] + vy[i] * vy[i]);
        }

    if (settings_.gravity_x != 0 || settings_.gravity_y != 0)
      for (int i = 0; i < n; ++i)
        {
          const double m = p.mass[i];
          fx[i] += m * settings_.gravity_x;
          fy[i] += m * settings_.gravity_y;
          s.body_power += m * (settings_.gravity_x * vx[i] + settings_.gravity_y * vy[i]);
        }

    double max_omega2 = 0;
    for (int i = 0; i < n; ++i)
      max_omega2 = std::max(max_omega2, om2[i]);
    s.max_omega           = std::sqrt(max_omega2);
    s.damping_power       = damping_power;
    s.slip_dissipation    = slip;
    s.worst_overlap_ratio = worst;
    s.contacts            = contacts;
    s.normal_force_sum    = normal_sum;
    return s;
  }
} // namespace softcrystal
