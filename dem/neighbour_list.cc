// Cell-list construction of the Verlet list (see neighbour_list.h).
#include "neighbour_list.h"

#include "common/errors.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  NeighbourList::NeighbourList(const double skin)
    : skin_(skin)
  {
    if (!(skin > 0))
      throw InputError("neighbour list", "skin = " + short_string(skin), "> 0 mm");
  }

  bool NeighbourList::needs_rebuild(const Particles &p) const
  {
    if (x0_.size() != p.size())
      return true;
    const double limit = 0.25 * skin_ * skin_; // (skin/2)^2
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        const double dx = p.x[i] - x0_[i], dy = p.y[i] - y0_[i];
        if (dx * dx + dy * dy > limit)
          return true;
      }
    return false;
  }

  void NeighbourList::build(const Particles &p)
  {
    const int n = static_cast<int>(p.size());
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]))
        throw NumericalError("particle " + std::to_string(i) +
                             " has a non-finite position (the run blew up)");
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300, rmax = 0;
    for (int i = 0; i < n; ++i)
      {
        xmin = std::min(xmin, p.x[i]);
        xmax = std::max(xmax, p.x[i]);
        ymin = std::min(ymin, p.y[i]);
        ymax = std::max(ymax, p.y[i]);
        rmax = std::max(rmax, p.radius[i]);
      }
    const double cell = 2 * rmax + skin_;
    const int    cx   = std::max(1, static_cast<int>((xmax - xmin) / cell) + 1);
    const int    cy   = std::max(1, static_cast<int>((ymax - ymin) / cell) + 1);
    // Counting sort of particles into cells.
    std::vector<int> cell_of(n), cell_start(static_cast<std::size_t>(cx) * cy + 1, 0),
      order(n);
    for (int i = 0; i < n; ++i)
      {
        const int ix = std::min(cx - 1, static_cast<int>((p.x[i] - xmin) / cell));
        const int iy = std::min(cy - 1, static_cast<int>((p.y[i] - ymin) / cell));
        cell_of[i]   = iy * cx + ix;
        ++cell_start[cell_of[i] + 1];
      }
    for (std::size_t c = 1; c < cell_start.size(); ++c)
      cell_start[c] += cell_start[c - 1];
    {
      std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
      for (int i = 0; i < n; ++i)
        order[fill[cell_of[i]]++] = i;
    }

    std::vector<std::vector<int>> rows(n);
    for (int i = 0; i < n; ++i)
      {
        const int ix = cell_of[i] % cx, iy = cell_of[i] / cx;
        for (int jy = std::max(0, iy - 1); jy <= std::min(cy - 1, iy + 1); ++jy)
          for (int jx = std::max(0, ix - 1); jx <= std::min(cx - 1, ix + 1); ++jx)
            {
              const int c = jy * cx + jx;
              for (int k = cell_start[c]; k < cell_start[c + 1]; ++k)
                {
                  const int j = order[k];
                  if (j <= i)
                    continue;
                  const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
                  const double reach = p.radius[i] + p.radius[j] + skin_;
                  if (dx * dx + dy * dy < reach * reach)
                    rows[i].push_back(j);
                }
            }
        std::sort(rows[i].begin(), rows[i].end());
      }

    std::vector<int>    new_first(n + 1, 0), new_partner;
    std::vector<double> new_history;
    for (int i = 0; i < n; ++i)
      {
        new_first[i] = static_cast<int>(new_partner.size());
        const bool had_row = static_cast<int>(first.size()) == n + 1;
        int        k       = had_row ? first[i] : 0;
        const int  end     = had_row ? first[i + 1] : 0;
        for (const int j : rows[i])
          {
            // Both rows are sorted: merge to carry the history over.
            while (k < end && partner[k] < j)
              ++k;
            new_partner.push_back(j);
            new_history.push_back(k < end && partner[k] == j ? history[k] : 0.0);
          }
      }
    new_first[n] = static_cast<int>(new_partner.size());
    first.swap(new_first);
    partner.swap(new_partner);
    history.swap(new_history);
    x0_ = p.x;
    y0_ = p.y;
    ++builds_;
  }
} // namespace softcrystal
