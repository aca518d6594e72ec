// Small systems for the DEM verification tests: laws, particle sets and
// walls built directly (no scene), so each test states its physics.
#pragma once

#include "dem/contact_laws.h"
#include "dem/dem_run.h"
#include "fit/contact_table.h"
#include "test_paths.h"

#include <cmath>
#include <random>

namespace softcrystal::testing
{
  /// One law for every pair and wall.
  inline LawSet uniform_laws(const PowerLawContact &law)
  {
    LawSet set;
    set.laws    = {law};
    set.labels  = {"test"};
    set.sources = {"test"};
    return set;
  }

  /// Particles of given radii at given positions, density 1e-9 t/mm^3.
  inline Particles disks(const std::vector<std::array<double, 3>> &xyr, int species = 0)
  {
    Crystal c;
    c.thickness = 1;
    for (const auto &d : xyr)
      c.disks.push_back({d[0], d[1], d[2], static_cast<Species>(species)});
    return Particles::from_crystal(c, {1e-9, 1e-9});
  }

  /// The law-generic driver's 2 x 2 + 1 packing (four disks R = 1.02 mm on
  /// a 2 mm square, one r = 0.45 mm in its hole).
  inline Particles two_by_two_plus_one()
  {
    return disks(
        {{1.0, 1.0, 1.02}, {3.0, 1.0, 1.02}, {1.0, 3.0, 1.02}, {3.0, 3.0, 1.02}, {2.0, 2.0, 0.45}});
  }

  /// Velocities of a few mm/s, different for each particle, to set a
  /// packing moving.
  inline void set_moving(Particles &p)
  {
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        p.vx[i] = 3.0 * std::sin(1.0 + i);
        p.vy[i] = 3.0 * std::cos(2.0 + 3 * i);
      }
  }

  /// Walls far away from everything (free space).
  inline Domain far_walls()
  {
    Domain w = Domain::box({2e6, 2e6});
    for (auto &wall : w.walls)
      {
        wall.px -= 1e6;
        wall.py -= 1e6;
      }
    return w;
  }

  /// The chi = 0.53 crystal of the published table, nx x ny, pre-compressed.
  inline Crystal published_crystal(int nx, int ny, double initial_overlap, double imperfection = 0)
  {
    CrystalSettings s;
    s.nx_large        = nx;
    s.ny_large        = ny;
    s.initial_overlap = initial_overlap;
    s.imperfection    = imperfection;
    return build_crystal(s);
  }

  /// n x n large disks at a = 2R with the small disks just touching them
  /// (r = (sqrt 2 - 1) R): no mechanism, a uniaxial load deforms it
  /// homogeneously; walled or periodic in x and y.
  inline Crystal homogeneous_crystal(const int n, const bool periodic)
  {
    CrystalSettings s;
    s.nx_large = s.ny_large = n;
    s.radius_small          = (std::sqrt(2.0) - 1) * s.radius_large;
    s.imperfection          = 0;
    s.periodic_x = s.periodic_y = periodic;
    return build_crystal(s);
  }

  inline LawSet published_laws(const Crystal &crystal)
  {
    const auto table = ContactTable::read(source_path("scenes/published-table.csv"));
    return LawSet::from_table(table, crystal, Plane::stress);
  }

  inline void random_velocities(Particles &p, double speed, unsigned seed)
  {
    std::mt19937_64                  g(seed);
    std::normal_distribution<double> n(0, 1);
    for (std::size_t i = 0; i < p.size(); ++i)
      {
        p.vx[i]    = speed * n(g);
        p.vy[i]    = speed * n(g);
        p.omega[i] = speed / p.radius[i] * n(g);
      }
  }
} // namespace softcrystal::testing
