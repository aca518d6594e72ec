// A uniform cell grid over a set of disks, for O(N) pair searches: every
// pair (i < j) whose centres are closer than R_i + R_j + margin is visited
// once.  Used by the neighbour list and by the analyses.  In a periodic
// direction the grid spans the period, wraps around, and a pair's
// separation is its minimum image (domain.h).
#pragma once

#include "geometry/domain.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace softcrystal
{
  /// Calls visit(i, j, dx, dy, dist2) for each pair i < j with
  /// |x_i - x_j| < R_i + R_j + margin (dx = x_i - x_j, the minimum image in
  /// the periodic directions).  Rows come out in order of i, partners in no
  /// particular order.
  template <typename Visit>
  void for_each_close_pair(const std::vector<double> &x, const std::vector<double> &y,
                           const std::vector<double> &radius, const double margin, Visit &&visit,
                           const PeriodicBox &periodic = {})
  {
    const int n = static_cast<int>(x.size());
    if (n == 0)
      return;
    std::vector<double> px, py; // positions wrapped into the period
    const bool          wrapped = periodic.any();
    if (wrapped)
      {
        px = x;
        py = y;
        for (int i = 0; i < n; ++i)
          periodic.wrap(px[i], py[i]);
      }
    const std::vector<double> &gx = wrapped ? px : x, &gy = wrapped ? py : y;
    double                     xmin = gx[0], xmax = gx[0], ymin = gy[0], ymax = gy[0], rmax = 0;
    for (int i = 0; i < n; ++i)
      {
        xmin = std::min(xmin, gx[i]);
        xmax = std::max(xmax, gx[i]);
        ymin = std::min(ymin, gy[i]);
        ymax = std::max(ymax, gy[i]);
        rmax = std::max(rmax, radius[i]);
      }
    if (periodic.x)
      xmin = 0, xmax = periodic.lx;
    if (periodic.y)
      ymin = 0, ymax = periodic.ly;
    // At most ~4 cells a disk: a far outlier must not make the grid huge.
    const double extent = std::max(xmax - xmin, ymax - ymin);
    const double cell   = std::max(2 * rmax + margin, extent / (2 * std::sqrt(n) + 1));
    // A periodic direction has a whole number of cells of at least `cell`.
    const int    cx = periodic.x ? std::max(1, static_cast<int>(periodic.lx / cell))
                                 : std::max(1, static_cast<int>((xmax - xmin) / cell) + 1);
    const int    cy = periodic.y ? std::max(1, static_cast<int>(periodic.ly / cell))
                                 : std::max(1, static_cast<int>((ymax - ymin) / cell) + 1);
    const double wx = periodic.x ? periodic.lx / cx : cell,
                 wy = periodic.y ? periodic.ly / cy : cell;
    std::vector<int> cell_of(n), start(static_cast<std::size_t>(cx) * cy + 1, 0), order(n);
    for (int i = 0; i < n; ++i)
      {
        const int ix = std::clamp(static_cast<int>((gx[i] - xmin) / wx), 0, cx - 1);
        const int iy = std::clamp(static_cast<int>((gy[i] - ymin) / wy), 0, cy - 1);
        cell_of[i]   = iy * cx + ix;
        ++start[cell_of[i] + 1];
      }
    for (std::size_t c = 1; c < start.size(); ++c)
      start[c] += start[c - 1];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int i = 0; i < n; ++i)
        order[fill[cell_of[i]]++] = i;
    }
    // The neighbouring cells of a cell, each once (a period of fewer than
    // three cells reaches the same cell from both sides).
    std::vector<int> around;
    const auto       neighbours = [&](const int ix, const int iy) {
      around.clear();
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          {
            int jx = ix + dx, jy = iy + dy;
            if (periodic.x)
              jx = (jx + cx) % cx;
            if (periodic.y)
              jy = (jy + cy) % cy;
            if (jx < 0 || jx >= cx || jy < 0 || jy >= cy)
              continue;
            const int c = jy * cx + jx;
            if (std::find(around.begin(), around.end(), c) == around.end())
              around.push_back(c);
          }
      if (!wrapped) // the walled grid's visiting order, as it always was
        std::sort(around.begin(), around.end());
    };
    for (int i = 0; i < n; ++i)
      {
        neighbours(cell_of[i] % cx, cell_of[i] / cx);
        for (const int c : around)
          for (int k = start[c]; k < start[c + 1]; ++k)
            {
              const int j = order[k];
              if (j <= i)
                continue;
              double dx = x[i] - x[j], dy = y[i] - y[j];
              periodic.minimum_image(dx, dy);
              const double reach = radius[i] + radius[j] + margin;
              const double dist2 = dx * dx + dy * dy;
              if (dist2 < reach * reach)
                visit(i, j, dx, dy, dist2);
            }
      }
  }
} // namespace softcrystal
