// Cell-list construction of the Verlet list (see neighbour_list.h).
#include "dem/neighbour_list.h"

#include "dem/cell_grid.h"
#include "common/errors.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  NeighbourList::NeighbourList(const double skin, const double reach)
    : skin_(skin)
    , reach_(reach)
  {
    if (!(skin > 0))
      throw InputError("neighbour list", "skin = " + short_string(skin), "> 0 mm");
    if (!(reach >= 0))
      throw InputError("neighbour list", "reach = " + short_string(reach), ">= 0 mm");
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

  void NeighbourList::build(const Particles &p, const PeriodicBox &periodic)
  {
    const int n = static_cast<int>(p.size());
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]))
        throw NumericalError("particle " + std::to_string(i) +
                             " has a non-finite position (the run blew up)");
    std::vector<std::vector<int>> rows(n);
    for_each_close_pair(
        p.x, p.y, p.radius, skin_ + reach_,
        [&rows](int i, int j, double, double, double) { rows[i].push_back(j); }, periodic);
    for (auto &row : rows)
      std::sort(row.begin(), row.end());

    std::vector<int>    new_first(n + 1, 0), new_partner;
    std::vector<double> new_history;
    for (int i = 0; i < n; ++i)
      {
        new_first[i]       = static_cast<int>(new_partner.size());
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
