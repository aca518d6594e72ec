// Per-step structure record shared by the DEM, the minimiser and the FE
// crystal: the shape-factor distribution (rows of shape_factor.csv:
// strain,zeta,probability,step,phase) and the mean zeta of small and large
// cells, from the Voronoi tessellation of the centres clipped to the box.
#pragma once

#include "dem/analysis.h"
#include "dem/particles.h"
#include "dem/voronoi.h"

#include <string>

namespace softcrystal
{
  struct StructureSettings
  {
    int    bins          = 60;
    double zeta_min      = 1.0;
    double zeta_max      = 1.3;
    bool   interior_only = true; ///< cells not clipped by the box
  };

  class StructureRecorder
  {
  public:
    explicit StructureRecorder(const StructureSettings &settings);

    /// Records one step; returns its shape factors (means for the rows).
    ShapeFactors record(const Configuration &configuration, const Domain &walls, double strain,
                        bool loading);

    static std::string header() { return "strain,zeta,probability,step,phase"; }
    const std::string &csv() const { return csv_; }

  private:
    StructureSettings settings_;
    std::string       csv_;
    int               step_ = 0;
  };
} // namespace softcrystal
