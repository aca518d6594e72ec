// The walk over the contacts of a crystal, written once for every pass that
// needs it (the DEM's forces, the minimiser's energy and gradient through
// them, and any law that needs the contacts of a particle first).
//
// It yields each candidate contact exactly once:
//   a pair i < j of the neighbour list:   d = x_i - x_j [mm] (its minimum image in a
//                                         periodic domain), |d|^2, reach R_i + R_j,
//                                         touching when |d|^2 < reach^2;
//   a particle i against a wall w:        dist = (x_i - p_w).n_w [mm], overlap R_i - dist,
//                                         touching when overlap > 0;
// with hooks around each particle's pairs (a visitor may sum a particle's
// share locally and add it once) and around each wall's particles.  The
// order is fixed (particles by index, each with its listed partners; then
// the walls in their order, each over all particles), so a pass gives the
// same bits on every run.  The visitor decides what a contact does; the walk
// knows no law.
//
// A Visitor has: begin_particle(i), pair(const PairCandidate &),
// end_particle(i), begin_wall(w), wall(const WallCandidate &), end_wall(w).
#pragma once

#include "dem/neighbour_list.h"
#include "dem/particles.h"

namespace softcrystal
{
  /// A listed pair i < j; slot indexes its per-pair history in the list.
  struct PairCandidate
  {
    int    i, j, slot;
    double dx, dy; ///< x_i - x_j [mm]
    double dist2;  ///< |x_i - x_j|^2 [mm^2]
    double reach;  ///< R_i + R_j [mm]
    bool   touching() const { return dist2 < reach * reach; }
  };

  /// Particle i against wall `wall` (its index in the wall list).
  struct WallCandidate
  {
    int    i, wall;
    double dist;    ///< centre to the wall's plane, along its normal [mm]
    double overlap; ///< R_i - dist [mm]
    bool   touching() const { return overlap > 0; }
  };

  namespace detail
  {
    /// The pairs of the walk; `periodic` a template argument so that a
    /// walled domain's inner loop carries no minimum-image test.
    template <bool periodic, class Visitor>
    void visit_pairs(const Particles &particles, const NeighbourList &list, const PeriodicBox &box,
                     Visitor &visitor)
    {
      const int           n       = static_cast<int>(particles.size());
      const double *const x       = particles.x.data();
      const double *const y       = particles.y.data();
      const double *const radius  = particles.radius.data();
      const int *const    first   = list.first.data();
      const int *const    partner = list.partner.data();
      for (int i = 0; i < n; ++i)
        {
          visitor.begin_particle(i);
          const double xi = x[i], yi = y[i], ri = radius[i];
          for (int slot = first[i]; slot < first[i + 1]; ++slot)
            {
              const int j  = partner[slot];
              double    dx = xi - x[j], dy = yi - y[j];
              if constexpr (periodic)
                box.minimum_image(dx, dy);
              visitor.pair(PairCandidate{i, j, slot, dx, dy, dx * dx + dy * dy, ri + radius[j]});
            }
          visitor.end_particle(i);
        }
    }
  } // namespace detail

  template <class Visitor>
  void visit_contacts(const Particles &particles, const NeighbourList &list, const Domain &domain,
                      Visitor &visitor)
  {
    if (domain.periodic.any())
      detail::visit_pairs<true>(particles, list, domain.periodic, visitor);
    else
      detail::visit_pairs<false>(particles, list, domain.periodic, visitor);
    const int           n          = static_cast<int>(particles.size());
    const double *const x          = particles.x.data();
    const double *const y          = particles.y.data();
    const double *const radius     = particles.radius.data();
    const int           wall_count = static_cast<int>(domain.walls.size());
    for (int w = 0; w < wall_count; ++w)
      {
        const Wall &wall = domain.walls[w];
        visitor.begin_wall(w);
        for (int i = 0; i < n; ++i)
          {
            const double dist = (x[i] - wall.px) * wall.nx + (y[i] - wall.py) * wall.ny;
            visitor.wall(WallCandidate{i, w, dist, radius[i] - dist});
          }
        visitor.end_wall(w);
      }
  }
} // namespace softcrystal
