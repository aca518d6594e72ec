// Walls and periods of the domain (see domain.h).
#include "geometry/domain.h"

#include "common/errors.h"

#include <algorithm>
#include <string>
#include <tuple>

namespace softcrystal
{
  Domain Domain::box(const Box &box) { return periodic_box(box, false, false); }

  Domain Domain::periodic_box(const Box &box, const bool periodic_x, const bool periodic_y)
  {
    if (!(box.width > 0) || !(box.height > 0))
      throw InputError("domain",
                       "box " + short_string(box.width) + " x " + short_string(box.height),
                       "a box of positive width and height");
    Domain domain;
    domain.periodic = {box.width, box.height, periodic_x, periodic_y};
    if (!periodic_x)
      {
        domain.walls.push_back({0, 0, 1, 0});
        domain.walls.push_back({box.width, 0, -1, 0});
      }
    if (!periodic_y)
      {
        domain.walls.push_back({0, 0, 0, 1});
        domain.walls.push_back({0, box.height, 0, -1});
        domain.opposite = static_cast<int>(domain.walls.size()) - 2;
        domain.driven   = static_cast<int>(domain.walls.size()) - 1;
      }
    return domain;
  }

  Domain Domain::of(const Crystal &crystal)
  {
    return periodic_box(crystal.box, crystal.periodic_x, crystal.periodic_y);
  }

  namespace
  {
    double distance(const Wall &a, const Wall &b)
    {
      return std::abs((b.px - a.px) * a.nx + (b.py - a.py) * a.ny);
    }
  } // namespace

  double Domain::gap() const
  {
    return driven >= 0 ? distance(walls[driven], walls[opposite]) : periodic.ly;
  }

  double Domain::width() const
  {
    if (periodic.x)
      return periodic.lx;
    int others[2] = {-1, -1}, k = 0;
    for (int w = 0; w < static_cast<int>(walls.size()) && k < 2; ++w)
      if (w != driven && w != opposite)
        others[k++] = w;
    if (k < 2)
      throw InputError("domain", "walls across the load", "two walls or a periodic x");
    return distance(walls[others[0]], walls[others[1]]);
  }

  std::array<double, 4> Domain::extent() const
  {
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const Wall &w : walls)
      {
        if (w.nx != 0)
          {
            xmin = std::min(xmin, w.px);
            xmax = std::max(xmax, w.px);
          }
        if (w.ny != 0)
          {
            ymin = std::min(ymin, w.py);
            ymax = std::max(ymax, w.py);
          }
      }
    if (periodic.x)
      xmin = 0, xmax = periodic.lx;
    if (periodic.y)
      ymin = 0, ymax = periodic.ly;
    return {xmin, xmax, ymin, ymax};
  }

  void Domain::compress(const double distance, std::vector<double> &particle_y)
  {
    if (driven >= 0)
      {
        Wall &wall = walls[driven];
        wall.px += distance * wall.nx;
        wall.py += distance * wall.ny;
        return;
      }
    const double height = periodic.ly - distance;
    if (!(height > 0))
      throw NumericalError("the periodic box height would reach " + short_string(height) + " mm");
    const double scale = height / periodic.ly;
    for (double &y : particle_y)
      y *= scale;
    periodic.ly = height;
  }

  void Domain::deform(const double scale_x, const double scale_y, std::vector<double> &particle_x,
                      std::vector<double> &particle_y)
  {
    if (!(scale_x > 0) || !(scale_y > 0) || (!periodic.x && scale_x != 1) ||
        (!periodic.y && scale_y != 1))
      throw InputError("domain",
                       "deformation " + short_string(scale_x) + " x " + short_string(scale_y),
                       "positive scales, 1 along a walled direction");
    for (double &x : particle_x)
      x *= scale_x;
    for (double &y : particle_y)
      y *= scale_y;
    periodic.lx *= scale_x;
    periodic.ly *= scale_y;
  }

  void Domain::validate_periodic(const double largest_reach) const
  {
    for (const auto &[on, length, name] : {std::make_tuple(periodic.x, periodic.lx, "x"),
                                           std::make_tuple(periodic.y, periodic.ly, "y")})
      if (on && !(length > 2 * largest_reach))
        throw InputError("domain",
                         std::string("periodic length L") + name + " = " + short_string(length) +
                             " mm",
                         "> 2 x the largest contact reach (" + short_string(2 * largest_reach) +
                             " mm): a smaller cell has pairs touching through two images");
  }
} // namespace softcrystal
