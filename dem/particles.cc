// Particles and walls from a crystal (see particles.h).
#include "dem/particles.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  Particles Particles::from_crystal(const Crystal &crystal, const std::array<double, 2> &density)
  {
    Particles         p;
    const std::size_t n = crystal.disks.size();
    for (auto *v : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius, &p.mass,
                    &p.inv_mass, &p.inv_inertia, &p.root_inv_mass})
      v->assign(n, 0.0);
    p.species.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      {
        const Disk  &d       = crystal.disks[i];
        const int    species = static_cast<int>(d.species);
        const double m       = density[species] * M_PI * d.radius * d.radius * crystal.thickness;
        if (!(m > 0))
          throw InputError("particles",
                           "mass of particle " + std::to_string(i) + " = " + short_string(m),
                           "> 0 (density and radius must be > 0)");
        p.x[i]             = d.x;
        p.y[i]             = d.y;
        p.radius[i]        = d.radius;
        p.mass[i]          = m;
        p.inv_mass[i]      = 1 / m;
        p.root_inv_mass[i] = std::sqrt(1 / m);
        p.inv_inertia[i]   = 2 / (m * d.radius * d.radius);
        p.species[i]       = species;
      }
    return p;
  }

  double Particles::smallest_radius() const
  {
    double smallest = INFINITY;
    for (const double r : radius)
      smallest = std::min(smallest, r);
    return smallest;
  }

  double Particles::largest_radius() const
  {
    double largest = 0;
    for (const double r : radius)
      largest = std::max(largest, r);
    return largest;
  }

  void Particles::set_masses(const std::vector<double> &masses)
  {
    for (std::size_t i = 0; i < size(); ++i)
      {
        if (!(masses[i] > 0) || !std::isfinite(masses[i]))
          throw NumericalError("mass of particle " + std::to_string(i) + " = " +
                               short_string(masses[i]) + " (must be > 0)");
        mass[i]          = masses[i];
        inv_mass[i]      = 1 / masses[i];
        root_inv_mass[i] = std::sqrt(inv_mass[i]);
      }
  }

} // namespace softcrystal
