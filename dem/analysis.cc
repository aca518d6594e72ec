// Structure analyses (see analysis.h).
#include "dem/analysis.h"

#include "dem/cell_grid.h"
#include "common/errors.h"

#include <cmath>

namespace softcrystal
{
  double pair_fraction(const Configuration &c, const double gap_tolerance)
  {
    Configuration small;
    for (std::size_t i = 0; i < c.x.size(); ++i)
      if (c.species[i] == 1)
        {
          small.x.push_back(c.x[i]);
          small.y.push_back(c.y[i]);
          small.radius.push_back(c.radius[i]);
        }
    if (small.x.empty())
      return 0;
    double rmin = small.radius[0];
    for (const double r : small.radius)
      rmin = std::min(rmin, r);
    const double      margin = gap_tolerance * rmin;
    std::vector<char> paired(small.x.size(), 0);
    for_each_close_pair(
        small.x, small.y, small.radius, margin,
        [&paired](int i, int j, double, double, double) { paired[i] = paired[j] = 1; }, c.periodic);
    long count = 0;
    for (const char p : paired)
      count += p;
    return static_cast<double>(count) / small.x.size();
  }

  int count_stress_drops(const std::vector<double> &stress, const double relative)
  {
    int drops = 0;
    for (std::size_t k = 1; k < stress.size(); ++k)
      if (stress[k] < stress[k - 1] - relative * std::abs(stress[k - 1]))
        ++drops;
    return drops;
  }

  double rms_displacement(const Configuration &a, const Configuration &b,
                          const double lattice_constant)
  {
    if (a.x.size() != b.x.size() || a.x.empty())
      throw InputError("rms displacement", "configurations of different sizes",
                       "the same particles");
    double sum = 0;
    for (std::size_t i = 0; i < a.x.size(); ++i)
      sum += (a.x[i] - b.x[i]) * (a.x[i] - b.x[i]) + (a.y[i] - b.y[i]) * (a.y[i] - b.y[i]);
    return std::sqrt(sum / a.x.size()) / lattice_constant;
  }
} // namespace softcrystal
