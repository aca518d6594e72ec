// The zone by half-plane clipping, its irreducible path, the grid and the
// gap search (brillouin_zone.h).
#include "bands/brillouin_zone.h"

#include "bands/unit_cell.h"
#include "common/errors.h"

#include <algorithm>
#include <cmath>

namespace softcrystal
{
  namespace
  {
    using Polygon = std::vector<Eigen::Vector2d>;

    /// Sutherland-Hodgman: the part of a convex polygon with a.k <= b.
    Polygon clip(const Polygon &polygon, const Eigen::Vector2d &a, const double b)
    {
      Polygon      result;
      const double scale = std::max(a.norm() * 1e-12, 1e-300) * std::max(1.0, std::abs(b));
      for (std::size_t i = 0; i < polygon.size(); ++i)
        {
          const Eigen::Vector2d &p = polygon[i], &q = polygon[(i + 1) % polygon.size()];
          const double           fp = a.dot(p) - b, fq = a.dot(q) - b;
          if (fp <= scale)
            result.push_back(p);
          if ((fp < -scale && fq > scale) || (fp > scale && fq < -scale))
            result.push_back(p + (q - p) * (fp / (fp - fq)));
        }
      // Clipping exactly through a vertex can repeat it; drop repeats.
      Polygon unique;
      for (const Eigen::Vector2d &p : result)
        if (unique.empty() || (p - unique.back()).norm() > 1e-9 * (p.norm() + 1e-300))
          unique.push_back(p);
      while (unique.size() > 1 &&
             (unique.front() - unique.back()).norm() <= 1e-9 * (unique.front().norm() + 1e-300))
        unique.pop_back();
      return unique;
    }

    /// Drops vertices on the straight line through their neighbours.
    Polygon without_collinear(const Polygon &polygon)
    {
      Polygon result;
      for (std::size_t i = 0; i < polygon.size(); ++i)
        {
          const Eigen::Vector2d &prev = polygon[(i + polygon.size() - 1) % polygon.size()];
          const Eigen::Vector2d &p    = polygon[i];
          const Eigen::Vector2d &next = polygon[(i + 1) % polygon.size()];
          const Eigen::Vector2d  u = p - prev, v = next - p;
          const double           cross = u[0] * v[1] - u[1] * v[0];
          if (std::abs(cross) > 1e-9 * u.norm() * v.norm())
            result.push_back(p);
        }
      return result;
    }

    Polygon zone_of(const Eigen::Matrix2d &reciprocal)
    {
      const double big = 4 * (reciprocal.col(0).norm() + reciprocal.col(1).norm());
      Polygon      zone{{-big, -big}, {big, -big}, {big, big}, {-big, big}};
      for (int i = -2; i <= 2; ++i)
        for (int j = -2; j <= 2; ++j)
          if (i != 0 || j != 0)
            {
              const Eigen::Vector2d G = i * reciprocal.col(0) + j * reciprocal.col(1);
              zone                    = clip(zone, G, 0.5 * G.squaredNorm());
            }
      return without_collinear(zone);
    }
  } // namespace

  std::vector<Eigen::Vector2d> brillouin_zone(const Eigen::Matrix2d &reciprocal)
  {
    if (!(std::abs(reciprocal.determinant()) > 0) || !reciprocal.allFinite())
      throw InputError("Brillouin zone", "the reciprocal vectors are parallel or not finite",
                       "two independent lattice vectors");
    return zone_of(reciprocal);
  }

  std::vector<KPoint> irreducible_path(const Eigen::Matrix2d &reciprocal)
  {
    Polygon quarter    = brillouin_zone(reciprocal);
    quarter            = clip(quarter, Eigen::Vector2d(-1, 0), 0); // kx >= 0
    quarter            = clip(quarter, Eigen::Vector2d(0, -1), 0); // ky >= 0
    quarter            = without_collinear(quarter);
    const double scale = reciprocal.col(0).norm() + reciprocal.col(1).norm();
    // Counter-clockwise from Gamma: the kx axis first, the ky axis last.
    const auto gamma =
        std::min_element(quarter.begin(), quarter.end(),
                         [](const auto &a, const auto &b) { return a.norm() < b.norm(); });
    std::rotate(quarter.begin(), gamma, quarter.end());
    const bool square_symmetric =
        std::abs(reciprocal.col(0).norm() - reciprocal.col(1).norm()) < 1e-9 * scale &&
        std::abs(reciprocal.col(0).dot(reciprocal.col(1))) < 1e-9 * scale * scale;

    std::vector<KPoint> path;
    path.push_back({quarter[0], "Gamma"});
    const std::size_t corners = quarter.size() - 1;
    for (std::size_t i = 1; i <= corners; ++i)
      {
        const Eigen::Vector2d &k = quarter[i];
        std::string            label;
        if (std::abs(k[1]) < 1e-9 * scale)
          label = "X";
        else if (std::abs(k[0]) < 1e-9 * scale)
          label = "Y";
        else if (corners == 3)
          label = "M";
        else
          label = "K" + std::to_string(i - 1);
        path.push_back({k, label});
        if (square_symmetric && label == "M")
          break; // the diagonal mirror maps M-Y onto X-M
      }
    path.push_back({Eigen::Vector2d::Zero(), "Gamma"});
    return path;
  }

  std::vector<PathSample> sample_path(const std::vector<KPoint> &corners,
                                      const int                  points_per_segment)
  {
    require_setting(double(points_per_segment), "points per segment", points_per_segment >= 1,
                    ">= 1");
    double longest = 0;
    for (std::size_t i = 1; i < corners.size(); ++i)
      longest = std::max(longest, (corners[i].k - corners[i - 1].k).norm());
    std::vector<PathSample> samples;
    double                  coordinate = 0;
    samples.push_back({0, corners.front()});
    for (std::size_t i = 1; i < corners.size(); ++i)
      {
        const Eigen::Vector2d from = corners[i - 1].k, to = corners[i].k;
        const double          length = (to - from).norm();
        const int             steps =
            std::max(1, int(std::ceil(points_per_segment * length / std::max(longest, 1e-300))));
        for (int s = 1; s <= steps; ++s)
          {
            const double t = double(s) / steps;
            samples.push_back({coordinate + t * length,
                               {from + t * (to - from), s == steps ? corners[i].label : ""}});
          }
        coordinate += length;
      }
    return samples;
  }

  std::vector<Eigen::Vector2d> zone_grid(const Eigen::Matrix2d &reciprocal, const int n)
  {
    require_setting(double(n), "zone grid", n >= 1, ">= 1 points per direction");
    std::vector<Eigen::Vector2d> grid;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        grid.push_back((double(i) / n - 0.5) * reciprocal.col(0) +
                       (double(j) / n - 0.5) * reciprocal.col(1));
    return grid;
  }

  std::vector<BandGap> complete_gaps(const std::vector<Eigen::VectorXd> &frequencies,
                                     const double                        touching)
  {
    std::vector<BandGap> gaps;
    if (frequencies.empty())
      return gaps;
    const int bands = int(frequencies.front().size());
    for (int b = 0; b + 1 < bands; ++b)
      {
        double lower = -INFINITY, upper = INFINITY;
        for (const Eigen::VectorXd &w : frequencies)
          {
            lower = std::max(lower, w[b]);
            upper = std::min(upper, w[b + 1]);
          }
        if (!(upper > lower) || !(lower > 0))
          continue;
        const double centre = 0.5 * (upper + lower);
        gaps.push_back({b, lower, upper, (upper - lower) < touching * centre});
      }
    return gaps;
  }
} // namespace softcrystal
