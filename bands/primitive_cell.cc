// The symmetry search of primitive_cell.h.
#include "bands/primitive_cell.h"

#include "common/errors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    // The core is the centre disk and its first shell (large disks at a,
    // small at a / sqrt(2)); candidates reach the patterned cell's vectors
    // (about a sqrt(2), shorter when compressed).  Core plus candidate stay
    // within 3 a of the centre: inside an 8-wide crystal.
    constexpr double core_radius      = 1.05; ///< in lattice constants
    constexpr double candidate_radius = 1.8;  ///< in lattice constants
    // A generic offset of the cell's window, so that no disk of a perfect
    // lattice sits on its edge.
    const Eigen::Vector2d window_offset(0.0137, 0.0291);

    double cross(const Eigen::Vector2d &u, const Eigen::Vector2d &v)
    {
      return u[0] * v[1] - u[1] * v[0];
    }

    /// The state seen from its centre disk: every disk's separation from
    /// it, the nearest image where periodic, computed once (the symmetry
    /// search asks for them candidates x core x disks times).
    class StateView
    {
    public:
      StateView(const Configuration &state, const int centre)
        : state_(state)
        , origin_(state.x[centre], state.y[centre])
      {
        for (std::size_t i = 0; i < state.x.size(); ++i)
          {
            double dx = state.x[i] - state.x[centre], dy = state.y[i] - state.y[centre];
            state.periodic.minimum_image(dx, dy);
            relative_.emplace_back(dx, dy);
          }
      }

      std::size_t size() const { return state_.x.size(); }
      int         species(std::size_t i) const { return state_.species[i]; }
      /// The centre disk's position [mm].
      const Eigen::Vector2d &origin() const { return origin_; }
      /// x_i - x_centre, the nearest image where periodic.
      const Eigen::Vector2d &relative(std::size_t i) const { return relative_[i]; }
      /// The distance from `point` (relative to the centre) to the nearest
      /// particle of `species`.
      double nearest(const Eigen::Vector2d &point, const int species) const
      {
        double best = INFINITY;
        for (std::size_t j = 0; j < size(); ++j)
          if (state_.species[j] == species)
            {
              Eigen::Vector2d d = relative(j) - point;
              state_.periodic.minimum_image(d[0], d[1]);
              best = std::min(best, d.norm());
            }
        return best;
      }

    private:
      const Configuration         &state_;
      Eigen::Vector2d              origin_;
      std::vector<Eigen::Vector2d> relative_;
    };

    int centre_disk(const Configuration &state)
    {
      double cx = 0, cy = 0;
      for (std::size_t i = 0; i < state.x.size(); ++i)
        {
          cx += state.x[i];
          cy += state.y[i];
        }
      cx /= double(state.x.size());
      cy /= double(state.x.size());
      int    best = -1;
      double dist = INFINITY;
      for (std::size_t i = 0; i < state.x.size(); ++i)
        if (state.species[i] == 0)
          {
            // A periodic crystal has no centre: any large disk will do.
            const double d =
                state.periodic.any() ? double(i) : std::hypot(state.x[i] - cx, state.y[i] - cy);
            if (d < dist)
              {
                dist = d;
                best = int(i);
              }
          }
      return best;
    }
  } // namespace

  FoundCell primitive_cell(const Configuration &state, const double a,
                           const SpeciesInertia &inertia, const CellSearch &search)
  {
    require_setting(search.tolerance, "symmetry tolerance",
                    search.tolerance > 0 && search.tolerance < 0.5, "(0, 0.5) lattice constants");
    FoundCell found;
    const int centre = centre_disk(state);
    if (centre < 0)
      {
        found.reason = "the state has no large disk";
        return found;
      }
    const StateView view(state, centre);
    const bool      periodic_both = state.periodic.x && state.periodic.y;

    std::vector<std::size_t> core;
    for (std::size_t i = 0; i < view.size(); ++i)
      if (periodic_both || view.relative(i).norm() <= core_radius * a)
        core.push_back(i);

    std::vector<Eigen::Vector2d> candidates;
    for (std::size_t j = 0; j < view.size(); ++j)
      if (view.species(j) == 0 && int(j) != centre &&
          view.relative(j).norm() <= candidate_radius * a)
        candidates.push_back(view.relative(j));
    if (state.periodic.x)
      candidates.emplace_back(state.periodic.lx, 0);
    if (state.periodic.y)
      candidates.emplace_back(0, state.periodic.ly);
    std::sort(candidates.begin(), candidates.end(),
              [](const auto &u, const auto &v) { return u.norm() < v.norm(); });

    const auto mismatch = [&](const Eigen::Vector2d &T) {
      double worst = 0;
      for (const std::size_t i : core)
        worst = std::max(worst, view.nearest(view.relative(i) + T, view.species(i)));
      return worst;
    };
    // The valid translations in order of length; when fewer than two
    // directions are valid (a finite crystal whose centre is not periodic,
    // mid-transformation), the thesis's rule: the nearest equivalent disks,
    // i.e. the two independent candidates that miss least.
    struct Candidate
    {
      Eigen::Vector2d T;
      double          miss;
    };
    std::vector<Candidate> measured;
    for (const Eigen::Vector2d &T : candidates)
      measured.push_back({T, mismatch(T)});
    const double allowed = search.tolerance * a;
    const auto   pick    = [&](const bool only_valid) {
      std::vector<Candidate> order = measured;
      if (!only_valid)
        std::stable_sort(order.begin(), order.end(),
                              [](const Candidate &u, const Candidate &v) { return u.miss < v.miss; });
      std::vector<Candidate> basis;
      for (const Candidate &c : order)
        {
          if (only_valid && c.miss > allowed)
            continue;
          if (!basis.empty() &&
              std::abs(cross(basis[0].T, c.T)) < 0.1 * basis[0].T.norm() * c.T.norm())
            continue; // parallel to t1: not a second direction
          basis.push_back(c);
          if (basis.size() == 2)
            break;
        }
      return basis;
    };
    std::vector<Candidate> basis = pick(true);
    found.periodic               = basis.size() == 2;
    if (!found.periodic)
      basis = pick(false);
    if (basis.size() < 2)
      {
        found.reason = "fewer than two independent translations between large disks near the "
                       "centre";
        return found;
      }
    // Short vectors first: the shorter of the two is t1.
    if (basis[1].T.norm() < basis[0].T.norm())
      std::swap(basis[0], basis[1]);
    Eigen::Vector2d t1 = basis[0].T, t2 = basis[1].T;
    const double    worst = std::max(basis[0].miss, basis[1].miss);
    found.mismatch        = worst / a;
    if (!found.periodic)
      {
        std::ostringstream why;
        why << "no two independent translations map the centre onto itself within "
            << search.tolerance << " a: the nearest equivalent disks (missing by " << worst / a
            << " a) give the cell";
        found.reason = why.str();
      }
    // A disk reached through m lattice steps may miss by |m1| + |m2| times
    // a vector's mismatch.
    const double tiling = std::max(allowed, worst);
    // One basis for one lattice, whatever order the candidates came in: t1
    // the vector closest in angle to +x, t2 the other with t1 x t2 > 0.
    {
      const auto angle = [](const Eigen::Vector2d &v) { return std::abs(std::atan2(v[1], v[0])); };
      std::array<Eigen::Vector2d, 4> options = {t1, Eigen::Vector2d(-t1), t2, Eigen::Vector2d(-t2)};
      int                            best    = 0;
      for (int i = 1; i < 4; ++i)
        if (angle(options[i]) < angle(options[best]) - 1e-9)
          best = i;
      const Eigen::Vector2d first = options[best], second = best < 2 ? t2 : t1;
      t1 = first;
      t2 = cross(first, second) > 0 ? second : Eigen::Vector2d(-second);
    }

    UnitCell cell;
    cell.lattice.col(0)           = t1;
    cell.lattice.col(1)           = t2;
    const Eigen::Matrix2d inverse = cell.lattice.inverse();
    // Periodic images too, so that every orbit of a periodic crystal shows
    // its copy inside the window.
    const int image_x = state.periodic.x ? 1 : 0, image_y = state.periodic.y ? 1 : 0;
    for (std::size_t i = 0; i < view.size(); ++i)
      for (int ix = -image_x; ix <= image_x; ++ix)
        for (int iy = -image_y; iy <= image_y; ++iy)
          {
            const Eigen::Vector2d r =
                view.relative(i) + Eigen::Vector2d(ix * state.periodic.lx, iy * state.periodic.ly);
            const Eigen::Vector2d f = inverse * r - window_offset;
            if (f[0] < -0.5 || f[0] >= 0.5 || f[1] < -0.5 || f[1] >= 0.5)
              continue;
            CellParticle particle;
            particle.position = view.origin() + r;
            particle.radius   = state.radius[i];
            particle.species  = state.species[i];
            particle.mass     = inertia.mass_of(particle.species, particle.radius);
            particle.inertia  = inertia.inertia_of(particle.species, particle.radius);
            cell.particles.push_back(particle);
          }

    // The cell must hold as many disks as its area does in the state: a
    // cut from vectors that are not the lattice's (a fallback mid-way
    // through a rearrangement) holds too few or too many, and its images
    // overlap.  The density is counted within 2 a of the centre (or over a
    // periodic crystal).
    {
      const double radius = 2 * a;
      long         nearby = 0;
      for (std::size_t i = 0; i < view.size(); ++i)
        nearby += view.relative(i).norm() <= radius ? 1 : 0;
      const double density  = periodic_both ? view.size() / (state.periodic.lx * state.periodic.ly)
                                            : nearby / (M_PI * radius * radius);
      const double expected = density * cell.area();
      if (std::abs(double(cell.particles.size()) - expected) > 0.25 * expected + 0.5)
        {
          found.reason = "a cell of " + std::to_string(cell.particles.size()) +
                         " disks where its area holds " + short_string(expected) +
                         " (its vectors are not the state's lattice)";
          found.periodic = false;
          return found;
        }
    }
    // Every core particle must be a lattice image of exactly one of the
    // cell's; a cell of a centre that is not periodic is the thesis's cut,
    // which only has to hold a disk of each species of the core.
    if (!found.periodic)
      {
        for (const std::size_t i : core)
          if (std::none_of(cell.particles.begin(), cell.particles.end(),
                           [&](const CellParticle &p) { return p.species == view.species(i); }))
            {
              found.reason +=
                  "; the cell holds no disk of species " + std::to_string(view.species(i));
              return found;
            }
        found.cell = cell;
        return found;
      }
    for (const std::size_t i : core)
      {
        int matches = 0;
        for (const CellParticle &particle : cell.particles)
          {
            if (particle.species != view.species(i))
              continue;
            const Eigen::Vector2d d        = view.relative(i) - (particle.position - view.origin());
            const Eigen::Vector2d m        = (inverse * d).array().round().matrix();
            Eigen::Vector2d       residual = d - cell.lattice * m;
            state.periodic.minimum_image(residual[0], residual[1]);
            if (residual.norm() <= tiling * std::max(1.0, m.cwiseAbs().sum()))
              ++matches;
          }
        if (matches != 1)
          {
            found.reason = "the cell's particles do not tile the centre (a core disk has " +
                           std::to_string(matches) + " images in it)";
            found.periodic = false;
            return found;
          }
      }
    found.cell = cell;
    return found;
  }
} // namespace softcrystal
