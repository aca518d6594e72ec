// A uniform cell grid over a set of disks, for O(N) pair searches: every
// pair (i < j) whose centres are closer than R_i + R_j + margin is visited
// once.  Used by the neighbour list and by the analyses.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace softcrystal
{
  /// Calls visit(i, j, dx, dy, dist2) for each pair i < j with
  /// |x_i - x_j| < R_i + R_j + margin (dx = x_i - x_j).  Rows come out in
  /// order of i, partners in no particular order.
  template <typename Visit>
  void for_each_close_pair(const std::vector<double> &x, const std::vector<double> &y,
                           const std::vector<double> &radius, const double margin,
                           Visit &&visit)
  {
    const int n = static_cast<int>(x.size());
    if (n == 0)
      return;
    double xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0], rmax = 0;
    for (int i = 0; i < n; ++i)
      {
        xmin = std::min(xmin, x[i]);
        xmax = std::max(xmax, x[i]);
        ymin = std::min(ymin, y[i]);
        ymax = std::max(ymax, y[i]);
        rmax = std::max(rmax, radius[i]);
      }
    // At most ~4 cells a disk: a far outlier must not make the grid huge.
    const double extent = std::max(xmax - xmin, ymax - ymin);
    const double cell   = std::max(2 * rmax + margin, extent / (2 * std::sqrt(n) + 1));
    const int    cx     = std::max(1, static_cast<int>((xmax - xmin) / cell) + 1);
    const int    cy     = std::max(1, static_cast<int>((ymax - ymin) / cell) + 1);
    std::vector<int> cell_of(n), start(static_cast<std::size_t>(cx) * cy + 1, 0), order(n);
    for (int i = 0; i < n; ++i)
      {
        const int ix = std::min(cx - 1, static_cast<int>((x[i] - xmin) / cell));
        const int iy = std::min(cy - 1, static_cast<int>((y[i] - ymin) / cell));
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
    for (int i = 0; i < n; ++i)
      {
        const int ix = cell_of[i] % cx, iy = cell_of[i] / cx;
        for (int jy = std::max(0, iy - 1); jy <= std::min(cy - 1, iy + 1); ++jy)
          for (int jx = std::max(0, ix - 1); jx <= std::min(cx - 1, ix + 1); ++jx)
            {
              const int c = jy * cx + jx;
              for (int k = start[c]; k < start[c + 1]; ++k)
                {
                  const int j = order[k];
                  if (j <= i)
                    continue;
                  const double dx = x[i] - x[j], dy = y[i] - y[j];
                  const double reach = radius[i] + radius[j] + margin;
                  const double dist2 = dx * dx + dy * dy;
                  if (dist2 < reach * reach)
                    visit(i, j, dx, dy, dist2);
                }
            }
      }
  }
} // namespace softcrystal
