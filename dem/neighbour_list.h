// Verlet neighbour list with a skin, built from a cell list in O(N), with
// per-pair tangential history carried across rebuilds.
//
// Pairs (i < j) closer than R_i + R_j + reach + skin are listed in CSR form
// by i.  The list stays valid while no particle has moved more than skin/2
// since the build: then every pair closer than R_i + R_j + reach is in it
// (reach 0: every pair in contact; the multi-contact model asks for the
// pairs within its reach, which its coupling can close).
#pragma once

#include "geometry/domain.h"
#include "dem/particles.h"

#include <vector>

namespace softcrystal
{
  class NeighbourList
  {
  public:
    explicit NeighbourList(double skin = 0.1, double reach = 0);

    double skin() const { return skin_; }
    double reach() const { return reach_; }
    bool   needs_rebuild(const Particles &particles) const;
    /// Rebuilds; the history of pairs in both lists is kept, others start at
    /// 0.  Pairs are found through the minimum image of `periodic`.
    void build(const Particles &particles, const PeriodicBox &periodic = {});

    std::size_t pairs() const { return partner.size(); }
    long        builds() const { return builds_; }

    std::vector<int>    first;   ///< CSR row starts, size N + 1
    std::vector<int>    partner; ///< j of each pair
    std::vector<double> history; ///< tangential spring displacement per pair [mm]

  private:
    double              skin_, reach_;
    long                builds_ = 0;
    std::vector<double> x0_, y0_; ///< positions at the last build
  };
} // namespace softcrystal
