// Lattice builder and the contact kinds a crystal needs (see crystal.h).
#include "geometry/crystal.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace softcrystal
{
  std::size_t Crystal::count(const Species s) const
  {
    return std::count_if(disks.begin(), disks.end(), [s](const Disk &d) { return d.species == s; });
  }

  double Crystal::smallest_radius() const
  {
    return count(Species::small) > 0 ? std::min(radius[0], radius[1]) : radius[0];
  }

  void validate(const CrystalSettings &s)
  {
    const std::string where = "Crystal";
    if (s.nx_large < 1 || s.ny_large < 1)
      throw InputError(where,
                       "nx x ny = " + std::to_string(s.nx_large) + " x " +
                           std::to_string(s.ny_large) + " gives no particles",
                       "nx >= 1 and ny >= 1");
    if (!(s.radius_large > 0) || !std::isfinite(s.radius_large))
      throw InputError(where + "/R", "= " + short_string(s.radius_large), "> 0 mm");
    const double chi = s.chi();
    if (!(chi > 0 && chi <= 1) || !std::isfinite(chi))
      throw InputError(where + "/chi", "= " + short_string(chi), "(0, 1]");
    if (!(s.thickness > 0))
      throw InputError(where + "/thickness", "= " + short_string(s.thickness), "> 0 mm");
    if (!(s.initial_overlap >= 0 && s.initial_overlap < 0.5 * s.radius_small))
      throw InputError(where + "/initial overlap", "= " + short_string(s.initial_overlap),
                       "[0, r/2) mm");
    if (!(s.imperfection >= 0 && s.imperfection < 0.1))
      throw InputError(where + "/imperfection", "= " + short_string(s.imperfection), "[0, 0.1)");
  }

  namespace
  {
    /// Uniform in [-1, 1] from the top 53 bits: the same sequence on every
    /// platform (std::uniform_real_distribution is not specified exactly).
    double symmetric_uniform(std::mt19937_64 &generator)
    {
      return 2.0 * static_cast<double>(generator() >> 11) * 0x1.0p-53 - 1.0;
    }
  } // namespace

  Crystal build_crystal(const CrystalSettings &s)
  {
    validate(s);
    Crystal      crystal;
    const double R = s.radius_large;
    const double r = s.radius_small;
    const double a = std::max(2 * R, std::sqrt(2.0) * (R + r)) - std::sqrt(2.0) * s.initial_overlap;
    crystal.lattice_constant = a;
    crystal.box              = {s.periodic_x ? s.nx_large * a : (s.nx_large - 1) * a + 2 * R,
                   s.periodic_y ? s.ny_large * a : (s.ny_large - 1) * a + 2 * R};
    crystal.periodic_x = s.periodic_x;
    crystal.periodic_y = s.periodic_y;
    crystal.material   = {s.large_material, s.small_material};
    crystal.radius     = {R, r};
    crystal.thickness  = s.thickness;

    for (int j = 0; j < s.ny_large; ++j)
      for (int i = 0; i < s.nx_large; ++i)
        crystal.disks.push_back({R + i * a, R + j * a, R, Species::large});
    const int small_x = s.periodic_x ? s.nx_large : s.nx_large - 1;
    const int small_y = s.periodic_y ? s.ny_large : s.ny_large - 1;
    for (int j = 0; j < small_y; ++j)
      for (int i = 0; i < small_x; ++i)
        crystal.disks.push_back({R + (i + 0.5) * a, R + (j + 0.5) * a, r, Species::small});

    if (s.imperfection > 0)
      {
        std::mt19937_64 generator(s.seed);
        const double    amplitude = s.imperfection * R;
        for (auto &disk : crystal.disks)
          {
            disk.x += amplitude * symmetric_uniform(generator);
            disk.y += amplitude * symmetric_uniform(generator);
          }
      }
    return crystal;
  }

  std::vector<ContactKind> contact_kinds_needed(const Crystal &crystal)
  {
    struct Body
    {
      std::string material;
      double      radius;
    };
    std::vector<Body> bodies;
    for (const Species s : {Species::large, Species::small})
      {
        if (crystal.count(s) == 0)
          continue;
        const Body body{crystal.material[static_cast<int>(s)], crystal.radius[static_cast<int>(s)]};
        const bool known = std::any_of(bodies.begin(), bodies.end(), [&](const Body &b) {
          return b.material == body.material && same_radius(b.radius, body.radius);
        });
        if (!known)
          bodies.push_back(body);
      }
    std::vector<ContactKind> kinds;
    for (std::size_t i = 0; i < bodies.size(); ++i)
      for (std::size_t j = i; j < bodies.size(); ++j)
        kinds.push_back(ContactKind::pair(bodies[i].material, bodies[i].radius, bodies[j].material,
                                          bodies[j].radius));
    if (!(crystal.periodic_x && crystal.periodic_y)) // a box with walls
      for (const auto &body : bodies)
        kinds.push_back(ContactKind::wall(body.material, body.radius));
    return kinds;
  }
} // namespace softcrystal
